#!/usr/bin/env bash
# Checks docker/ without a Docker engine, by running what the Dockerfile and compose.yaml rely on:
#   1. the Dockerfile with the linters dockerfilelint and `dockerfile-utils lint` (npm), where installed;
#   2. the build stage's install: `cmake --install BUILD --prefix <tmp>/opt/rmx --strip` holds every
#      path the runtime stage copies from /opt/rmx;
#   3. the runtime stage's apt-get list holds the package of every library the binaries link
#      directly (readelf NEEDED -> ldconfig -> dpkg -S);
#   4. each team config starts rmxd and answers rmxctl (loopback, a test domain, killed by PID);
#   5. compose.yaml's mounted files exist, and the XML files are well-formed.
# Usage: docker/check.sh BUILD_DIR. Exit 0 pass, 1 fail.
set -euo pipefail
BUILD=$(cd "${1:?usage: docker/check.sh BUILD_DIR}" && pwd)
HERE=$(cd "$(dirname "$0")" && pwd)
DOMAIN=207
WORK=$(mktemp -d /tmp/rmx-docker-check.XXXXXX)
pid=""
cleanup() { [ -n "$pid" ] && kill -9 "$pid" 2>/dev/null; rm -rf "$WORK"; }
trap cleanup EXIT
fail() { echo "FAIL: $*"; exit 1; }

# 1. linters
for linter in dockerfilelint "dockerfile-utils lint"; do
  if command -v "${linter%% *}" >/dev/null; then
    $linter "$HERE/Dockerfile" >"$WORK/lint.log" 2>&1 || { cat "$WORK/lint.log"; fail "$linter found problems"; }
    echo "lint: $linter: clean"
  else
    echo "lint: $linter not installed (npm install -g ${linter%% *}); not run"
  fi
done

# 2. install layout
cmake --install "$BUILD" --prefix "$WORK/opt/rmx" --strip >"$WORK/install.log" 2>&1 || { cat "$WORK/install.log"; fail "cmake --install failed"; }
copies=$(sed -n 's|^COPY --from=build /opt/rmx/\([^ ]*\) .*|\1|p' "$HERE/Dockerfile")
[ -n "$copies" ] || fail "no COPY --from=build /opt/rmx/... in the Dockerfile"
for c in $copies; do
  [ -e "$WORK/opt/rmx/$c" ] || fail "the runtime stage copies /opt/rmx/$c, which cmake --install does not make"
done
echo "install: cmake --install holds what the runtime stage copies: $(echo $copies)"

# 3. runtime libraries
listed=$(awk '/^FROM .* AS runtime/ { rt = 1 } rt && /apt-get install/ { on = 1 } on { print } on && !/\\$/ { on = 0 }' "$HERE/Dockerfile" \
         | tr ' \\' '\n\n' | grep -E '^lib[a-z0-9.+-]+$' | sort -u)
needed=""
ldconfig -p >"$WORK/ldconfig"
for b in rmxd rmxctl rmx-sim; do
  for lib in $(readelf -d "$WORK/opt/rmx/bin/$b" | sed -n 's/.*Shared library: \[\(.*\)\]/\1/p'); do
    path=$(awk -v l="$lib" '$1 == l { print $NF; exit }' "$WORK/ldconfig")
    [ -n "$path" ] || fail "$b needs $lib, which ldconfig does not know"
    pkg=$(dpkg -S "$(readlink -f "$path")" 2>/dev/null || dpkg -S "$path" 2>/dev/null) || fail "no package owns $path"
    needed+="${pkg%%:*}"$'\n'
  done
done
needed=$(echo "$needed" | grep . | sort -u)
missing=$(comm -23 <(echo "$needed") <(echo "$listed"))
[ -z "$missing" ] || fail "the runtime stage does not install: $(echo $missing)"
echo "runtime: the apt-get list holds every directly linked library's package: $(echo $needed)"

# 4. team configs
for cfg in "$HERE"/team/robot-*.json; do
  id=$(jq -r .robot_id "$cfg")
  env -u CYCLONEDDS_URI "$BUILD/bin/rmxd" --config "$cfg" --domain $DOMAIN --store "$WORK/$id.db" >"$WORK/$id.log" 2>&1 &
  pid=$!
  ok=0
  for _ in $(seq 1 40); do
    if env -u CYCLONEDDS_URI "$BUILD/bin/rmxctl" --domain $DOMAIN --robot "$id" --timeout 1 stats >/dev/null 2>&1; then ok=1; break; fi
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.25
  done
  kill -TERM "$pid" 2>/dev/null || true
  wait "$pid" 2>/dev/null || true
  pid=""
  [ $ok = 1 ] || { tail -n 5 "$WORK/$id.log"; fail "$cfg: rmxd did not start and answer"; }
  echo "config: $(basename "$cfg") starts rmxd ($id) and answers rmxctl (built-in loopback, domain $DOMAIN)"
done

# 5. compose mounts and XML
for f in $(sed -n 's|^ *- \./\([^:]*\):.*|\1|p' "$HERE/compose.yaml" | sort -u); do
  [ -f "$HERE/$f" ] || fail "compose.yaml mounts ./$f, which does not exist"
done
echo "compose: every mounted file exists"
if command -v python3 >/dev/null; then
  for x in "$HERE/team/cyclonedds.xml" "$HERE/../packaging/cyclonedds-lan.xml"; do
    python3 -c 'import sys, xml.etree.ElementTree as E; E.parse(sys.argv[1])' "$x" || fail "$x is not well-formed XML"
  done
  echo "xml: team and example Cyclone configs are well-formed"
else
  echo "xml: python3 not installed; XML not checked"
fi
echo "PASS: docker/ checked without an engine (nothing was built or run in a container)"
