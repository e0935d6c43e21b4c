#!/usr/bin/env python3
"""Exports a mist scene (.test or .json) to the XML scene and command line of Embree's tutorial path
tracer (Debian package embree-tools, /usr/bin/pathtracer), so that both renderers trace the same
scene from the same camera.

The tutorial renders triangle meshes with OBJ materials (a Lambert lobe plus a Phong lobe) lit by
point lights, and does next-event estimation without MIS. What it cannot render is refused with the
element's location (file:line, or a JSON pointer), never approximated:
  - spheres (mist traces them as Embree user geometry; the XML loader has no sphere);
  - GGX materials, emissive or ambient surfaces;
  - quad and directional lights (the tutorial drops an XML QuadLight: it renders black);
  - a point light with attenuation other than 0 0 1 (the tutorial's falloff is 1/d^2).

The scene is read by `mist convert` (mist's reader is the definition of both formats), as the
Blender exporter in bench/cycles does.

    python3 export_embree.py scene.test -o scene.xml --mist build/mist
    # prints the pathtracer arguments: -i scene.xml --vp ... --size W H --spp N --max-path-length D
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "cycles"))
from export_blender import ExportError, mist_convert  # noqa: E402,F401 (compare.py uses both)
from scene_locations import scan  # noqa: E402


def _numbers(values):
    return " ".join(repr(float(v)) for v in values)


def _transform_point(matrix, p):
    return [sum(matrix[r][c] * p[c] for c in range(3)) + matrix[r][3] for r in range(3)]


def _mesh_matrix(obj, pointer, problems):
    """The mesh's object-to-world matrix: only `matrix` steps are understood (what convert writes)."""
    steps = obj.get("transform", [])
    matrix = [[1.0 if r == c else 0.0 for c in range(4)] for r in range(4)]
    for i, step in enumerate(steps):
        if "matrix" not in step:
            problems.append(f"{pointer}/transform/{i}: only matrix steps can be exported")
            continue
        m = step["matrix"]
        matrix = [[sum(m[r][k] * matrix[k][c] for k in range(4)) for c in range(4)] for r in range(4)]
    return matrix


def _material_xml(name, m, where, problems):
    if m["type"] != "phong":
        problems.append(f"{where}: {m['type']} material: the tutorial has Lambert + Phong (OBJ) only")
    if any(m["emission"]) or any(m["ambient"]):
        problems.append(f"{where}: emission or ambient: the tutorial has no emissive surfaces")
    return ('<material><code>"OBJ"</code><parameters>'
            f'<float3 name="Kd">{_numbers(m["kd"])}</float3>'
            f'<float3 name="Ks">{_numbers(m["ks"])}</float3>'
            f'<float name="Ns">{float(m["shininess"])!r}</float>'
            '</parameters></material>')


def export(doc, locations):
    """(xml text, pathtracer arguments without -i) or ExportError listing every problem."""
    problems = []
    meshes = []
    for index, obj in enumerate(doc["objects"]):
        pointer = f"/objects/{index}"
        if obj["type"] != "mesh":
            problems.append(f"{locations.path}: object {index} (mist convert's {pointer}): "
                            f"{obj['type']}: the tutorial's XML scene has triangle meshes only")
            continue
        matrix = _mesh_matrix(obj, pointer, problems)
        vertices = [_transform_point(matrix, v) for v in obj["vertices"]]
        names = obj.get("materials") or [obj["material"]]
        per_triangle = obj.get("triangle_materials") or [0] * len(obj["triangles"])
        for slot, name in enumerate(names):
            triangles = [t for t, s in zip(obj["triangles"], per_triangle) if s == slot]
            if not triangles:
                continue
            material = doc["materials"][name]
            where = locations.of_material(material, name)
            meshes.append("<TriangleMesh>" + _material_xml(name, material, where, problems)
                          + f"<positions>{_numbers(c for v in vertices for c in v)}</positions>"
                          + "<triangles>" + " ".join(str(i) for t in triangles for i in t)
                          + "</triangles></TriangleMesh>")
    lights = []
    counts = {"point": 0, "quad": 0, "directional": 0}
    for light in doc["lights"]:
        kind = light["type"]
        where = locations.of_light(kind, counts[kind])
        counts[kind] += 1
        if kind != "point":
            problems.append(f"{where}: {kind} light: the tutorial renders XML point lights only")
            continue
        if list(light["attenuation"]) != [0.0, 0.0, 1.0]:
            problems.append(f"{where}: attenuation {_numbers(light['attenuation'])}: the tutorial's "
                            "point light falls off as 1/d^2 (attenuation 0 0 1)")
        p = light["position"]
        lights.append(f"<PointLight><AffineSpace>1 0 0 {p[0]!r} 0 1 0 {p[1]!r} 0 0 1 {p[2]!r}"
                      f"</AffineSpace><I>{_numbers(light['intensity'])}</I></PointLight>")
    settings = doc["settings"]
    if settings["integrator"] != "pathtracer" or settings["nee"] != "on":
        problems.append(f"{locations.of_setting('integrator')}: the tutorial is a path tracer with "
                        "next-event estimation and no MIS: use integrator pathtracer, "
                        "nexteventestimation on")
    if settings["russian_roulette"]:
        problems.append(f"{locations.of_setting('max_depth')}: russian roulette: the tutorial has "
                        "none (it stops at the path length, or a throughput under 0.01)")
    if problems:
        raise ExportError(problems)
    camera = doc["camera"]
    xml = '<?xml version="1.0"?>\n<scene>\n' + "\n".join(meshes + lights) + "\n</scene>\n"
    args = ["--vp", *map(repr, map(float, camera["eye"])), "--vi",
            *map(repr, map(float, camera["look_at"])), "--vu", *map(repr, map(float, camera["up"])),
            "--fov", repr(float(camera["fovy"])), "--size", str(camera["width"]),
            str(camera["height"]), "--spp", str(settings["spp"]), "--max-path-length",
            str(settings["max_depth"])]
    return xml, args


def export_file(mist, scene, xml_path):
    """Writes xml_path; returns the pathtracer arguments (with -i)."""
    doc = mist_convert(mist, scene)
    xml, args = export(doc, scan(scene))
    with open(xml_path, "w") as f:
        f.write(xml)
    return ["-i", xml_path, *args]


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scene", help="mist scene (.test or .json)")
    p.add_argument("-o", "--output", required=True, help="Embree XML scene to write")
    p.add_argument("--mist", default="build/mist", help="mist binary (for mist convert)")
    a = p.parse_args(argv)
    try:
        args = export_file(a.mist, a.scene, a.output)
    except ExportError as e:
        for problem in e.problems:
            print(problem, file=sys.stderr)
        return 2
    print(" ".join(args))
    return 0


if __name__ == "__main__":
    sys.exit(main())
