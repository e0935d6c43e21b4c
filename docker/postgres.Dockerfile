# The farm's database: Debian's PostgreSQL 15 on the same Debian base as the mist image (no
# registry is needed). Build from the repository root:
#   docker build -f docker/postgres.Dockerfile -t mist-postgres .
# The first start makes a cluster in /var/lib/postgresql/data (a volume) with the user `mist`,
# whose password is read from the file $MIST_DB_PASSWORD_FILE (a compose secret).
ARG BASE_IMAGE=debian:bookworm
FROM ${BASE_IMAGE}
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends postgresql-15 \
 && rm -rf /var/lib/apt/lists/* \
 && mkdir -p /var/lib/postgresql/data /run/postgresql \
 && chown -R postgres:postgres /var/lib/postgresql /run/postgresql
COPY docker/postgres-entrypoint /usr/local/bin/mist-postgres-entrypoint
USER postgres
VOLUME ["/var/lib/postgresql/data"]
EXPOSE 5432
HEALTHCHECK --interval=10s --timeout=3s --start-period=20s --retries=5 \
  CMD ["/usr/lib/postgresql/15/bin/pg_isready", "-h", "127.0.0.1", "-p", "5432"]
ENTRYPOINT ["/usr/local/bin/mist-postgres-entrypoint"]
