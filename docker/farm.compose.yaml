# A render farm: PostgreSQL, one mist serve (API and coordinator) and three mist workers.
#   docker-compose -f docker/farm.compose.yaml up --build      (docs/farm.md)
# Before the first start, write the secrets (neither is in the repository):
#   docker/secrets/db_password   the database password, one line
#   docker/secrets/pgpass        postgres:5432:mist:mist:<password>   (mode 0600: libpq
#                                ignores a password file others can read)
#   docker/secrets/token         the API's bearer token (16 characters or more)
# The password never appears in a URI, a log or /v1/workers: libpq reads it from the pgpass
# file that PGPASSFILE names.
x-mist: &mist
  image: mist:latest
  build:
    context: ..
    dockerfile: docker/Dockerfile
    args:
      BASE_IMAGE: debian:bookworm
  environment:
    PGPASSFILE: /run/secrets/pgpass
  secrets:
    - pgpass
  depends_on:
    postgres:
      condition: service_healthy
  stop_signal: SIGTERM        # a worker gives its unit back, the serve stops answering
  stop_grace_period: 30s
  restart: unless-stopped

services:
  postgres:
    image: mist-postgres:latest
    build:
      context: ..
      dockerfile: docker/postgres.Dockerfile
      args:
        BASE_IMAGE: debian:bookworm
    environment:
      MIST_DB_PASSWORD_FILE: /run/secrets/db_password
    secrets:
      - db_password
    volumes:
      - mist-db:/var/lib/postgresql/data   # the farm's jobs, units and workers
    restart: unless-stopped

  serve:
    <<: *mist
    command: ["/usr/local/bin/mist", "serve", "--host", "0.0.0.0", "--port", "8080",
              "--store", "postgresql://mist@postgres:5432/mist", "--workers", "0",
              "--data", "/data", "--scenes", "/opt/mist/scenes",
              "--token-file", "/run/secrets/token"]
    secrets:
      - pgpass
      - token
    ports:
      - "127.0.0.1:8080:8080"
    volumes:
      - mist-images:/data       # the coordinator writes the images here
    healthcheck:
      test: ["CMD", "/usr/local/bin/mist-healthcheck"]
      interval: 10s
      timeout: 3s
      retries: 3

  worker-1: &worker
    <<: *mist
    command: ["/usr/local/bin/mist", "worker", "--store", "postgresql://mist@postgres:5432/mist",
              "--name", "worker-1", "--health-port", "8081"]
    healthcheck:
      test: ["CMD", "/usr/local/bin/mist-healthcheck", "8081"]
      interval: 10s
      timeout: 3s
      retries: 3
  worker-2:
    <<: *worker
    command: ["/usr/local/bin/mist", "worker", "--store", "postgresql://mist@postgres:5432/mist",
              "--name", "worker-2", "--health-port", "8081"]
  worker-3:
    <<: *worker
    command: ["/usr/local/bin/mist", "worker", "--store", "postgresql://mist@postgres:5432/mist",
              "--name", "worker-3", "--health-port", "8081"]

secrets:
  db_password:
    file: ./secrets/db_password
  pgpass:
    file: ./secrets/pgpass
  token:
    file: ./secrets/token

volumes:
  mist-db:
  mist-images:
