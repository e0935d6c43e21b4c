#pragma once
// Shared by the quad light tests: the ray/parallelogram intersection that turns a direction
// from a reference point into the point of the light it sees, so that the solid-angle pdf can
// be written as a density over directions.
#include <cmath>
#include <optional>

#include "renderer/lights/quad_light.h"

namespace mist::test {

/// Where the ray p + t w (t > 0) meets the parallelogram corner + a edge_ab + b edge_ac,
/// a, b in [0, 1]; nullopt if it misses. Möller-Trumbore in double.
inline std::optional<Vec3f> intersect_quad(const QuadLight& l, Vec3f p, Vec3f w) {
    struct D3 {
        double x, y, z;
    };
    auto d3 = [](Vec3f v) { return D3{v.x, v.y, v.z}; };
    auto sub = [](D3 a, D3 b) { return D3{a.x - b.x, a.y - b.y, a.z - b.z}; };
    auto dotd = [](D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; };
    auto crossd = [](D3 a, D3 b) {
        return D3{a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
    };
    const D3 e1 = d3(l.edge_ab), e2 = d3(l.edge_ac), dir = d3(w);
    const D3 pvec = crossd(dir, e2);
    const double det = dotd(e1, pvec);
    if (std::abs(det) < 1e-300) return std::nullopt;
    const D3 tvec = sub(d3(p), d3(l.corner));
    const double a = dotd(tvec, pvec) / det;
    if (a < 0 || a > 1) return std::nullopt;
    const D3 qvec = crossd(tvec, e1);
    const double b = dotd(dir, qvec) / det;
    if (b < 0 || b > 1) return std::nullopt;
    const double t = dotd(e2, qvec) / det;
    if (!(t > 0)) return std::nullopt;
    return Vec3f{float(p.x + t * dir.x), float(p.y + t * dir.y), float(p.z + t * dir.z)};
}

/// Solid-angle density of QuadLight::sample's directions from p: pdf_solid_angle at the point
/// the direction sees, 0 where it sees no light.
inline float quad_direction_pdf(const QuadLight& l, Vec3f p, Vec3f w,
                                QuadLightSampling mode = QuadLightSampling::Area) {
    const std::optional<Vec3f> y = intersect_quad(l, p, w);
    return y ? l.pdf_solid_angle(p, *y, mode) : 0.0f;
}

}  // namespace mist::test
