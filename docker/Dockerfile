# mist render server in two stages. Build from the repository root:
#   docker build -f docker/Dockerfile -t mist .
#   docker run --rm -p 127.0.0.1:8080:8080 -v mist-data:/data mist
# BASE_IMAGE is any Debian bookworm image; scripts/test-container passes one it makes locally
# with debootstrap (--build-arg BASE_IMAGE=localhost/mist-base:bookworm). See docs/container.md.
ARG BASE_IMAGE=debian:bookworm

# ---- build: compiler, cmake and the -dev packages (scripts/install-deps build); only `mist`. ----
FROM ${BASE_IMAGE} AS build
# The package layer depends on the script alone, so a source change does not reinstall it.
COPY scripts/install-deps /src/scripts/install-deps
RUN bash /src/scripts/install-deps build && rm -rf /var/lib/apt/lists/*
COPY . /src
RUN cmake -S /src -B /build -DCMAKE_BUILD_TYPE=Release \
      -DMIST_BUILD_TESTS=OFF -DMIST_BUILD_BENCHMARKS=OFF -DMIST_BUILD_FUZZERS=OFF \
 && cmake --build /build -j "$(nproc)" --target mist \
 && strip /build/mist

# ---- runtime: the shared libraries mist loads (scripts/install-deps runtime), the binary, scenes/. ----
FROM ${BASE_IMAGE} AS runtime
# dpkg leaves out documentation, man pages and translations of what the stage installs
# (copyright files stay), as Debian's slim images do.
RUN printf '%s\n' 'path-exclude=/usr/share/doc/*' 'path-include=/usr/share/doc/*/copyright' \
      'path-exclude=/usr/share/man/*' 'path-exclude=/usr/share/info/*' \
      'path-exclude=/usr/share/locale/*' 'path-exclude=/usr/share/lintian/*' \
      > /etc/dpkg/dpkg.cfg.d/01-mist-runtime-nodoc
COPY scripts/install-deps /tmp/install-deps
RUN bash /tmp/install-deps runtime \
 && rm -rf /var/lib/apt/lists/* /var/cache/apt/*.bin /var/log/apt /var/log/dpkg.log /tmp/install-deps \
 && groupadd --system --gid 10001 mist \
 && useradd --system --uid 10001 --gid 10001 --no-create-home --home-dir /nonexistent \
      --shell /usr/sbin/nologin mist \
 && mkdir -p /data && chown 10001:10001 /data
COPY --from=build /build/mist /usr/local/bin/mist
COPY scenes /opt/mist/scenes
COPY docker/healthcheck /usr/local/bin/mist-healthcheck

LABEL org.opencontainers.image.title="mist" \
      org.opencontainers.image.description="mist render server (mist serve)"
USER 10001:10001
WORKDIR /data
VOLUME ["/data"]
EXPOSE 8080
ENV MIST_PORT=8080

# GET /readyz (job store writable, workers running) with bash's /dev/tcp: no HTTP client in the image.
HEALTHCHECK --interval=30s --timeout=3s --start-period=10s --retries=3 \
  CMD ["/usr/local/bin/mist-healthcheck"]

# All interfaces inside the container, so that a published port reaches it; compose.yaml
# publishes it on the host's loopback only. If you change --port, set MIST_PORT to match.
CMD ["/usr/local/bin/mist", "serve", "--host", "0.0.0.0", "--port", "8080", "--data", "/data", "--scenes", "/opt/mist/scenes"]
