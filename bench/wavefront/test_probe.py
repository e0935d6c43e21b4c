#!/usr/bin/env python3
"""ctest wavefront_probe: the probe's 8-wide kernel renders what mist renders (its own Z-test of
the two images, which exits 1 when they differ), with a point light and NEE, with a quad light
and MIS, with Phong lobes, on all five of mist bench's scenes, on OBJ meshes with vertex normals, with a
directional light (NEE on and off, two light samples), with packets and with single rays, and the
probe refuses what the kernel cannot render and bad arguments with exit code 2 and a message.
Times are printed by the probe but never checked: it is a benchmark."""
import argparse
import json
import pathlib
import subprocess
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent.parent
SCENE = ROOT / "bench" / "embree-pathtracer" / "scenes" / "cornell_point.test"  # point light, NEE on
AREA_MIS = HERE / "scenes" / "cornell_area_mis.test"  # a large quad light, MIS
PHONG_MIS = HERE / "scenes" / "cornell_phong_mis.test"  # Lambert and Phong, quad light, MIS
SKIP = 77  # ctest SKIP_RETURN_CODE


def run(probe, *args):
    return subprocess.run([probe, *map(str, args)], capture_output=True, text=True, timeout=300)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--probe", required=True)
    probe = ap.parse_args().probe
    failures = []

    def expect(cond, what, result):
        if not cond:
            failures.append(f"{what}: rc {result.returncode}\n{result.stdout}{result.stderr}")

    # alpha 1e-4 family-wise: the images are deterministic per seed on one machine, but another
    # CPU (another Embree ISA, other rounding) draws other noise, and nine comparisons at 1 %
    # each would fail one run in eleven there by chance. The errors planted by hand to check
    # the comparison (README) gave |Z| 5.5 and more, above these critical values (4.9-5.3).
    quick = ("--repeats", 1, "--min-seconds", 0.01, "--threads", 2, "--alpha", 1e-4)
    r = run(probe, SCENE, "--spp", 4, *quick)
    if r.returncode == 3:
        print("skipped: " + r.stderr.strip())
        return SKIP
    expect(r.returncode == 0 and ": agree" in r.stdout, "packets: images agree", r)
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp) / "r.json"
        r = run(probe, SCENE, "--spp", 4, "--json", out, *quick)
        ok = r.returncode == 0 and out.exists()
        if ok:
            doc = json.loads(out.read_text())
            ok = (doc["images"]["agree"] and doc["spp"] == 4 and doc["threads"] == 2 and
                  doc["mist"]["rays_per_path"] > 1 and doc["wavefront"]["samples"] == 256 * 256 * 4)
        expect(ok, "--json writes the results", r)
    r = run(probe, SCENE, "--spp", 4, "--json", "/nonexistent-dir/r.json", *quick)
    expect(r.returncode == 2 and "cannot write" in r.stderr, "--json to a bad path is an error", r)
    r = run(probe, AREA_MIS, "--spp", 4, "--seed", 3, *quick)
    expect(r.returncode == 0 and ": agree" in r.stdout, "quad light, MIS: images agree", r)
    r = run(probe, PHONG_MIS, "--spp", 4, *quick)
    expect(r.returncode == 0 and ": agree" in r.stdout, "Phong, MIS: images agree", r)
    # mist bench's five scenes as they are: NEE off with hemisphere sampling, MIS with roulette,
    # Phong and GGX spheres (rebuilt by mist's sphere_hit, lane by lane), the dragon's 100k
    # triangles, the Veach plates' five lights.
    for bench_scene in ("cornell_simple", "cornell_mis", "dragon", "ggx_spheres", "veach_mis"):
        r = run(probe, ROOT / "scenes" / "bench" / f"{bench_scene}.test", "--spp", 8, *quick)
        expect(r.returncode == 0 and ": agree" in r.stdout, f"{bench_scene}: images agree", r)
    r = run(probe, SCENE, "--spp", 4, "--single-rays", "--seed", 0, *quick)
    expect(r.returncode == 0 and ": agree" in r.stdout and "8-wide/1" in r.stdout,
           "single rays: images agree", r)

    # OBJ meshes with vertex normals (shading normals).
    r = run(probe, ROOT / "scenes" / "meshes.json", "--spp", 4, *quick)
    expect(r.returncode == 0 and ": agree" in r.stdout, "meshes.json: images agree", r)

    with tempfile.TemporaryDirectory() as tmp:
        # A directional light beside the point light, under NEE on and off
        # (where every delta light is sampled at every vertex), and two light samples.
        for name, extra in (("directional", ""),
                            ("directional_nee_off", "nexteventestimation off\n"),
                            ("two_light_samples", "lightsamples 2\n")):
            scene = pathlib.Path(tmp) / f"{name}.test"
            scene.write_text(SCENE.read_text() + "\ndirectional 0 1 1 0.3 0.3 0.3\n" + extra)
            r = run(probe, scene, "--spp", 4, *quick)
            expect(r.returncode == 0 and ": agree" in r.stdout, f"{name}: images agree", r)
    r = run(probe, ROOT / "scenes" / "whitted_table.test", "--spp", 2)
    expect(r.returncode == 2 and "cannot render it: the integrator is not pathtracer" in r.stderr,
           "whitted_table.test refused", r)
    r = run(probe, ROOT / "no-such-scene.test")
    expect(r.returncode == 2 and "no-such-scene.test" in r.stderr, "missing file refused", r)
    for bad in (["--spp", "x"], ["--spp", "1"], ["--spp", "4x"], ["--min-seconds", "-1"],
                ["--alpha", "0"], ["--alpha", "1"], ["--what"]):
        r = run(probe, SCENE, *bad)
        expect(r.returncode == 2 and "usage:" in r.stderr, f"bad arguments {bad} refused", r)
    r = run(probe)
    expect(r.returncode == 2 and "usage:" in r.stderr, "no scene refused", r)

    for f in failures:
        print("FAIL " + f)
    print(f"{'FAILED' if failures else 'ok'}: {len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
