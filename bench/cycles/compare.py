#!/usr/bin/env python3
"""mist vs Blender Cycles at equal wall time: relMSE of each against a high-spp mist reference.

    compare.py [SCENE.test ...] [--seconds 6] [--threads 2] [--repeats 3]
        [--reference-spp 2048] [--mist build/mist] [--blender blender] [--work DIR]
        [-o results.json] [--verify-scale SECONDS]

Per scene: exports it to a Blender script (export_blender.py), renders a mist reference at
--reference-spp, then --repeats times (seeds 1..N) Cycles for --seconds (its time limit) and
mist for --seconds (`mist render --seconds`), both on --threads, and prints the mean relMSE of
each against the reference and their ratio. --verify-scale T also renders Cycles for T seconds with two seeds and tests, tile by
tile, that its image equals the mist reference (radiometric scale and conventions verified,
not assumed). Needs `blender` on PATH (bench/cycles/install-blender); exits 3 without it.
"""

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import time

sys.dont_write_bytecode = True  # keep the source tree clean
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import exr  # noqa: E402
import export_blender  # noqa: E402
import image_stats  # noqa: E402
import scene_locations  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_SCENES = [os.path.join(HERE, "scenes", n)
                  for n in ("cornell_glossy.test", "veach_mis.test", "glossy_floor.test")]
# mist's best general strategy for these scenes. sampler=sobol: Cycles renders with its own
# low-discrepancy sampler (progressive multi-jitter, Blender 3.4's default). russian_roulette=off:
# every scene here has a bounce limit (Cycles gets the same one), and with sobol, roulette
# from the first bounce (mist's rule) was 1.42x (Cornell box) and 1.06x (glossy floor) less
# efficient at equal spp and measured seconds. mist's own default stays `independent`, whose
# per-pixel variance channels are exact estimates; sobol's overstate the error of the mean.
MIST_SETTINGS = ["nee=mis", "importance_sampling=brdf", "russian_roulette=off",
                 "sampler=sobol", "light_selection=power"]
CYCLES_MAX_SAMPLES = 1 << 24
# Blender's progress lines end "| Sample N/M"; the last one is the number rendered.
SAMPLE_LINE = re.compile(r"\| Sample (\d+)/\d+")
TIME_FIELD = re.compile(r"\| Time:(?:(\d+):)?(\d+):(\d+(?:\.\d+)?) ")


def log_seconds(m):
    return int(m.group(1) or 0) * 3600 + int(m.group(2)) * 60 + float(m.group(3))


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def run(cmd):
    start = time.monotonic()
    done = subprocess.run(cmd, capture_output=True, text=True, check=False)
    wall = time.monotonic() - start
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({done.returncode}):\n"
                           f"{done.stdout[-3000:]}\n{done.stderr[-3000:]}")
    return done, wall


def mist_settings(overrides, base=MIST_SETTINGS):
    """`base` with each KEY=VALUE of `overrides` replacing (or adding) its key."""
    settings = dict(s.split("=", 1) for s in base)
    for o in overrides:
        if "=" not in o:
            raise SystemExit(f"compare.py: --mist-set {o!r}: expected KEY=VALUE")
        k, v = o.split("=", 1)
        settings[k] = v
    return [f"{k}={v}" for k, v in settings.items()]


def render_mist(a, scene, out, seed, seconds=None, spp=None, settings=None):
    settings = a.mist_settings if settings is None else settings
    stats_path = out[:-4] + ".json"
    cmd = [a.mist, "render", scene, "-o", out, "--threads", str(a.threads), "--seed", str(seed),
           "--stats", stats_path]
    if seconds:
        cmd += ["--seconds", str(seconds)]
    if spp:
        cmd += ["--spp", str(spp)]
    for s in settings:
        cmd += ["--set", s]
    _, wall = run(cmd)
    with open(stats_path) as f:
        stats = json.load(f)
    return {"spp": stats["spp"], "seconds": stats["seconds"], "process_seconds": wall}


def render_cycles(a, script, out, seed, seconds=0.0, samples=CYCLES_MAX_SAMPLES):
    cmd = [a.blender, "-b", "-noaudio", "--factory-startup", "--python-exit-code", "1",
           "--python", script, "--", "--output", out, "--threads", str(a.threads),
           "--seed", str(seed), "--samples", str(samples), "--time-limit", str(seconds)]
    done, wall = run(cmd)
    stats, spp, start, end = None, None, None, None
    for line in done.stdout.splitlines():
        if line.startswith("MIST_CYCLES_STATS "):
            stats = json.loads(line[len("MIST_CYCLES_STATS "):])
        m, t = SAMPLE_LINE.search(line), TIME_FIELD.search(line)
        if m:
            spp = max(spp or 0, int(m.group(1)))  # a final "Sample 0/M" line follows the last
            if start is None and t:
                start = log_seconds(t)
        if t and line.rstrip().endswith("| Finished"):
            end = log_seconds(t)
    if None in (stats, spp, start, end) or not os.path.exists(out):
        raise RuntimeError(f"blender wrote no image, stats or progress:\n{done.stdout[-3000:]}")
    # seconds: from Blender's first "Sample" line to "Finished", the path tracing alone, as
    # mist's --stats seconds excludes parse and build. render_call_seconds adds Cycles' scene
    # sync and BVH build; process_seconds adds Blender's start-up too.
    return {"spp": spp, "seconds": end - start,
            "render_call_seconds": stats["render_call_seconds"],
            "time_limit": seconds, "process_seconds": wall,
            "blender_version": stats["blender_version"]}


def export_scene(a, scene, script):
    doc = export_blender.mist_convert(a.mist, scene)
    data, _ = export_blender.export(doc, scene_locations.scan(scene), False,
                                    a.sphere_subdivisions,
                                    {"output": "", "samples": 16, "time_limit": 0.0,
                                     "threads": a.threads, "seed": 0})
    # Diagnostic only: a deliberately wrong bounce mapping, to show the scale check sees it.
    data["cycles_max_bounces"] += a.bounce_offset
    with open(script, "w") as f:
        f.write(export_blender.script_text(data, scene))
    return export_blender.summary(data)


def mean(xs):
    return sum(xs) / len(xs)


def equal_time_runs(a, name, scene, work, script, ref):
    """--repeats pairs of equal-time renders (seeds 1, 2, ...): each renderer's runs and the
    mean relMSE over them (one low-spp relMSE is heavy-tailed: a firefly moves it)."""
    out = {"cycles": {"runs": []}, "mist": {"runs": []}}
    for seed in range(1, a.repeats + 1):
        log(f"{name}: Cycles then mist, {a.seconds} s each, seed {seed}")
        cyc_path = os.path.join(work, f"cycles_{seed}.exr")
        mist_path = os.path.join(work, f"mist_{seed}.exr")
        runs = {"cycles": render_cycles(a, script, cyc_path, seed=seed, seconds=a.seconds),
                "mist": render_mist(a, scene, mist_path, seed=seed,
                                    seconds=a.seconds)}
        for who, path in (("cycles", cyc_path), ("mist", mist_path)):
            runs[who]["relmse"] = image_stats.relmse(exr.read_exr(path), ref)
            out[who]["runs"].append(runs[who])
    for who in out:
        rs = out[who]["runs"]
        out[who].update({k: mean([r[k] for r in rs]) for k in ("spp", "seconds", "relmse")})
        out[who]["efficiency"] = 1.0 / (out[who]["relmse"] * out[who]["seconds"])
    return out


def compare_scene(a, scene):
    name = os.path.splitext(os.path.basename(scene))[0]
    work = os.path.join(a.work, name)
    os.makedirs(work, exist_ok=True)
    script = os.path.join(work, "cycles_scene.py")
    result = {"scene": scene, "export": export_scene(a, scene, script)}

    ref_path = os.path.join(work, f"reference_{a.reference_spp}.exr")
    if not (a.reuse_reference and os.path.exists(ref_path)):
        log(f"{name}: mist reference, {a.reference_spp} spp")
        # Independent samples whatever the runs use: the floor below comes from the
        # reference's variance channels, which only independent samples make exact.
        result["reference"] = render_mist(
            a, scene, ref_path, seed=1000, spp=a.reference_spp,
            settings=mist_settings(["sampler=independent"], base=a.mist_settings))
    ref = exr.read_exr(ref_path)
    floor = image_stats.reference_floor(ref)
    result["reference_relmse_floor"] = floor

    if a.repeats > 0:
        result.update(equal_time_runs(a, name, scene, work, script, ref))
        m, c = result["mist"], result["cycles"]
        result["relmse_ratio_mist_over_cycles"] = m["relmse"] / c["relmse"]
        if c["relmse"] > floor and m["relmse"] > floor:
            result["relmse_ratio_less_floor"] = (m["relmse"] - floor) / (c["relmse"] - floor)
            # The same with the reference's noise taken out of both errors.
            result["efficiency_ratio_less_floor"] = (
                (c["relmse"] - floor) * c["seconds"]) / ((m["relmse"] - floor) * m["seconds"])
        result["efficiency_ratio_mist_over_cycles"] = m["efficiency"] / c["efficiency"]

    if a.verify_scale:
        log(f"{name}: scale check, Cycles {a.verify_scale} s x 2 seeds")
        paths = [os.path.join(work, f"cycles_long_{s}.exr") for s in (11, 12)]
        runs = [render_cycles(a, script, p, seed=s, seconds=a.verify_scale)
                for p, s in zip(paths, (11, 12))]
        check = image_stats.scale_check(exr.read_exr(paths[0]), exr.read_exr(paths[1]), ref,
                                        block=a.block)
        check["cycles_spp"] = [r["spp"] for r in runs]
        result["scale_check"] = check
    return result


