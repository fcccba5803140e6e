# hitchhiked on Debian 12 (bookworm). Build from the repository root:
#   docker build -f docker/Dockerfile -t hitchhike .
# Checked with buildah by scripts/check-container.sh (docker/README.md says what it covers).

# ---- Build stage ----
FROM debian:12 AS build

# The build dependencies: the package list of scripts/setup.sh, installed by that script.
COPY scripts/setup.sh /src/scripts/setup.sh
RUN /src/scripts/setup.sh && rm -rf /var/lib/apt/lists/*

# Only the sources: never the developer's build*/ trees (their CMakeCache.txt would not match).
WORKDIR /src
COPY CMakeLists.txt ./
COPY proto ./proto
COPY client ./client
COPY server ./server
COPY storage ./storage
COPY tests ./tests
COPY bench ./bench

# x86-64-v3 (AVX2, Haswell or newer) instead of the default -march=native, so the binaries run
# on any such host, not only on the build machine.
RUN cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DHH_ARCH=x86-64-v3 \
 && ninja -C build hitchhiked hitchhike \
 && strip build/bin/hitchhiked build/bin/hitchhike

# ---- Runtime stage ----
FROM debian:12

# Shared libraries the two binaries link (readelf -d NEEDED, mapped with dpkg -S), plus curl for
# the health check. Their own dependencies (HDF5, c-ares, re2, ...) come in through apt.
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      libabsl20220623 \
      libgrpc++1.51 \
      libgrpc29 \
      libnetcdf-c++4-1 \
      libnetcdf19 \
      libprotobuf32 \
      libsqlite3-0 \
      libssl3 \
      ca-certificates \
      curl \
 && rm -rf /var/lib/apt/lists/*

RUN groupadd --system --gid 10001 hitchhike \
 && useradd --system --uid 10001 --gid hitchhike --home-dir /data --shell /usr/sbin/nologin hitchhike \
 && install -d -o hitchhike -g hitchhike -m 0750 /data

COPY --from=build /src/build/bin/hitchhiked /usr/local/bin/hitchhiked
COPY --from=build /src/build/bin/hitchhike /usr/local/bin/hitchhike

USER hitchhike
VOLUME /data
EXPOSE 50051 8080

# /v1/health is 200 once the stored snapshots are loaded, 503 while loading and draining.
HEALTHCHECK --interval=15s --timeout=5s --start-period=60s --retries=3 \
  CMD curl -fsS http://127.0.0.1:8080/v1/health || exit 1

# Extra hitchhiked flags go after the image name (or in `command:` in compose.yaml).
ENTRYPOINT ["hitchhiked", "--data-dir", "/data", "--grpc-listen", "0.0.0.0:50051", "--http-listen", "0.0.0.0:8080"]
