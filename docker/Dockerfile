# rmx on Debian 12, in two stages.
#   build:   the project's own scripts/install-deps.sh (Debian packages), then CMake; installs rmxd,
#            rmxctl and rmx-sim with `cmake --install` into /opt/rmx.
#   runtime: debian:12-slim with the runtime libraries those binaries link (the list is the .deb's
#            Depends, computed by dpkg-shlibdeps) and nothing else; runs rmxd as an unprivileged user.
# Build from the repository root:  docker build -f docker/Dockerfile -t rmx .
# A team of three robots:          docker compose -f docker/compose.yaml up

FROM debian:12 AS build
WORKDIR /src
# Dependencies first, so that this layer is reused while only the sources change.
COPY scripts/install-deps.sh scripts/install-deps.sh
RUN ./scripts/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake -S . -B build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRMX_BUILD_TESTS=OFF \
    && cmake --build build -j"$(nproc)" --target rmxd rmxctl rmx-sim \
    && cmake --install build --prefix /opt/rmx --strip

FROM debian:12-slim AS runtime
RUN apt-get update \
    && apt-get install -y --no-install-recommends \
         libddsc0debian libopencv-core406 libopencv-ml406 libopencv-imgproc406 libopencv-imgcodecs406 libopencv-features2d406 libspdlog1.10 libfmt9 libsqlite3-0 libssl3 \
         libstdc++6 libgcc-s1 libc6 \
    && rm -rf /var/lib/apt/lists/* \
    && useradd --system --home-dir /var/lib/rmx --create-home --shell /usr/sbin/nologin rmx
COPY --from=build /opt/rmx/bin/ /usr/local/bin/
COPY --from=build /opt/rmx/etc/rmx/rmxd.json /etc/rmx/rmxd.json
COPY --from=build /opt/rmx/share/doc/rmx/ /usr/local/share/doc/rmx/
USER rmx
WORKDIR /var/lib/rmx
VOLUME ["/var/lib/rmx"]
# The default config uses the built-in loopback DDS config: alone in its container. A team mounts its
# own robot config and Cyclone XML (see compose.yaml).
ENTRYPOINT ["/usr/local/bin/rmxd"]
CMD ["--config", "/etc/rmx/rmxd.json"]
HEALTHCHECK --interval=10s --timeout=8s --retries=5 \
  CMD ["/usr/local/bin/rmxctl", "--timeout", "5", "stats"]