def print_table(results, a):
    if a.repeats > 0:
        print(f"mist vs Cycles at equal time: {a.seconds} s, {a.threads} threads, mean of "
              f"{a.repeats} seeds; reference {a.reference_spp} spp (mist). relMSE = "
              f"(x - ref)^2 / (ref^2 + 0.01); 'less floor' subtracts the reference's own noise.")
        print(f"{'scene':16} {'mist spp':>8} {'mist s':>7} {'Cyc spp':>8} {'Cyc s':>7} "
              f"{'mist relMSE':>12} {'Cyc relMSE':>12} {'ref floor':>10} {'mist/Cyc':>9} "
              f"{'less floor':>10} {'eff x':>7} {'less floor':>10}")
        for r in results:
            m, c = r["mist"], r["cycles"]
            less = r.get("relmse_ratio_less_floor")
            eff_less = r.get("efficiency_ratio_less_floor")
            print(f"{os.path.basename(r['scene'])[:-5]:16} {m['spp']:>8.0f} {m['seconds']:>7.2f} "
                  f"{c['spp']:>8.0f} {c['seconds']:>7.2f} {m['relmse']:>12.5g} "
                  f"{c['relmse']:>12.5g} {r['reference_relmse_floor']:>10.3g} "
                  f"{r['relmse_ratio_mist_over_cycles']:>9.3f} "
                  f"{(f'{less:.3f}' if less else '-'):>10} "
                  f"{r['efficiency_ratio_mist_over_cycles']:>7.2f} "
                  f"{(f'{eff_less:.2f}' if eff_less else '-'):>10}")
    for r in results:
        s = r.get("scale_check")
        if not s:
            continue
        ratios = ", ".join(f"{c} {v['ratio']:.4f} +- {v['ratio_se']:.1g}"
                           for c, v in s["channels"].items())
        print(f"scale {os.path.basename(r['scene'])[:-5]}: Cycles / mist sums {ratios}; "
              f"{s['blocks_tested']} tile-channels of {s['block']}px, max |Z| "
              f"{s['block_max_abs_z']:.2f} (critical {s['critical_abs_z']:.2f}; "
              f"{s['blocks_over_critical']} over it; "
              f"{s['blocks_passing_only_by_precision']} pass only by the {s['precision']:g} "
              f"precision floor; max relative tile difference {s['block_max_rel_diff']:.2g}), "
              f"image max |Z| {s['image_max_abs_z']:.2f}: "
              f"{'consistent' if s['consistent'] else 'DIFFERENT'}")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scenes", nargs="*", default=DEFAULT_SCENES)
    p.add_argument("--seconds", type=float, default=6.0, help="equal-time budget per render")
    p.add_argument("--threads", type=int, default=os.cpu_count() or 1)
    p.add_argument("--reference-spp", type=int, default=2048)
    p.add_argument("--reuse-reference", action="store_true",
                   help="keep a reference already in --work")
    p.add_argument("--verify-scale", type=float, default=0.0, metavar="SECONDS",
                   help="also check Cycles against the reference at this time per seed")
    p.add_argument("--repeats", type=int, default=3,
                   help="equal-time render pairs per scene (seeds 1..N); 0: none")
    p.add_argument("--block", type=int, default=16, help="tile size of the scale check")
    p.add_argument("--bounce-offset", type=int, default=0,
                   help="diagnostic: add this to Cycles' max bounces (a wrong mapping)")
    p.add_argument("--mist-set", action="append", default=[], metavar="KEY=VALUE",
                   help="override one of mist's settings (repeatable), e.g. sampler=independent")
    p.add_argument("--mist", default="build/mist")
    p.add_argument("--blender", default="blender")
    p.add_argument("--sphere-subdivisions", type=int, default=6)
    p.add_argument("--work", default="build/cycles-compare")
    p.add_argument("-o", "--output", help="results JSON")
    a = p.parse_args(argv)
    a.mist_settings = mist_settings(a.mist_set)
    if shutil.which(a.blender) is None:
        log(f"compare.py: '{a.blender}' is not on PATH; bench/cycles/install-blender installs "
            f"Debian's Blender 3.4")
        return 3
    a.work = os.path.abspath(a.work)
    results = []
    try:
        for scene in a.scenes:
            results.append(compare_scene(a, scene))
    except (RuntimeError, export_blender.ExportError, exr.ExrError) as e:
        log(str(e))
        return 2
    print_table(results, a)
    if a.output:
        meta = {"seconds": a.seconds, "threads": a.threads, "reference_spp": a.reference_spp,
                "repeats": a.repeats, "bounce_offset": a.bounce_offset,
                "mist_settings": a.mist_settings, "nproc": os.cpu_count(),
                "loadavg_at_end": os.getloadavg(), "results": results}
        with open(a.output, "w") as f:
            json.dump(meta, f, indent=2)
    return 0


if __name__ == "__main__":
    sys.exit(main())
