# docker compose -f docker/compose.yaml up --build     (docs/container.md)
services:
  mist:
    image: mist:latest
    build:
      context: ..
      dockerfile: docker/Dockerfile
      args:
        BASE_IMAGE: debian:bookworm   # any Debian bookworm image
    ports:
      - "127.0.0.1:8080:8080"   # loopback only, like `make serve`; inside, mist listens on 0.0.0.0
    volumes:
      - mist-data:/data         # job store (SQLite) and images survive restarts
    # The image runs as UID 10001 and checks GET /readyz (HEALTHCHECK in the Dockerfile).
    stop_signal: SIGTERM        # graceful: running renders stay queued for the next start
    stop_grace_period: 30s
    restart: unless-stopped
volumes:
  mist-data:
