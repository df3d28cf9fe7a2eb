# docker compose -f docker/compose.yaml up --build
# The service on port 8080 with its database on a named volume. Set ARABESQUE_TOKEN (e.g. in a
# .env file next to this one) before exposing it beyond one machine; see DEPLOY.md for TLS.
services:
  arabesque:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: arabesque:latest
    restart: unless-stopped
    ports:
      - "8080:8080"
    environment:
      ARABESQUE_TOKEN: ${ARABESQUE_TOKEN:?set ARABESQUE_TOKEN: writes and conducting need it}
      ARABESQUE_ORIGIN: ${ARABESQUE_ORIGIN:-}
      ARABESQUE_TICK_HZ: ${ARABESQUE_TICK_HZ:-60}
    volumes:
      - arabesque-data:/var/lib/arabesque
    ulimits:
      nofile: 8192           # 1,024 connections + reserve + 4,096 room sockets (DEPLOY.md)
    stop_grace_period: 10s   # SIGTERM drains: sockets close with 1001 within 5 s
volumes:
  arabesque-data:
