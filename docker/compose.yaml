# docker compose -f docker/compose.yaml up --build
# brdfmapd on the host's 127.0.0.1:8080 with a named volume as its data directory.
services:
  brdfmapd:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: brdfmapd:latest
    ports:
      - "127.0.0.1:8080:8080"
    volumes:
      - brdfmap-data:/var/lib/brdfmap
    environment:
      BRDFMAP_WORKERS: "2"
      BRDFMAP_QUEUE_SIZE: "64"
      # Uncomment (and create docker/token with one line) to require a bearer token:
      # BRDFMAP_TOKEN_FILE: /run/secrets/brdfmap_token
    # secrets:
    #   - brdfmap_token
    restart: unless-stopped
    # SIGTERM lets requests in flight finish and keeps queued fits for the next start.
    stop_grace_period: 30s

volumes:
  brdfmap-data: {}

# secrets:
#   brdfmap_token:
#     file: ./token
