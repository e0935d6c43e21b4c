#pragma once
// Field-by-field comparison of two SceneDescs for the JSON round-trip tests. Floats are compared
// with == (so -0 equals +0, as the renderer cannot tell them apart either); material names and
// source locations are ignored, since the JSON writer invents names and the readers record where
// each object came from.
#include <sstream>
#include <string>
#include <vector>

#include "renderer/scene/scene_desc.h"

namespace mist::test {

inline std::string str(Vec3f v) {
    std::ostringstream s;
    s.precision(9);
    s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
    return s.str();
}
inline std::string str(Rgb c) {
    return str(Vec3f{c.r, c.g, c.b});
}

inline bool same_material(MaterialDesc a, MaterialDesc b) {
    a.name.clear();
    b.name.clear();
    return a == b;
}

inline std::string str(const MaterialDesc& m) {
    std::ostringstream s;
    s.precision(9);
    s << (m.brdf == BrdfKind::Ggx ? "ggx" : "phong") << " kd" << str(m.diffuse) << " ks"
      << str(m.specular) << " s=" << m.shininess << " alpha=" << m.roughness << " e"
      << str(m.emission) << " ka" << str(m.ambient);
    return s.str();
}

/// Every difference between `a` and `b` (at most `limit`, then a count), empty when equal.
inline std::vector<std::string> scene_differences(const SceneDesc& a, const SceneDesc& b,
                                                  size_t limit = 12) {
    std::vector<std::string> out;
    size_t total = 0;
    auto diff = [&](const std::string& what) {
        if (out.size() < limit) out.push_back(what);
        ++total;
    };
    auto vec = [&](const std::string& what, Vec3f x, Vec3f y) {
        if (!(x == y)) diff(what + ": " + str(x) + " vs " + str(y));
    };
    auto rgb = [&](const std::string& what, Rgb x, Rgb y) {
        if (!(x == y)) diff(what + ": " + str(x) + " vs " + str(y));
    };
    auto num = [&](const std::string& what, double x, double y) {
        if (!(x == y)) {
            std::ostringstream s;
            s.precision(9);
            s << what << ": " << x << " vs " << y;
            diff(s.str());
        }
    };
    auto count = [&](const std::string& what, size_t x, size_t y) {
        if (x != y) diff(what + " count: " + std::to_string(x) + " vs " + std::to_string(y));
        return x == y;
    };

    const CameraDesc &ca = a.camera, &cb = b.camera;
    vec("camera.eye", ca.eye, cb.eye);
    vec("camera.look_at", ca.look_at, cb.look_at);
    vec("camera.up", ca.up, cb.up);
    num("camera.fovy", ca.fovy_degrees, cb.fovy_degrees);
    num("camera.width", ca.width, cb.width);
    num("camera.height", ca.height, cb.height);
    if (a.output != b.output) diff("output: '" + a.output + "' vs '" + b.output + "'");

    if (count("materials", a.materials.size(), b.materials.size()))
        for (size_t i = 0; i < a.materials.size(); ++i)
            if (!same_material(a.materials[i], b.materials[i]))
                diff("materials[" + std::to_string(i) + "]: " + str(a.materials[i]) + " vs " +
                     str(b.materials[i]));

    if (count("meshes", a.meshes.size(), b.meshes.size()))
        for (size_t i = 0; i < a.meshes.size(); ++i) {
            const MeshDesc &ma = a.meshes[i], &mb = b.meshes[i];
            const std::string p = "meshes[" + std::to_string(i) + "]";
            if (count(p + ".positions", ma.positions.size(), mb.positions.size()))
                for (size_t k = 0; k < ma.positions.size(); ++k)
                    vec(p + ".positions[" + std::to_string(k) + "]", ma.positions[k],
                        mb.positions[k]);
            if (count(p + ".normals", ma.normals.size(), mb.normals.size()))
                for (size_t k = 0; k < ma.normals.size(); ++k)
                    vec(p + ".normals[" + std::to_string(k) + "]", ma.normals[k], mb.normals[k]);
            if (count(p + ".triangles", ma.triangles.size(), mb.triangles.size()))
                for (size_t k = 0; k < ma.triangles.size(); ++k)
                    if (ma.triangles[k] != mb.triangles[k])
                        diff(p + ".triangles[" + std::to_string(k) + "]");
            if (count(p + ".triangle_materials", ma.triangle_materials.size(),
                      mb.triangle_materials.size()))
                for (size_t k = 0; k < ma.triangle_materials.size(); ++k)
                    num(p + ".triangle_materials[" + std::to_string(k) + "]",
                        ma.triangle_materials[k], mb.triangle_materials[k]);
        }

    if (count("spheres", a.spheres.size(), b.spheres.size()))
        for (size_t i = 0; i < a.spheres.size(); ++i) {
            const SphereDesc &sa = a.spheres[i], &sb = b.spheres[i];
            const std::string p = "spheres[" + std::to_string(i) + "]";
            vec(p + ".center", sa.center, sb.center);
            num(p + ".radius", sa.radius, sb.radius);
            num(p + ".material", sa.material, sb.material);
            for (int r = 0; r < 4; ++r)
                for (int c = 0; c < 4; ++c)
                    num(p + ".world_from_object[" + std::to_string(r) + "][" + std::to_string(c) +
                            "]",
                        sa.world_from_object.m[r][c], sb.world_from_object.m[r][c]);
        }

    if (count("quad_lights", a.quad_lights.size(), b.quad_lights.size()))
        for (size_t i = 0; i < a.quad_lights.size(); ++i) {
            const std::string p = "quad_lights[" + std::to_string(i) + "]";
            vec(p + ".corner", a.quad_lights[i].corner, b.quad_lights[i].corner);
            vec(p + ".edge_ab", a.quad_lights[i].edge_ab, b.quad_lights[i].edge_ab);
            vec(p + ".edge_ac", a.quad_lights[i].edge_ac, b.quad_lights[i].edge_ac);
            rgb(p + ".radiance", a.quad_lights[i].radiance, b.quad_lights[i].radiance);
        }
    if (count("point_lights", a.point_lights.size(), b.point_lights.size()))
        for (size_t i = 0; i < a.point_lights.size(); ++i) {
            const std::string p = "point_lights[" + std::to_string(i) + "]";
            vec(p + ".position", a.point_lights[i].position, b.point_lights[i].position);
            rgb(p + ".intensity", a.point_lights[i].intensity, b.point_lights[i].intensity);
            vec(p + ".attenuation", a.point_lights[i].attenuation, b.point_lights[i].attenuation);
        }
    if (count("directional_lights", a.directional_lights.size(), b.directional_lights.size()))
        for (size_t i = 0; i < a.directional_lights.size(); ++i) {
            const std::string p = "directional_lights[" + std::to_string(i) + "]";
            vec(p + ".direction", a.directional_lights[i].direction,
                b.directional_lights[i].direction);
            rgb(p + ".radiance", a.directional_lights[i].radiance,
                b.directional_lights[i].radiance);
        }
    if (total > out.size())
        out.push_back("... " + std::to_string(total - out.size()) + " more differences");
    return out;
}

/// The differences as one message for a failed expectation.
inline std::string join_differences(const std::vector<std::string>& d) {
    std::string s;
    for (const std::string& line : d) s += "  " + line + "\n";
    return s;
}

}  // namespace mist::test
