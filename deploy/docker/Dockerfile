# syntax=docker/dockerfile:1
# headtrack server image. Build from the repository root:
#   docker build -f deploy/docker/Dockerfile -t headtrack:0.1.0 .
#
# Stage 1 installs the build dependencies with the same script as a developer machine
# (scripts/install-deps.sh), so the image and the README never drift, then builds and tests.
# Stage 2 is a slim Debian 12 with only the shared libraries the binaries link, run as a non-root
# user.

FROM debian:bookworm AS build
WORKDIR /src
COPY scripts/install-deps.sh scripts/install-deps.sh
RUN bash scripts/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake -S . -B build -DCMAKE_BUILD_TYPE=Release \
 && cmake --build build -j"$(nproc)" --target headtrackd headtrack headtrack-probe \
 && mkdir -p /out/bin \
 && cp build/bin/headtrackd build/bin/headtrack build/bin/headtrack-probe /out/bin/ \
 && strip /out/bin/*

# The runtime packages: whatever provides the shared libraries the binaries load, so the list
# follows the build instead of being kept by hand (libc and the C++ runtime are in the slim base).
RUN bash deploy/docker/runtime-packages.sh /out/bin/* \
    | grep -v -E '^(libc6|libgcc-s1|libstdc\+\+6)$' > /out/runtime-packages.txt \
 && cat /out/runtime-packages.txt

FROM debian:bookworm-slim AS runtime
COPY --from=build /out/runtime-packages.txt /tmp/runtime-packages.txt
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $(cat /tmp/runtime-packages.txt) \
 && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages.txt \
 && groupadd --system --gid 10001 headtrack \
 && useradd --system --uid 10001 --gid headtrack --home-dir /var/lib/headtrack --shell /usr/sbin/nologin headtrack \
 && mkdir -p /models /data /var/lib/headtrack \
 && chown headtrack:headtrack /models /data /var/lib/headtrack
COPY --from=build /out/bin/ /usr/local/bin/

USER 10001:10001
WORKDIR /var/lib/headtrack
# gRPC (Track, Train, model calls, grpc.health.v1, reflection) and Prometheus metrics.
EXPOSE 50051 9464
VOLUME ["/models"]

# Healthy only when grpc.health.v1 says SERVING, i.e. a model version is serving (the same
# signal as the Kubernetes gRPC probes). The start period covers loading the repository, or
# training the built-in "default" model when no repository is mounted.
HEALTHCHECK --interval=10s --timeout=3s --start-period=60s --retries=3 \
  CMD ["headtrack-probe", "health", "127.0.0.1:50051", "--timeout-ms", "2000"]

# SIGTERM drains: health goes NOT_SERVING, streams finish with UNAVAILABLE so clients move.
STOPSIGNAL SIGTERM
ENTRYPOINT ["headtrackd"]
CMD ["--grpc-address", "0.0.0.0:50051", "--metrics-address", "0.0.0.0:9464", \
     "--model-repository", "/models", "--poll-interval-ms", "1000", "--drain-timeout-s", "20"]
