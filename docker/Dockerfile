# mist render server, built exactly as `make serve` builds it: the project's own
# scripts/install-deps, a Release CMake build, then `mist serve`, here as a non-root user with
# the job store on a volume. Build from the repository root:
#   docker build -f docker/Dockerfile -t mist .
# (No Docker engine runs on the project's development machines: this file is not exercised by
# CI; keep it in step with the Makefile's `serve` target.)
FROM debian:bookworm

COPY . /opt/mist
WORKDIR /opt/mist
RUN bash scripts/install-deps \
 && cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DMIST_BUILD_TESTS=OFF \
 && cmake --build build -j "$(nproc)" --target mist \
 && rm -rf /var/lib/apt/lists/*

RUN useradd --system --create-home --home-dir /home/mist mist \
 && mkdir -p /data && chown mist:mist /data
USER mist
VOLUME ["/data"]
EXPOSE 8080

HEALTHCHECK --interval=30s --timeout=3s --start-period=10s \
  CMD curl -fsS http://127.0.0.1:8080/healthz || exit 1

# Inside the container the server must listen on all interfaces for the port mapping to reach
# it; compose.yaml publishes it on the host's loopback only.
CMD ["/opt/mist/build/mist", "serve", "--host", "0.0.0.0", "--port", "8080", "--data", "/data", "--scenes", "/opt/mist/scenes"]
