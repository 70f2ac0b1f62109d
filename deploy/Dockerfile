# SPDX-License-Identifier: Apache-2.0
# caustics-server image. Build from the repository root:
#   docker build -f deploy/Dockerfile -t caustics-server .
# Run (the DB volume must be local disk; the token is required off loopback and must be
# readable by the image's user, uid 10001):
#   docker run -p 127.0.0.1:50051:50051 -v caustics-data:/var/lib/caustics \
#     -v "$PWD/caustics.token:/run/secrets/caustics_token:ro" caustics-server
FROM debian:12 AS build
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      cmake ninja-build pkg-config g++ \
      libembree-dev libtbb-dev libopenexr-dev libimath-dev \
      libgrpc++-dev libgrpc-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler \
      libsqlite3-dev libglm-dev libfmt-dev nlohmann-json3-dev libxxhash-dev \
      libexpected-dev zlib1g-dev \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY CMakeLists.txt ./
COPY common common
COPY proto proto
COPY server server
COPY client client
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DCAUSTICS_ENABLE_TESTS=OFF \
 && cmake --build /build --target caustics-server \
 && strip /build/server/caustics-server

FROM debian:12
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      libgrpc++1.51 libprotobuf32 libsqlite3-0 libfmt9 \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --home-dir /var/lib/caustics --create-home --shell /usr/sbin/nologin caustics \
 && chmod 0700 /var/lib/caustics
COPY --from=build /build/server/caustics-server /usr/local/bin/caustics-server
USER caustics
VOLUME /var/lib/caustics
EXPOSE 50051
# 0.0.0.0 only inside the container (publish the port on the host's 127.0.0.1 or behind a
# firewall); a non-loopback listen address requires the shared-secret token.
ENTRYPOINT ["/usr/local/bin/caustics-server", "--listen", "0.0.0.0:50051", "--allow-remote", \
            "--token-file", "/run/secrets/caustics_token", "--db", "/var/lib/caustics/cache.db"]
# TCP-level liveness (no grpc_health_probe in Debian); the gRPC health service is on too.
HEALTHCHECK --interval=30s --timeout=3s CMD ["bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/50051"]
