#!/usr/bin/env python3
"""How render time grows with pixels, spp, triangle count and light count.

Generates small `.test` scenes in a temporary folder, renders each with `mist render --stats`
and prints Markdown tables of seconds, samples/s and the growth factor against the previous row.
Usage: bench/growth.py [--mist build/mist] [--threads 2] [--quick]
Nothing here is a test; the numbers depend on the machine and its load.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import tempfile


def box(size, spp, settings=""):
    """A diffuse floor and back wall with a quad light, `size` = (w, h)."""
    return (
        f"size {size[0]} {size[1]}\nspp {spp}\nintegrator pathtracer\nmaxdepth 3\n"
        "nexteventestimation mis\ncamera 0 1 3 0 1 0 0 1 0 45\n" + settings +
        "maxverts 4\nvertex -1 -1 0\nvertex 1 -1 0\nvertex 1 1 0\nvertex -1 1 0\n"
        "diffuse 0.7 0.7 0.7\n"
        "pushTransform\ntranslate 0 0 -1\ntri 0 1 2\ntri 0 2 3\npopTransform\n"
        "pushTransform\nrotate 1 0 0 -90\ntri 0 1 2\ntri 0 2 3\npopTransform\n")


def grid_mesh(triangles):
    """A bumpy height field of about `triangles` triangles over the floor."""
    n = max(1, int(math.sqrt(triangles / 2)))
    lines = [f"maxverts {(n + 1) * (n + 1)}"]
    for j in range(n + 1):
        for i in range(n + 1):
            x, z = -1 + 2 * i / n, -1 + 2 * j / n
            y = 0.05 * math.sin(9 * x) * math.cos(7 * z) + 0.06
            lines.append(f"vertex {x:.6f} {y:.6f} {z:.6f}")
    lines.append("diffuse 0.5 0.6 0.7")
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i
            b, c, d = a + 1, a + n + 1, a + n + 2
            lines.append(f"tri {a} {c} {b}")
            lines.append(f"tri {b} {c} {d}")
    return "\n".join(lines) + "\n", 2 * n * n


def lights(count, total_power=10.0):
    """`count` small quad lights under the ceiling line, sharing `total_power` radiance."""
    side = max(1, int(math.ceil(math.sqrt(count))))
    out, k, edge = [], 0, 0.5 / side
    for j in range(side):
        for i in range(side):
            if k == count:
                break
            x, z = -0.25 + i * edge, -0.25 + j * edge
            le = total_power / count
            out.append(f"quadLight {x:.6f} 1.99 {z:.6f} 0 0 {edge:.6f} {edge:.6f} 0 0 "
                       f"{le:.6g} {le:.6g} {le:.6g}")
            k += 1
    return "\n".join(out) + "\n"


def render(mist, folder, name, text, threads):
    path = os.path.join(folder, name + ".test")
    with open(path, "w") as f:
        f.write(text)
    stats = os.path.join(folder, name + ".json")
    subprocess.run([mist, "render", path, "-o", os.path.join(folder, name + ".exr"),
                    "--threads", str(threads), "--seed", "1", "--stats", stats],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    with open(stats) as f:
        return json.load(f)


def table(title, unit, rows):
    print(f"\n| {title} | seconds | Msamples/s | x time vs previous |")
    print("| --- | --- | --- | --- |")
    prev = None
    for label, st in rows:
        secs = st["seconds"]
        msps = st["samples"] / max(secs, 1e-9) / 1e6
        growth = f"{secs / prev:.2f}" if prev else "-"
        print(f"| {label} {unit} | {secs:.3f} | {msps:.3f} | {growth} |")
        prev = secs


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mist", default="build/mist")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--quick", action="store_true", help="fewer, smaller rows")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory(prefix="mist-growth-") as d:
        r = lambda name, text: render(a.mist, d, name, text, a.threads)
        light1 = lights(1)
        sizes = [(64, 64), (128, 128), (256, 256)] + ([] if a.quick else [(512, 512)])
        table("pixels", "", [(f"{w}x{h}", r(f"px{w}", box((w, h), 16) + light1))
                             for w, h in sizes])
        spps = [4, 16, 64] + ([] if a.quick else [256])
        table("spp", "", [(str(s), r(f"spp{s}", box((128, 128), s) + light1)) for s in spps])
        tris = [1_000, 10_000, 100_000] + ([] if a.quick else [1_000_000])
        rows = []
        for t in tris:
            mesh, actual = grid_mesh(t)
            rows.append((f"{actual:,}", r(f"tri{t}", box((128, 128), 16) + light1 + mesh)))
        table("triangles", "", rows)
        counts = [1, 10, 100, 1000] + ([] if a.quick else [10000])
        table("quad lights", "", [(str(c), r(f"lights{c}", box((128, 128), 16) + lights(c)))
                                  for c in counts])


if __name__ == "__main__":
    sys.exit(main())
