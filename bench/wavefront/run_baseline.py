#!/usr/bin/env python3
"""Runs mist_wavefront_probe over the scenes of bench/wavefront/README.md's tables (mist bench's
five scenes, this folder's Cornell boxes, a Lambertian dragon made from the bench dragon), writes
every run's results into one JSON file, and prints the README's tables. About 5 minutes on the
2-core machine. One-thread runs are pinned to CPU 0 with taskset.

    python3 bench/wavefront/run_baseline.py --probe build/mist_wavefront_probe -o bench/wavefront/baseline.json
"""
import argparse
import json
import os
import pathlib
import platform
import re
import shutil
import subprocess
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent.parent
BENCH = ROOT / "scenes" / "bench"

# The sed of the README's "Rerun" section: the bench dragon made renderable without GGX.
DRAGON_POINT_EDITS = [
    (r"^importancesampling brdf$", "importancesampling cosine"),
    (r"^nexteventestimation mis$", "nexteventestimation on"),
    (r"^russianroulette on$", "russianroulette off"),
    (r"^quadLight  -5 10 -25 .*$", "point 0 10 -20 0.6 0.6 0.7"),
    (r"^quadLight  -5 20 15 .*$", "point 0 15 15 0.9 0.9 0.8"),
    (r"^brdf ggx$", None),
    (r"^roughness.*$", None),
    (r"^specular 0.2 0.2 0.2$", "specular 0 0 0"),
]


def dragon_point(path):
    out = []
    for line in (BENCH / "dragon.test").read_text().splitlines():
        for pattern, repl in DRAGON_POINT_EDITS:
            if re.match(pattern, line):
                line = repl
                break
        if line is not None:
            out.append(line)
    path.write_text("\n".join(out) + "\n")


def runs(dragon):
    bench = [("cornell_simple", 256, 128), ("cornell_mis", 256, 128), ("dragon", 128, 64),
             ("ggx_spheres", 64, 32), ("veach_mis", 256, 128)]
    for name, spp2, spp1 in bench:
        yield ("bench", name, BENCH / f"{name}.test", 2, spp2, False)
    for name, spp2, spp1 in bench:
        yield ("bench", name, BENCH / f"{name}.test", 1, spp1, False)
    for name in ("cornell_mis", "dragon", "veach_mis"):
        spp2 = dict((n, s) for n, s, _ in bench)[name]
        yield ("bench", name, BENCH / f"{name}.test", 2, spp2, True)
    folder = [("cornell_point", ROOT / "bench" / "embree-pathtracer" / "scenes" / "cornell_point.test"),
              ("cornell_quad_nee", HERE / "scenes" / "cornell_quad_nee.test"),
              ("cornell_quad_mis", HERE / "scenes" / "cornell_quad_mis.test"),
              ("cornell_area_mis", HERE / "scenes" / "cornell_area_mis.test"),
              ("cornell_phong_mis", HERE / "scenes" / "cornell_phong_mis.test")]
    for name, path in folder:
        yield ("folder", name, path, 2, 64, False)
    yield ("folder", "dragon_point", dragon, 2, 256, False)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--probe", required=True)
    ap.add_argument("-o", "--output", required=True)
    args = ap.parse_args()
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        dragon = pathlib.Path(tmp) / "dragon_point.test"
        dragon_point(dragon)
        for group, name, path, threads, spp, single in runs(dragon):
            out = pathlib.Path(tmp) / "run.json"
            cmd = [args.probe, str(path), "--spp", str(spp), "--threads", str(threads),
                   "--json", str(out)] + (["--single-rays"] if single else [])
            if threads == 1 and shutil.which("taskset"):
                cmd = ["taskset", "-c", "0"] + cmd
            r = subprocess.run(cmd, capture_output=True, text=True)
            if r.returncode not in (0, 1) or not out.exists():
                sys.exit(f"{' '.join(cmd)}: exit {r.returncode}\n{r.stderr}")
            res = json.loads(out.read_text())
            res.update(group=group, name=name, scene=os.path.relpath(path, ROOT)
                       if path != dragon else "dragon_point (generated from scenes/bench/dragon.test)")
            results.append(res)
            print(f"{name} {threads}t {spp} spp{' single rays' if single else ''}: "
                  f"{res['speedup']:.2f}x, 8-wide/replay {res['wavefront']['replay_ratio']:.2f}",
                  file=sys.stderr)
    cpu = "unknown"
    try:
        cpu = next(l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name"))
    except (OSError, StopIteration):
        pass
    doc = {"machine": {"cpu": cpu, "cores": os.cpu_count(), "system": platform.platform()},
           "runs": results}
    pathlib.Path(args.output).write_text(json.dumps(doc, indent=1) + "\n")
    header = ("| scene | threads, spp | mist seconds | 8-wide seconds | speedup | 8-wide /replay "
              "| 8-wide /raw | mist /replay | mist /raw |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for group in ("bench", "folder"):
        print(header)
        for r in results:
            if r["group"] != group:
                continue
            m, w = r["mist"], r["wavefront"]
            label = r["name"] + (", single rays" if r["single_rays"] else "")
            flag = "" if r["images"]["agree"] else " (images DIFFER)"
            print(f"| {label}{flag} | {r['threads']}, {r['spp']} | {m['seconds']:.3f} | {w['seconds']:.3f} "
                  f"| {r['speedup']:.2f}x | {w['replay_ratio']:.2f} | {w['raw_ratio']:.2f} "
                  f"| {m['replay_ratio']:.2f} | {m['raw_ratio']:.2f} |")
        print()


if __name__ == "__main__":
    main()
