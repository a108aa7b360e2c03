#!/usr/bin/env bash
# Three robots on three "hosts": three network namespaces, each with one veth link to a bridge that
# lives in a fourth namespace this script makes. Every address (10.231.0.0/24) exists only inside
# these namespaces, and the script removes all of them on exit. Each namespace gets its own Cyclone
# config for its interface (unicast peers = the three robot addresses, multicast off) and runs one
# rmxd. The test shows, across the links:
#   discovery    every robot sees the other two alive;
#   negotiation  robot-b (HSV camera) agrees a property mapping with robot-a (RGB camera) from shared
#                context (rmx/Membership, rmx/Mapping);
#   exchange     every robot holds the others' colour models; robot-a's object classifier crosses to
#                robot-b, which translates it through the mapping, and to robot-c;
# and prints the bytes and packets that crossed each link per phase (the bridge-side veth counters).
# Usage: multihost_test.sh BIN_DIR [SOURCE_DIR]. Exit 0 pass, 1 fail, 77 skipped (no namespaces).
set -euo pipefail

BIN=${1:?usage: multihost_test.sh BIN_DIR [SOURCE_DIR]}
SRC=${2:-$(cd "$(dirname "$0")/../.." && pwd)}
BIN=$(cd "$BIN" && pwd)
DOMAIN=200
DEADLINE=$((SECONDS + 150))          # the whole test, start to finish
SUBNET=10.231.0
TAG=rmx$$                            # unique per run: parallel runs do not collide
BR_NS=$TAG-br
ROBOTS=(robot-a robot-b robot-c)
declare -A NS ADDR LINK
for i in 0 1 2; do
  r=${ROBOTS[$i]}
  NS[$r]=$TAG-${r#robot-}
  ADDR[$r]=$SUBNET.$((i + 1))
  LINK[$r]=v${r#robot-}             # bridge-side end of robot r's veth, in $BR_NS
done

skip() { echo "SKIP: $*"; exit 77; }
fail() { echo "FAIL: $*"; for r in "${ROBOTS[@]}"; do echo "--- $r log (tail)"; tail -n 20 "$WORK/$r.log" 2>/dev/null || true; done; exit 1; }

command -v ip >/dev/null || skip "the ip tool (iproute2) is not installed"
[ "$(id -u)" -eq 0 ] || skip "network namespaces need root (running as uid $(id -u))"
command -v jq >/dev/null || skip "jq is not installed (scripts/install-deps.sh installs it)"

WORK=$(mktemp -d /tmp/rmx-netns.XXXXXX)
pids=()
made_ns=()
cleanup() {
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  # Deleting a namespace deletes the veth ends and the bridge inside it.
  for n in "${made_ns[@]}"; do ip netns del "$n" 2>/dev/null || true; done
  rm -rf "$WORK"
}
trap cleanup EXIT
trap 'exit 1' INT TERM

# --- the network: bridge namespace, three robot namespaces, one veth pair each
ip netns add "$BR_NS" 2>"$WORK/err" || skip "cannot create a network namespace: $(cat "$WORK/err")"
made_ns+=("$BR_NS")
ip -n "$BR_NS" link add br0 type bridge
ip -n "$BR_NS" link set br0 up
ip -n "$BR_NS" link set lo up
for r in "${ROBOTS[@]}"; do
  ip netns add "${NS[$r]}"
  made_ns+=("${NS[$r]}")
  # Created inside the robot's namespace with its peer in the bridge namespace: no interface ever
  # appears in the host's own namespace.
  ip -n "${NS[$r]}" link add eth0 type veth peer name "${LINK[$r]}" netns "$BR_NS"
  ip -n "$BR_NS" link set "${LINK[$r]}" master br0 up
  ip -n "${NS[$r]}" addr add "${ADDR[$r]}/24" dev eth0
  ip -n "${NS[$r]}" link set eth0 up
  ip -n "${NS[$r]}" link set lo up
done
for r in "${ROBOTS[@]}"; do
  for o in "${ROBOTS[@]}"; do
    [ "$r" = "$o" ] && continue
    ok=0
    for _ in $(seq 1 30); do   # bridge ports take a moment to forward (no STP: immediate, but links settle)
      ip netns exec "${NS[$r]}" ping -c1 -W1 "${ADDR[$o]}" >/dev/null 2>&1 && { ok=1; break; }
      sleep 0.2
    done
    [ $ok = 1 ] || fail "no IP connectivity from $r to $o (${ADDR[$o]})"
  done
done
echo "network: bridge br0 in namespace $BR_NS; robots: $(for r in "${ROBOTS[@]}"; do printf '%s=%s@%s ' "$r" "${ADDR[$r]}" "${NS[$r]}"; done)"

# --- per robot: Cyclone config for its interface, robot config, rmxd
peers_xml=""
for r in "${ROBOTS[@]}"; do peers_xml+="<Peer address=\"${ADDR[$r]}\"/>"; done
for r in "${ROBOTS[@]}"; do
  # The robot's own address is a peer too, so that rmxctl in the same namespace finds its daemon.
  cat >"$WORK/$r.xml" <<XML
<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any">
  <General><Interfaces><NetworkInterface name="eth0" multicast="false"/></Interfaces>
    <AllowMulticast>false</AllowMulticast>
    <MaxMessageSize>65500B</MaxMessageSize><FragmentSize>61440B</FragmentSize></General>
  <Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
    <Peers>$peers_xml</Peers></Discovery>
</Domain></CycloneDDS>
XML
done
# robot-a and robot-b are the demo robots (RGB and HSV cameras); robot-c is a third RGB robot that
# keeps what it receives (merge policy off).
jq --arg s "$WORK/robot-a.db" --arg x "$WORK/robot-a.xml" --argjson d $DOMAIN \
  '.store=$s | .domain=$d | .dds_config=$x | .liveliness_lease_ms=1000' "$SRC/config/demo/robot-a.json" >"$WORK/robot-a.json"
jq --arg s "$WORK/robot-b.db" --arg x "$WORK/robot-b.xml" --argjson d $DOMAIN \
  '.store=$s | .domain=$d | .dds_config=$x | .liveliness_lease_ms=1000' "$SRC/config/demo/robot-b.json" >"$WORK/robot-b.json"
jq --arg s "$WORK/robot-c.db" --arg x "$WORK/robot-c.xml" --argjson d $DOMAIN \
  '.robot_id="robot-c" | .store=$s | .domain=$d | .dds_config=$x | .liveliness_lease_ms=1000
   | .sources[0].profile="warm-camera" | .sources[0].seed=7 | .merge.policy="off"' \
  "$SRC/config/demo/robot-a.json" >"$WORK/robot-c.json"

counters() {  # counters PHASE: snapshot rx/tx bytes and packets of every bridge-side veth
  for r in "${ROBOTS[@]}"; do
    local d="/sys/class/net/${LINK[$r]}/statistics"
    echo "$1 $r $(ip netns exec "$BR_NS" cat "$d/rx_bytes" "$d/rx_packets" "$d/tx_bytes" "$d/tx_packets" | tr '\n' ' ')"
  done >>"$WORK/counters"
}
counters start

for r in "${ROBOTS[@]}"; do
  ip netns exec "${NS[$r]}" "$BIN/rmxd" --config "$WORK/$r.json" >"$WORK/$r.log" 2>&1 &
  pids+=($!)
done

ctl() {  # ctl ROBOT ARGS...: rmxctl in ROBOT's namespace, with its config, bounded
  local r=$1; shift
  timeout 20 ip netns exec "${NS[$r]}" "$BIN/rmxctl" --domain $DOMAIN --dds-config "$WORK/$r.xml" --robot "$r" --timeout 5 "$@"
}
wait_for() {  # wait_for WHAT COMMAND...: retry until it succeeds or the test's deadline
  local what=$1; shift
  until "$@" >/dev/null 2>&1; do
    [ $SECONDS -lt $DEADLINE ] || fail "timed out waiting for $what"
    sleep 0.3
  done
}
sees_alive() { ctl "$1" --json peers | jq -e --arg p "$2" 'any(.[]; .robot_id==$p and .alive)' >/dev/null; }
has_model() { ctl "$1" --json models --peer "$2" | jq -e --arg l "$3" 'any(.[]; .learner==$l)' >/dev/null; }

# --- discovery
t0=$SECONDS
for r in "${ROBOTS[@]}"; do
  for o in "${ROBOTS[@]}"; do
    [ "$r" = "$o" ] || wait_for "$r to see $o" sees_alive "$r" "$o"
  done
done
echo; echo "== discovery: every robot sees the other two alive ($((SECONDS - t0)) s after start)"
for r in "${ROBOTS[@]}"; do ctl "$r" peers; done
counters discovery

# --- model exchange of the colour models
for r in "${ROBOTS[@]}"; do
  for o in "${ROBOTS[@]}"; do
    [ "$r" = "$o" ] || wait_for "$r to hold $o/color" has_model "$r" "$o" color
  done
done
echo; echo "== model exchange: robot-c holds both peers' colour models"
ctl robot-c models
counters colour-models

# --- negotiation: shared context, then a mapping agreed between robot-b and robot-a
sim() { "$BIN/rmx-sim" --seed 7 --objects 6 "$@"; }
sim --profile rgb-camera --domain color.rgb --what objects --sensor-seed 3001 --per 10 >"$WORK/a-shared.csv"
sim --profile hsv-camera --domain color.hsv --what objects --sensor-seed 3002 --per 10 >"$WORK/b-shared.csv"
ctl robot-a observe "$WORK/a-shared.csv" >/dev/null
ctl robot-b observe "$WORK/b-shared.csv" >/dev/null
shared() { ctl robot-b --json mappings | jq -e 'any(.peer_observations[]; .peer=="robot-a" and .observations==60)' >/dev/null; }
wait_for "robot-b to hold robot-a's 60 shared observations" shared
echo; echo "== negotiation: robot-b (HSV) and robot-a (RGB) agree a property mapping over the links"
ctl robot-b --json negotiate robot-a >"$WORK/negotiate.json" || fail "negotiation failed: $(cat "$WORK/negotiate.json")"
jq -c '{version, pairs}' "$WORK/negotiate.json"
correct=$(jq '[.pairs | to_entries[] | select(.key == .value)] | length' "$WORK/negotiate.json")
total=$(jq '.pairs | length' "$WORK/negotiate.json")
echo "measured: $correct of $total mapped colour properties name the same colour"
[ "$correct" -ge 5 ] || fail "only $correct of $total mapped properties are right"
va=$(ctl robot-a --json mappings | jq '.mappings[0].version')
vb=$(jq '.version' "$WORK/negotiate.json")
[ "$va" = "$vb" ] || fail "robot-a stored mapping version $va, robot-b agreed $vb"
counters negotiation

# --- transfer: robot-a's object classifier crosses to robot-b (through the mapping) and robot-c
sim --profile rgb-camera --domain color.rgb --what objects --sensor-seed 4001 --per 30 >"$WORK/a-train.csv"
sim --profile hsv-camera --domain color.hsv --what objects --sensor-seed 2002 --per 20 >"$WORK/b-test.csv"
ctl robot-a ingest objects "$WORK/a-train.csv" >/dev/null
ctl robot-a train objects >/dev/null
wait_for "robot-b to adopt robot-a's classifier" has_model robot-b robot-b objects
wait_for "robot-c to hold robot-a/objects" has_model robot-c robot-a objects
owner=$(ctl robot-b --json show objects | jq -r '.provenance.sources[0].owner')
[ "$owner" = "robot-a" ] || fail "robot-b's classifier does not rest on robot-a's (provenance owner '$owner')"
acc=$(ctl robot-b --json eval objects "$WORK/b-test.csv" | jq '.accuracy')
echo; echo "== transfer: robot-b adopted robot-a's object classifier (provenance: robot-a), accuracy on its own HSV test instances $acc (chance 0.167)"
awk -v a="$acc" 'BEGIN { exit !(a > 0.5) }' || fail "transferred classifier accuracy $acc"
ctl robot-b models
counters transfer
echo; echo "== rmxctl lineage objects on robot-b: what its classifier rests on, across the hosts"
ctl robot-b lineage objects
ctl robot-b --json lineage objects | jq -e '.robots == ["robot-a", "robot-b"]' >/dev/null \
  || fail "lineage of robot-b/objects does not name robot-a and robot-b"

# --- 10 s without any rmxctl call, in two halves: the first still carries the wake of the last
# calls, the second is what three daemons send when nothing happens (heartbeats, participant
# announcements). Every rmxctl call above joined the domain as a participant of its own, and its
# discovery is part of the other phases' traffic.
sleep 5
counters settle-5s
sleep 5
counters idle-5s

# --- what crossed which link
echo; echo "== traffic per link and phase (bridge-side veth counters; rx = sent by the robot, tx = sent to it)"
awk '
  BEGIN { printf "%-14s %-8s %12s %8s %12s %8s\n", "PHASE", "LINK", "FROM_BYTES", "FROM_PKT", "TO_BYTES", "TO_PKT" }
  $1 == "start" { for (i = 3; i <= 6; i++) { first[$2, i] = $i; last[$2, i] = $i }; links[++n] = $2; next }
  { printf "%-14s %-8s %12d %8d %12d %8d\n", $1, $2, $3 - last[$2, 3], $4 - last[$2, 4], $5 - last[$2, 5], $6 - last[$2, 6]
    for (i = 3; i <= 6; i++) last[$2, i] = $i }
  END { for (k = 1; k <= n; k++) { l = links[k]
          printf "%-14s %-8s %12d %8d %12d %8d\n", "total", l, last[l, 3] - first[l, 3], last[l, 4] - first[l, 4],
                 last[l, 5] - first[l, 5], last[l, 6] - first[l, 6] } }
' "$WORK/counters" | tee "$WORK/table"
for r in "${ROBOTS[@]}"; do
  awk -v l="$r" '$1 == "total" && $2 == l && $3 > 0 && $5 > 0 { ok = 1 } END { exit !ok }' "$WORK/table" \
    || fail "no traffic both ways on $r's link"
done

# --- clean shutdown: peers see a robot leave across the link
kill -TERM "${pids[2]}"
wait "${pids[2]}" 2>/dev/null || true
left() { ctl robot-a --json peers | jq -e 'any(.[]; .robot_id=="robot-c" and (.alive|not))' >/dev/null; }
wait_for "robot-a to see robot-c leave" left
echo; echo "== robot-c stopped (SIGTERM); robot-a sees it leave"
ctl robot-a peers
echo; echo "PASS: discovery, negotiation and model exchange across three namespaces in $((SECONDS)) s"
