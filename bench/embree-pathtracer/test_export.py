#!/usr/bin/env python3
"""Tests of the Embree-tutorial exporter and of the ray shim (Embree's tutorial itself is not needed).

    python3 bench/embree-pathtracer/test_export.py --mist build/mist --shim build/embree-pathtracer/ray_shim.so

The exported XML must hold the triangles and point lights the .test file declares, counted here from
the file's own commands (independently of mist's reader), and what the tutorial cannot render must
be refused at its line. The shim must count exactly the rays mist counts itself (`--stats`), and its
replay must trace as many rays as it recorded. If Embree's tutorial is installed, it renders the
exported scene under the shim too.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.dont_write_bytecode = True  # keep the source tree clean

MIST = os.path.join(ROOT, "build", "mist")
SHIM = os.path.join(ROOT, "build", "embree-pathtracer", "ray_shim.so")
EXPORTER = os.path.join(HERE, "export_embree.py")
CORNELL = os.path.join(HERE, "scenes", "cornell_point.test")


def run_exporter(scene, xml):
    return subprocess.run([sys.executable, EXPORTER, scene, "-o", xml, "--mist", MIST],
                          capture_output=True, text=True, check=False)


def declared(path):
    """(triangles, point-light positions) from the .test commands themselves."""
    triangles, points = 0, []
    with open(path) as f:
        for line in f:
            w = line.split("#", 1)[0].split()
            if w and w[0] in ("tri", "trinormal"):
                triangles += 1
            elif w and w[0] == "point":
                points.append([float(x) for x in w[1:4]])
    return triangles, points


def under_shim(command, work, **env):
    report = os.path.join(work, "shim.json")
    done = subprocess.run(command, capture_output=True, text=True, check=False,
                          env=dict(os.environ, LD_PRELOAD=SHIM, MIST_RAY_SHIM_OUT=report, **env))
    if done.returncode != 0:
        raise AssertionError(f"{command}: exit {done.returncode}: {done.stderr[-500:]}")
    with open(report) as f:
        return json.load(f)


class Exporter(unittest.TestCase):
    def setUp(self):
        self.work = tempfile.mkdtemp()

    def tearDown(self):
        shutil.rmtree(self.work)

    def test_cornell_box_is_exported_whole(self):
        xml = os.path.join(self.work, "cornell.xml")
        done = run_exporter(CORNELL, xml)
        self.assertEqual(done.returncode, 0, done.stderr)
        root = ET.parse(xml).getroot()
        meshes = root.findall("TriangleMesh")
        triangles, points = declared(CORNELL)
        self.assertEqual(sum(len(m.find("triangles").text.split()) // 3 for m in meshes), triangles)
        for mesh in meshes:
            self.assertEqual(mesh.find("material/code").text, '"OBJ"')
            indices = [int(i) for i in mesh.find("triangles").text.split()]
            self.assertLess(max(indices), len(mesh.find("positions").text.split()) // 3)
        lights = root.findall("PointLight")
        self.assertEqual(len(lights), len(points))
        for light, position in zip(lights, points):
            space = [float(x) for x in light.find("AffineSpace").text.split()]
            self.assertEqual([space[3], space[7], space[11]], position)
        args = done.stdout.split()
        self.assertEqual(args[:2], ["-i", xml])
        self.assertEqual(args[args.index("--vp") + 1:args.index("--vp") + 4], ["0.0", "1.0", "3.0"])
        self.assertEqual(args[args.index("--size") + 1:args.index("--size") + 3], ["256", "256"])
        self.assertEqual(args[args.index("--max-path-length") + 1], "5")

    def test_what_the_tutorial_cannot_render_is_refused_at_its_line(self):
        scene = os.path.join(ROOT, "scenes", "bench", "veach_mis.test")
        done = run_exporter(scene, os.path.join(self.work, "veach.xml"))
        self.assertEqual(done.returncode, 2)
        self.assertIn(f"{scene}:79: tri: ggx material", done.stderr)
        self.assertIn(f"{scene}:105: quadLight: quad light", done.stderr)
        self.assertIn("nexteventestimation on", done.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.work, "veach.xml")))

    def test_point_light_falloff_must_be_physical(self):
        with open(CORNELL) as f:
            text = f.read().replace("attenuation 0 0 1\n", "")
        scene = os.path.join(self.work, "constant_falloff.test")
        with open(scene, "w") as f:
            f.write(text)
        line = text.splitlines().index("point 0 1.5 0 3 3 3") + 1
        done = run_exporter(scene, os.path.join(self.work, "out.xml"))
        self.assertEqual(done.returncode, 2)
        self.assertIn(f"{scene}:{line}: point: attenuation 1.0 0.0 0.0", done.stderr)


class Shim(unittest.TestCase):
    def setUp(self):
        self.work = tempfile.mkdtemp()

    def tearDown(self):
        shutil.rmtree(self.work)

    def mist(self, *extra):
        return [MIST, "render", CORNELL, "--spp", "4", "-o", os.path.join(self.work, "m.exr"), *extra]

    def test_counts_exactly_the_rays_mist_counts(self):
        stats = os.path.join(self.work, "stats.json")
        report = under_shim(self.mist("--threads", "2", "--stats", stats), self.work)
        with open(stats) as f:
            mist_rays = json.load(f)["rays"]
        self.assertEqual(report["rays"], mist_rays)
        self.assertEqual(report["rays"], report["intersect"] + report["occluded"] + report["packet_lanes"]
                         + report["occluded_packet_lanes"])
        # Shadow rays one by one (the specialised kernel) or as packets (the wavefront kernel).
        self.assertGreater(report["occluded"] + report["occluded_packet_lanes"], 0)
        self.assertGreater(report["packets"], 0)
        self.assertEqual(report["replay"], [])

    def test_replays_what_it_recorded(self):
        report = under_shim(self.mist("--threads", "2"), self.work, MIST_RAY_SHIM_RECORD="20000",
                            MIST_RAY_SHIM_SKIP="50000")
        # One replay per thread that traced 70000 rays: usually both of the 1.9 M, but on a
        # loaded machine one thread can take nearly every tile. (This test failed once in a
        # parallel ctest beside a sanitizer build, its output not kept; this is the likeliest
        # cause, not a proven one: 10 runs under load did not repeat it.)
        self.assertIn(len(report["replay"]), (1, 2))
        for replay in report["replay"]:
            # A packet can take the recording up to 7 rays past the limit.
            self.assertGreaterEqual(replay["rays"], 20000)
            self.assertLess(replay["rays"], 20000 + 8)
            self.assertEqual(replay["rays"],
                             replay["intersect"] + replay["occluded"] + replay["packet_lanes"]
                             + replay["occluded_packet_lanes"])
            self.assertGreater(replay["seconds"], 0.0)

    def test_stream_replay_traces_the_same_recording(self):
        report = under_shim(self.mist("--threads", "1"), self.work, MIST_RAY_SHIM_RECORD="20000",
                            MIST_RAY_SHIM_SKIP="50000", MIST_RAY_SHIM_STREAM="32")
        self.assertEqual(len(report["replay"]), 1)
        self.assertGreater(report["replay"][0]["stream_seconds"], 0.0)
        without = under_shim(self.mist("--threads", "1"), self.work, MIST_RAY_SHIM_RECORD="20000",
                             MIST_RAY_SHIM_SKIP="50000")
        self.assertEqual(without["replay"][0]["stream_seconds"], 0.0)
        self.assertEqual(without["replay"][0]["rays"], report["replay"][0]["rays"])

    @unittest.skipUnless(shutil.which("pathtracer"), "Embree's tutorial is not installed")
    def test_embree_tutorial_renders_the_export_under_the_shim(self):
        xml = os.path.join(self.work, "cornell.xml")
        args = run_exporter(CORNELL, xml).stdout.split()
        spp = args.index("--spp")
        args[spp + 1] = "2"
        report = under_shim(["pathtracer", *args, "--threads", "1", "-o", os.path.join(self.work, "t.tga")],
                            self.work, MIST_RAY_SHIM_RECORD="10000")
        # Every path starts with one camera ray: 256 x 256 pixels x 2 spp.
        self.assertGreaterEqual(report["intersect"], 256 * 256 * 2)
        self.assertEqual(len(report["replay"]), 1)


def main():
    global MIST, SHIM
    p = argparse.ArgumentParser()
    p.add_argument("--mist", default=MIST)
    p.add_argument("--shim", default=SHIM)
    a, rest = p.parse_known_args()
    MIST, SHIM = os.path.abspath(a.mist), os.path.abspath(a.shim)
    unittest.main(argv=[sys.argv[0], *rest])


if __name__ == "__main__":
    main()
