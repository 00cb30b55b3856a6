# Three brdfmapd replicas sharing one PostgreSQL database (brdfmapd --store postgres):
#
#   docker compose -f deploy/compose.yaml up --build
#
# The replicas answer on the host's 127.0.0.1:8081, :8082 and :8083; any of them accepts
# uploads and serves every job and result, and a fit whose replica dies is finished by another
# one once its lease (BRDFMAP_LEASE_SECONDS) expires. Put a load balancer in front for one
# address. Replace the password (here and in BRDFMAP_DATABASE_URL) before exposing anything.
x-brdfmapd: &brdfmapd
  build:
    context: ..
    dockerfile: docker/Dockerfile
  image: brdfmapd:latest
  environment: &brdfmapd-env
    BRDFMAP_STORE: postgres
    # connect_timeout: an unreachable database fails a request after 5 s instead of hanging.
    BRDFMAP_DATABASE_URL: postgresql://brdfmap:brdfmap@postgres:5432/brdfmap?connect_timeout=5
    BRDFMAP_WORKERS: "1"
    BRDFMAP_QUEUE_SIZE: "256"
    BRDFMAP_LEASE_SECONDS: "30"
  depends_on:
    postgres:
      condition: service_healthy
  # brdfmapd exits (status 1, naming the database) when it cannot reach the database at start.
  restart: unless-stopped
  stop_grace_period: 30s

services:
  postgres:
    image: postgres:15-bookworm
    environment:
      POSTGRES_USER: brdfmap
      POSTGRES_PASSWORD: brdfmap
      POSTGRES_DB: brdfmap
    volumes:
      - brdfmap-postgres:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "brdfmap", "-d", "brdfmap"]
      interval: 2s
      timeout: 5s
      retries: 30
    restart: unless-stopped

  brdfmapd-1:
    <<: *brdfmapd
    environment:
      <<: *brdfmapd-env
      BRDFMAP_REPLICA_ID: brdfmapd-1
    ports:
      - "127.0.0.1:8081:8080"

  brdfmapd-2:
    <<: *brdfmapd
    environment:
      <<: *brdfmapd-env
      BRDFMAP_REPLICA_ID: brdfmapd-2
    ports:
      - "127.0.0.1:8082:8080"

  brdfmapd-3:
    <<: *brdfmapd
    environment:
      <<: *brdfmapd-env
      BRDFMAP_REPLICA_ID: brdfmapd-3
    ports:
      - "127.0.0.1:8083:8080"

volumes:
  brdfmap-postgres: {}
