#pragma once
// What every fuzz target checks beyond "no crash, no sanitizer report": a scene a reader accepts
// is one the renderer can take (finite numbers, indices in range, a sane film), and a rejected
// input gets located diagnostics. A failed check prints why and aborts, which libFuzzer records
// as a crash with the input that caused it.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "formats/diagnostics.h"
#include "renderer/scene/scene_desc.h"

namespace mist::fuzz {

[[noreturn]] inline void fail(const std::string& what) {
    std::fprintf(stderr, "fuzz oracle failed: %s\n", what.c_str());
    std::fflush(stderr);
    std::abort();
}

#define MIST_FUZZ_EXPECT(cond, what)                                         \
    do {                                                                     \
        if (!(cond)) ::mist::fuzz::fail(std::string(#cond) + ": " + (what)); \
    } while (0)

inline bool finite(Vec3f v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
inline bool finite(Rgb c) {
    return std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b);
}
inline bool finite(const Mat4& m) {
    for (const auto& row : m.m)
        for (float x : row)
            if (!std::isfinite(x)) return false;
    return true;
}

/// A scene a reader accepted: everything the renderer indexes is in range, every number finite.
inline void check_scene(const SceneDesc& s) {
    const CameraDesc& c = s.camera;
    MIST_FUZZ_EXPECT(c.width >= 1 && c.height >= 1 && c.width <= 16384 && c.height <= 16384,
                     std::to_string(c.width) + "x" + std::to_string(c.height));
    MIST_FUZZ_EXPECT(finite(c.eye) && finite(c.look_at) && finite(c.up), "camera");
    MIST_FUZZ_EXPECT(c.fovy_degrees > 0 && c.fovy_degrees < 180, "fovy");
    const size_t n_materials = s.materials.size();
    for (const MaterialDesc& m : s.materials) {
        MIST_FUZZ_EXPECT(
            finite(m.diffuse) && finite(m.specular) && finite(m.emission) && finite(m.ambient),
            "material colour");
        MIST_FUZZ_EXPECT(std::isfinite(m.shininess) && m.shininess >= 0, "shininess");
        MIST_FUZZ_EXPECT(std::isfinite(m.roughness) && m.roughness >= 0, "roughness");
    }
    for (const MeshDesc& m : s.meshes) {
        MIST_FUZZ_EXPECT(!m.triangles.empty(), "empty mesh");
        MIST_FUZZ_EXPECT(m.triangle_materials.size() == m.triangles.size(), "triangle materials");
        MIST_FUZZ_EXPECT(m.normals.empty() || m.normals.size() == m.positions.size(), "normals");
        for (Vec3f p : m.positions) MIST_FUZZ_EXPECT(finite(p), "vertex position");
        for (Vec3f n : m.normals) MIST_FUZZ_EXPECT(finite(n), "vertex normal");
        for (const auto& t : m.triangles)
            for (uint32_t i : t) MIST_FUZZ_EXPECT(i < m.positions.size(), "triangle index");
        for (uint32_t k : m.triangle_materials) MIST_FUZZ_EXPECT(k < n_materials, "material index");
    }
    for (const SphereDesc& sp : s.spheres) {
        MIST_FUZZ_EXPECT(finite(sp.center) && std::isfinite(sp.radius) && sp.radius > 0, "sphere");
        MIST_FUZZ_EXPECT(finite(sp.world_from_object), "sphere transform");
        MIST_FUZZ_EXPECT(sp.material < n_materials, "sphere material");
    }
    for (const QuadLightDesc& q : s.quad_lights)
        MIST_FUZZ_EXPECT(
            finite(q.corner) && finite(q.edge_ab) && finite(q.edge_ac) && finite(q.radiance),
            "quad light");
    for (const PointLightDesc& p : s.point_lights)
        MIST_FUZZ_EXPECT(finite(p.position) && finite(p.intensity) && finite(p.attenuation),
                         "point light");
    for (const DirectionalLightDesc& d : s.directional_lights)
        MIST_FUZZ_EXPECT(finite(d.direction) && finite(d.radiance), "directional light");
}

/// A rejected input: at least one diagnostic, each located (its location starts with one of the
/// given prefixes: a file name, or "/" for a JSON pointer) and with a message.
inline void check_located(const InputError& e, std::initializer_list<std::string_view> prefixes) {
    MIST_FUZZ_EXPECT(!e.diagnostics().empty(), "InputError without diagnostics");
    for (const Diagnostic& d : e.diagnostics()) {
        // The summary line after 50 errors names no place of its own.
        bool located = d.message == "too many errors; stopping";
        for (std::string_view p : prefixes) located = located || d.location.starts_with(p);
        MIST_FUZZ_EXPECT(located, "unlocated diagnostic '" + d.to_string() + "'");
        MIST_FUZZ_EXPECT(!d.message.empty(), "empty message at " + d.location);
    }
}

}  // namespace mist::fuzz
