# docker compose -f docker/compose.yaml up --build
services:
  mist:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    ports:
      - "127.0.0.1:8080:8080"   # loopback only, like `make serve`
    volumes:
      - mist-data:/data         # job store (SQLite) and images survive restarts
    stop_signal: SIGTERM        # graceful: running renders stay queued for the next start
    stop_grace_period: 30s
    restart: unless-stopped
volumes:
  mist-data:
