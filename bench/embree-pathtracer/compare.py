#!/usr/bin/env python3
"""mist and Embree's tutorial path tracer against Embree alone, each on its own rays.

The hardware-limit figure compares a renderer's rays/s with Embree tracing the same rays and
nothing else. `mist bench` measures that for mist from its own ray log; this driver measures it the
same way for any renderer that calls Embree's C API, through the LD_PRELOAD library ray_shim.so:
  - render rays/s: the rays the shim counts, over wall time, differential between a low-spp and a
    high-spp render (start-up, scene build and image output cancel out);
  - Embree alone: the shim records a stretch of each rendering thread's rays in the middle of the
    render (after a quarter of its share) and, once the render is over, replays them through the
    same scene and context in a loop that does nothing else, as many threads at once as rendered
    (the sum of their rates; fastest of 3 rounds and of `--replays` runs).
The same scene runs in both renderers: export_embree.py writes it for the tutorial
(`/usr/bin/pathtracer`, Debian package embree-tools; bash install-embree-tools). Scenes the
tutorial cannot render can be measured for mist alone (`--mist-only`).

    python3 bench/embree-pathtracer/compare.py -o build/embree-pathtracer/results.json
    python3 bench/embree-pathtracer/compare.py --mist-only scenes/bench/veach_mis.test

Exits 2 when a scene cannot be exported or a render fails, 3 when the tutorial is not installed.
"""

import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from export_embree import ExportError, export_file, mist_convert  # noqa: E402

DEFAULT_SCENES = [os.path.join(HERE, "scenes", "cornell_point.test")]


class RunError(Exception):
    pass


def run_counted(command, shim, env_extra, out_dir):
    """Runs command under the shim; (wall seconds, shim report)."""
    report = os.path.join(out_dir, "shim.json")
    if os.path.exists(report):
        os.remove(report)
    env = dict(os.environ, LD_PRELOAD=shim, MIST_RAY_SHIM_OUT=report, **env_extra)
    start = time.perf_counter()
    done = subprocess.run(command, env=env, capture_output=True, text=True, check=False)
    seconds = time.perf_counter() - start
    if done.returncode != 0 or not os.path.exists(report):
        tail = (done.stderr or done.stdout).strip().splitlines()[-3:]
        raise RunError(f"{' '.join(command)}: exit {done.returncode}: {' / '.join(tail)}")
    with open(report) as f:
        return seconds, json.load(f)


class Renderer:
    """How to render one scene at a given spp and thread count."""

    def __init__(self, name, command):
        self.name = name
        self.command = command  # (spp, threads) -> argv


def mist_renderer(mist, scene, out_dir):
    image = os.path.join(out_dir, "mist.exr")
    return Renderer("mist", lambda spp, threads: [mist, "render", scene, "--spp", str(spp),
                                                  "--threads", str(threads), "-o", image])


def tutorial_renderer(pathtracer, args, out_dir):
    image = os.path.join(out_dir, "tutorial.tga")
    # The exported arguments end with --spp N --max-path-length D; the driver sets spp itself.
    spp_at = args.index("--spp")
    fixed = args[:spp_at] + args[spp_at + 2:]
    return Renderer("embree tutorial",
                    lambda spp, threads: [pathtracer, *fixed, "--spp", str(spp), "--threads",
                                          str(threads), "-o", image])


def pinned(command, threads, a):
    """One-thread runs go to one CPU (--cpu): on a VM the cores need not run at the same speed,
    and a render and its replay must be timed on the same one."""
    if threads == 1 and a.cpu is not None:
        return ["taskset", "-c", str(a.cpu), *command]
    return command


def measure(renderers, shim, a, out_dir):
    """Per renderer and thread count: render rays/s, and Embree alone on the same number of
    threads at once replaying that renderer's rays."""
    results = {r.name: {"threads": {}} for r in renderers}
    for threads in a.threads:
        times = {(r.name, spp): [] for r in renderers for spp in (a.spp_low, a.spp_high)}
        rays = {}
        for rep in range(a.repeats):
            order = renderers if rep % 2 == 0 else list(reversed(renderers))
            for r in order:
                for spp in (a.spp_low, a.spp_high):
                    seconds, report = run_counted(pinned(r.command(spp, threads), threads, a), shim,
                                                  {}, out_dir)
                    times[(r.name, spp)].append(seconds)
                    rays[(r.name, spp)] = report["rays"]
        for r in renderers:
            low, high = min(times[(r.name, a.spp_low)]), min(times[(r.name, a.spp_high)])
            total = rays[(r.name, a.spp_high)]
            extra_rays = total - rays[(r.name, a.spp_low)]
            # Each thread skips a quarter of its share of the render, then records at most another
            # quarter: the cores need not run at the same speed, so the shares are not equal.
            share = total // (4 * threads)
            record = min(a.record, share)
            env = {"MIST_RAY_SHIM_RECORD": str(record), "MIST_RAY_SHIM_SKIP": str(share),
                   "MIST_RAY_SHIM_REPEAT": "3"}
            # The tutorial's filter functions assume one ray per call: streams for mist only.
            if a.stream > 1 and r.name == "mist":
                env["MIST_RAY_SHIM_STREAM"] = str(a.stream)
            best = None
            for _ in range(a.replays):
                _, report = run_counted(pinned(r.command(a.spp_high, threads), threads, a), shim, env,
                                        out_dir)
                replays = report["replay"]
                if len(replays) != threads:
                    raise RunError(f"{a.scene}: {r.name}: {len(replays)} of {threads} threads "
                                   f"recorded {record} rays: raise --spp-high")
                rate = sum(x["mrays_per_second"] for x in replays)
                stream_rate = sum(x["stream_mrays_per_second"] for x in replays) or None
                if best is None or rate > best["mrays_per_second"]:
                    best = {"mrays_per_second": rate, "threads": replays,
                            "stream_mrays_per_second": best and best["stream_mrays_per_second"]}
                # The fastest stream replay of the runs, as the fastest single-ray one.
                if stream_rate and stream_rate > (best["stream_mrays_per_second"] or 0):
                    best["stream_mrays_per_second"] = stream_rate
            results[r.name]["threads"][str(threads)] = {
                "rays_low": rays[(r.name, a.spp_low)], "rays_high": total,
                "seconds_low": times[(r.name, a.spp_low)],
                "seconds_high": times[(r.name, a.spp_high)],
                "mrays_per_second": extra_rays / (high - low) * 1e-6 if high > low else None,
                "embree_alone": best,
            }
            results[r.name]["rays_per_path"] = total / (a.spp_high * a.pixels)
    return results


def ratio_rows(scene, results):
    rows = []
    for name, res in results.items():
        row = {"scene": scene, "renderer": name, "rays_per_path": res["rays_per_path"]}
        for threads, t in res["threads"].items():
            rate, alone = t["mrays_per_second"], t["embree_alone"]["mrays_per_second"]
            row[f"mrays_{threads}"] = rate
            row[f"embree_alone_{threads}"] = alone
            row[f"ratio_{threads}"] = rate / alone if rate else None
            row[f"embree_alone_stream_{threads}"] = t["embree_alone"]["stream_mrays_per_second"]
        if "1" in res["threads"] and "2" in res["threads"]:
            one, two = res["threads"]["1"]["mrays_per_second"], res["threads"]["2"]["mrays_per_second"]
            row["scaling_1_to_2"] = two / one if one and two else None
        row["runs"] = res["threads"]
        rows.append(row)
    return rows


def fmt(x, spec=".2f"):
    return "-" if x is None else format(x, spec)


def print_table(rows, threads, stream):
    head = ["scene", "renderer", "rays/path"]
    for t in threads:
        head += [f"Mrays/s {t}t", f"Embree alone {t}t", f"ratio {t}t"]
        if stream > 1:
            head.append(f"Embree alone, streams of {stream}, {t}t")
    if 1 in threads and 2 in threads:
        head.append("1->2 threads")
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for r in rows:
        cells = [os.path.basename(r["scene"]), r["renderer"], fmt(r["rays_per_path"])]
        for t in threads:
            cells += [fmt(r.get(f"mrays_{t}")), fmt(r.get(f"embree_alone_{t}")), fmt(r.get(f"ratio_{t}"))]
            if stream > 1:
                cells.append(fmt(r.get(f"embree_alone_stream_{t}")))
        if 1 in threads and 2 in threads:
            cells.append(fmt(r.get("scaling_1_to_2")))
        print("| " + " | ".join(cells) + " |")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scenes", nargs="*", help="scenes for both renderers (default: scenes/cornell_point.test)")
    p.add_argument("--mist-only", nargs="*", default=[], help="scenes for mist alone")
    p.add_argument("--mist", default="build/mist")
    p.add_argument("--shim", default="build/embree-pathtracer/ray_shim.so")
    p.add_argument("--pathtracer", default="pathtracer", help="Embree's tutorial path tracer")
    p.add_argument("--spp-low", type=int, default=16)
    p.add_argument("--spp-high", type=int, default=64)
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    p.add_argument("--cpu", type=int, default=0,
                   help="CPU for the one-thread runs (taskset); -1: not pinned")
    p.add_argument("--repeats", type=int, default=3, help="timed renders per setting (fastest kept)")
    p.add_argument("--record", type=int, default=2_000_000,
                   help="rays per thread to record and replay (at most a quarter of its share)")
    p.add_argument("--replays", type=int, default=3, help="recording runs (fastest replay kept)")
    p.add_argument("--stream", type=int, default=0,
                   help="also replay mist's single rays as streams of this many (rtcIntersect1M / "
                        "rtcOccluded1M, each kind in order), as a wavefront renderer would")
    p.add_argument("--work", default="build/embree-pathtracer", help="folder for images and XML")
    p.add_argument("-o", "--output", help="JSON results file")
    a = p.parse_args(argv)
    if a.cpu < 0 or shutil.which("taskset") is None:
        a.cpu = None
    if a.spp_high <= a.spp_low:
        p.error("--spp-high must be above --spp-low")
    both = a.scenes or ([] if a.mist_only else DEFAULT_SCENES)
    if both and shutil.which(a.pathtracer) is None:
        print(f"{a.pathtracer}: not found (bash bench/embree-pathtracer/install-embree-tools)",
              file=sys.stderr)
        return 3
    for path in (a.mist, a.shim):
        if not os.path.exists(path):
            print(f"{path}: not found (cmake --build build --target mist mist_ray_shim)", file=sys.stderr)
            return 2
    shim = os.path.abspath(a.shim)
    os.makedirs(a.work, exist_ok=True)
    rows = []
    try:
        for scene, with_tutorial in [(s, True) for s in both] + [(s, False) for s in a.mist_only]:
            doc = mist_convert(a.mist, scene)
            a.pixels = doc["camera"]["width"] * doc["camera"]["height"]
            a.scene = scene
            out_dir = tempfile.mkdtemp(prefix="compare-", dir=a.work)
            try:
                renderers = [mist_renderer(a.mist, scene, out_dir)]
                if with_tutorial:
                    xml = os.path.join(out_dir, os.path.splitext(os.path.basename(scene))[0] + ".xml")
                    renderers.append(tutorial_renderer(a.pathtracer, export_file(a.mist, scene, xml),
                                                       out_dir))
                rows += ratio_rows(scene, measure(renderers, shim, a, out_dir))
            finally:
                shutil.rmtree(out_dir)
    except (ExportError, RunError) as e:
        problems = e.problems if isinstance(e, ExportError) else [str(e)]
        for problem in problems:
            print(problem, file=sys.stderr)
        return 2
    print_table(rows, a.threads, a.stream)
    if a.output:
        machine = {"cpu": platform.processor() or platform.machine(), "cores": os.cpu_count()}
        settings = {k: getattr(a, k) for k in ("spp_low", "spp_high", "threads", "repeats", "record",
                                               "replays", "cpu", "stream")}
        with open(a.output, "w") as f:
            json.dump({"machine": machine, "settings": settings, "rows": rows}, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
