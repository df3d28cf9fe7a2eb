# Arabesque, the rehearsal service. Build from the repository root:
#   docker build -f docker/Dockerfile -t arabesque .
# Two stages: Debian bookworm with the toolchain builds `arabesque` and vendors the viewer's
# three.js files; a slim bookworm runtime holds the binary, the viewer, the bundled scores and
# the few shared libraries, and runs as a non-root user with its data on a volume.

FROM debian:bookworm AS build
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      ca-certificates cmake ninja-build g++ \
      libboost1.81-dev nlohmann-json3-dev libglm-dev libtinygltf-dev libsqlite3-dev libpq-dev \
      libgtest-dev libgmock-dev liburing-dev nodejs npm \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DARABESQUE_BENCH=OFF \
 && cmake --build /build --target arabesque \
 && strip /build/server/arabesque
# the page's vendor/ folder (three.js; the protocol decoder is built into arabesque), no dev
# dependencies
RUN cd web-viewer && npm ci --omit=dev --no-audit --no-fund

FROM debian:bookworm-slim AS runtime
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      libsqlite3-0 libpq5 libtinygltf2d liburing2 curl ca-certificates \
 && rm -rf /var/lib/apt/lists/* \
 && useradd --system --uid 10001 --home-dir /var/lib/arabesque --create-home arabesque
COPY --from=build /build/server/arabesque /usr/local/bin/arabesque
COPY --from=build /src/web-viewer /usr/share/arabesque/web-viewer
COPY --from=build /src/scores /usr/share/arabesque/scores
# every setting is a flag and an ARABESQUE_* variable (`arabesque serve --help`); inside a
# container the service binds all interfaces, so a token is required unless ARABESQUE_NO_TOKEN=1
ENV ARABESQUE_HOST=0.0.0.0 \
    ARABESQUE_PORT=8080 \
    ARABESQUE_DATA=/var/lib/arabesque \
    ARABESQUE_WEB=/usr/share/arabesque/web-viewer \
    ARABESQUE_BUNDLED=/usr/share/arabesque/scores \
    ARABESQUE_TICK_HZ=60 \
    ARABESQUE_THREADS=2
VOLUME ["/var/lib/arabesque"]
USER arabesque
EXPOSE 8080
HEALTHCHECK --interval=15s --timeout=3s --start-period=10s --retries=3 \
  CMD curl -fsS "http://127.0.0.1:${ARABESQUE_PORT}/livez" || exit 1
STOPSIGNAL SIGTERM
ENTRYPOINT ["/usr/local/bin/arabesque", "serve"]
