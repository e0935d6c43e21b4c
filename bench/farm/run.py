#!/usr/bin/env python3
"""The farm's measurements (bench/farm/README.md), written to bench/farm/results.json:

1. Throughput: one job rendered by 1, then 2 `mist worker` processes of 1 thread each on this
   machine; the ratio of wall times (first claim to job finished, from the job's timestamps).
2. Coordination cost of real units: each worker's /metrics, render seconds against claim and
   commit seconds: the share of a unit's time spent outside rendering at the default unit size.
3. Coordination capacity: mist_farm_bench, units that render nothing claimed and committed by
   1, 4 and 16 connections against one PostgreSQL server.

Needs root (PostgreSQL runs as the postgres user in a temporary folder) and a Release build:
    python3 bench/farm/run.py [--build build] [--out bench/farm/results.json]
"""
import argparse, datetime, json, os, pathlib, re, shutil, signal, socket, subprocess, sys
import tempfile, time, urllib.request

ROOT = pathlib.Path(__file__).resolve().parents[2]


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def pg_bin():
    """Debian keeps the server binaries (initdb, pg_ctl) in /usr/lib/postgresql/N/bin."""
    found = sorted(pathlib.Path("/usr/lib/postgresql").glob("*/bin/initdb"))
    if not found:
        sys.exit("run.py: no PostgreSQL server: scripts/install-deps test")
    return found[-1].parent


class Postgres:
    def __init__(self):
        self.dir = pathlib.Path(tempfile.mkdtemp(prefix="mist-farm-bench."))
        shutil.chown(self.dir, "postgres")
        self.port = free_port()
        self.bin = pg_bin()
        run_as = ["runuser", "-u", "postgres", "--"]
        subprocess.run(run_as + [str(self.bin / "initdb"), "-D", str(self.dir / "data"), "-U", "mist",
                                 "-A", "trust", "--no-sync"], check=True, stdout=subprocess.DEVNULL)
        # Durable as a farm's would be: fsync and synchronous_commit stay on.
        subprocess.run(run_as + [str(self.bin / "pg_ctl"), "-D", str(self.dir / "data"), "-w", "-l",
                                 str(self.dir / "log"), "-o",
                                 f"-p {self.port} -k {self.dir} -c listen_addresses=127.0.0.1 "
                                 "-c max_connections=100", "start"],
                       check=True, stdout=subprocess.DEVNULL)
        subprocess.run(run_as + [str(self.bin / "createdb"), "-h", str(self.dir), "-p",
                                 str(self.port), "-U", "mist", "mist"], check=True)
        self.uri = f"postgresql://mist@127.0.0.1:{self.port}/mist"

    def stop(self):
        subprocess.run(["runuser", "-u", "postgres", "--", str(self.bin / "pg_ctl"), "-D",
                        str(self.dir / "data"), "-m", "immediate", "stop"],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        shutil.rmtree(self.dir, ignore_errors=True)


def http(url, body=None):
    req = urllib.request.Request(url, data=json.dumps(body).encode() if body else None,
                                 headers={"Content-Type": "application/json"})
    with urllib.request.urlopen(req, timeout=30) as r:
        return r.read().decode()


def start(cmd, log):
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=open(log, "w"), text=True)


def metric_sum(text, name):
    m = re.search(rf"^{name} ([0-9.e+-]+)$", text, re.M)
    return float(m.group(1)) if m else 0.0


def iso(t):
    return datetime.datetime.strptime(t, "%Y-%m-%dT%H:%M:%S.%fZ").timestamp()


def render_with_workers(mist, pg, job, n, tmp):
    port = free_port()
    serve = start([mist, "serve", "--port", str(port), "--data", str(tmp / f"serve-{n}"),
                   "--store", pg.uri, "--workers", "0"], tmp / f"serve-{n}.log")
    serve.stdout.readline()
    workers, health = [], []
    for i in range(n):
        hp = free_port()
        w = start([mist, "worker", "--store", pg.uri, "--name", f"bench-{n}-{i}", "--threads", "1",
                   "--health-port", str(hp)], tmp / f"worker-{n}-{i}.log")
        while "working for" not in w.stdout.readline():
            pass
        workers.append(w)
        health.append(hp)
    base = f"http://127.0.0.1:{port}"
    jid = json.loads(http(base + "/v1/jobs", job))["id"]
    while True:
        j = json.loads(http(f"{base}/v1/jobs/{jid}"))
        if j["status"] in ("succeeded", "failed", "canceled"):
            break
        time.sleep(0.1)
    assert j["status"] == "succeeded", j
    metrics = [http(f"http://127.0.0.1:{hp}/metrics") for hp in health]
    render = sum(metric_sum(m, "mist_unit_render_seconds_sum") for m in metrics)
    claim = sum(metric_sum(m, "mist_unit_claim_seconds_sum") for m in metrics)
    commit = sum(metric_sum(m, "mist_unit_commit_seconds_sum") for m in metrics)
    for p in workers + [serve]:
        p.send_signal(signal.SIGTERM)
        p.wait(timeout=30)
    return {"workers": n, "wall_seconds": round(iso(j["finished_at"]) - iso(j["started_at"]), 3),
            "units": j["progress"]["units_total"], "render_seconds": round(render, 3),
            "claim_seconds": round(claim, 4), "commit_seconds": round(commit, 4),
            "outside_render_share": round((claim + commit) / (render + claim + commit), 5)}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default=str(ROOT / "build"))
    ap.add_argument("--out", default=str(ROOT / "bench/farm/results.json"))
    args = ap.parse_args()
    mist = str(pathlib.Path(args.build) / "mist")
    bench = str(pathlib.Path(args.build) / "mist_farm_bench")
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="mist-farm-run."))
    pg = Postgres()
    try:
        scene = json.loads((ROOT / "scenes/cornell_box.json").read_text())
        scene.pop("settings", None)
        scene["camera"]["width"], scene["camera"]["height"] = 256, 256
        # About 20 s of one core: 256 x 256 at 512 spp, the default unit size (2^22 samples).
        job = {"scene": scene, "settings": {"spp": 512, "max_depth": 5}}
        throughput = [render_with_workers(mist, pg, job, n, tmp) for n in (1, 2)]
        capacity = []
        for n in (1, 4, 16):
            out = subprocess.run([bench, pg.uri, str(n), "2000"], capture_output=True, text=True,
                                 check=True).stdout
            capacity.append(json.loads(out))
        result = {
            "what": "bench/farm/run.py: one PostgreSQL 15 server and mist on this machine",
            "machine": {"cpus": os.cpu_count(), "uname": " ".join(os.uname()[:3])},
            "date": datetime.date.today().isoformat(),
            "job": "scenes/cornell_box.json at 256x256, 512 spp, max_depth 5, default units",
            "throughput": throughput,
            "speedup_1_to_2_workers": round(throughput[0]["wall_seconds"] /
                                            throughput[1]["wall_seconds"], 3),
            "coordination_capacity": capacity,
        }
        pathlib.Path(args.out).write_text(json.dumps(result, indent=2) + "\n")
        print(json.dumps(result, indent=2))
    finally:
        pg.stop()
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
