# docker compose -f docker/compose.scale.yaml up --build
# PostgreSQL, three instances of the service sharing it, and HAProxy in front on port 8080
# (DEPLOY.md, "Many instances on one PostgreSQL"). Set ARABESQUE_TOKEN and POSTGRES_PASSWORD
# (e.g. in a .env file next to this one).
x-arabesque: &arabesque
  build:
    context: ..
    dockerfile: docker/Dockerfile
  image: arabesque:latest
  restart: unless-stopped
  environment:
    ARABESQUE_TOKEN: ${ARABESQUE_TOKEN:?set ARABESQUE_TOKEN: writes and conducting need it}
    ARABESQUE_ORIGIN: ${ARABESQUE_ORIGIN:-}
    ARABESQUE_STORE: postgresql://arabesque:${POSTGRES_PASSWORD:?set POSTGRES_PASSWORD}@postgres:5432/arabesque
  depends_on:
    postgres:
      condition: service_healthy
  ulimits:
    nofile: 8192
  stop_grace_period: 10s

services:
  postgres:
    image: postgres:15-bookworm
    restart: unless-stopped
    environment:
      POSTGRES_USER: arabesque
      POSTGRES_DB: arabesque
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:?set POSTGRES_PASSWORD}
    volumes:
      - postgres-data:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "arabesque", "-d", "arabesque"]
      interval: 2s
      retries: 30
  arabesque-a: *arabesque
  arabesque-b: *arabesque
  arabesque-c: *arabesque
  haproxy:
    image: haproxy:2.6
    restart: unless-stopped
    ports:
      - "8080:8080"
    volumes:
      - ./haproxy.cfg:/usr/local/etc/haproxy/haproxy.cfg:ro
    depends_on:
      - arabesque-a
      - arabesque-b
      - arabesque-c
volumes:
  postgres-data:
