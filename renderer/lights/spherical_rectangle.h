#pragma once
// Uniform sampling of the solid angle a rectangle subtends (Ureña, Fajardo, King, "An
// Area-Preserving Parametrization for Spherical Rectangles", EGSR 2013). Sampling a quad light
// by area has a density over directions of d^2 / (cos A), which is far from constant when the
// shading point is close to the light (a ceiling around a light that faces it: the lit part of
// most rooms); uniform solid angle has none of that variation.
#include <algorithm>
#include <cmath>

#include "renderer/math/vec.h"

namespace mist {

/// The set-up of Ureña et al.'s algorithm for reference point o and the rectangle with corner s
/// and orthogonal edges ex, ey, in the rectangle's frame (x, y along the edges, z towards o).
/// In double: the solid angle is a sum of four angles near pi/2 minus 2 pi, and in float that
/// cancellation (and acos near +-1) biased the sampled density by ~1 % at grazing views.
struct SphericalRectangle {
    double x0 = 0, x1 = 0, y0 = 0, y1 = 0, z0 = 0;
    double b0 = 0, b1 = 0, k = 0;
    float solid_angle = 0;  ///< 0 when o lies in the rectangle's plane
};

namespace spherical_detail {
struct D3 {
    double x, y, z;
};
inline D3 cross(D3 a, D3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double dot(D3 a, D3 b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
inline D3 normalize(D3 a) {
    const double inv = 1.0 / std::sqrt(dot(a, a));
    return {a.x * inv, a.y * inv, a.z * inv};
}
/// The angle between unit vectors u and v, accurate near 0 and pi where acos is not (pbrt-v4
/// AngleBetween): from the half chord length.
inline double angle_between(D3 u, D3 v) {
    if (dot(u, v) < 0) {
        const D3 s{u.x + v.x, u.y + v.y, u.z + v.z};
        return kPi - 2.0 * std::asin(std::min(1.0, std::sqrt(dot(s, s)) / 2));
    }
    const D3 d{u.x - v.x, u.y - v.y, u.z - v.z};
    return 2.0 * std::asin(std::min(1.0, std::sqrt(dot(d, d)) / 2));
}
}  // namespace spherical_detail

inline SphericalRectangle spherical_rectangle(Vec3f o, Vec3f s, Vec3f ex, Vec3f ey) {
    using namespace spherical_detail;
    SphericalRectangle r;
    const D3 exd{ex.x, ex.y, ex.z}, eyd{ey.x, ey.y, ey.z};
    const double exl = std::sqrt(dot(exd, exd)), eyl = std::sqrt(dot(eyd, eyd));
    const D3 x{exd.x / exl, exd.y / exl, exd.z / exl}, y{eyd.x / eyl, eyd.y / eyl, eyd.z / eyl};
    const D3 z = cross(x, y);
    const D3 d{double(s.x) - o.x, double(s.y) - o.y, double(s.z) - o.z};
    r.x0 = dot(d, x);
    r.y0 = dot(d, y);
    r.z0 = dot(d, z);
    if (r.z0 > 0) r.z0 = -r.z0;  // z points from the rectangle's plane towards o
    if (!(r.z0 < 0)) return r;
    r.x1 = r.x0 + exl;
    r.y1 = r.y0 + eyl;
    const D3 v00{r.x0, r.y0, r.z0}, v01{r.x0, r.y1, r.z0}, v10{r.x1, r.y0, r.z0},
        v11{r.x1, r.y1, r.z0};
    // Normals of the planes through o and each edge, and the interior angles between them.
    const D3 n0 = normalize(cross(v00, v10)), n1 = normalize(cross(v10, v11)),
             n2 = normalize(cross(v11, v01)), n3 = normalize(cross(v01, v00));
    const auto interior = [](D3 a, D3 b) { return angle_between({-a.x, -a.y, -a.z}, b); };
    const double g0 = interior(n0, n1), g1 = interior(n1, n2), g2 = interior(n2, n3),
                 g3 = interior(n3, n0);
    r.b0 = n0.z;
    r.b1 = n2.z;
    r.k = 2.0 * kPi - g2 - g3;
    r.solid_angle = float(g0 + g1 - r.k);
    return r;
}

/// The point of uniform solid-angle density for u in [0,1)^2, as fractions (a, b) of the two
/// edges (the caller rebuilds it as s + a ex + b ey, on the exact rectangle). Needs
/// solid_angle > 0.
inline Vec2f sample_spherical_rectangle(const SphericalRectangle& r, Vec2f u) {
    // The column x: the sub-rectangle [x0, xu] spans solid angle u.x * S.
    const double au = double(u.x) * r.solid_angle + r.k;
    const double fu = (std::cos(au) * r.b0 - r.b1) / std::sin(au);
    double cu = std::copysign(1.0, fu) / std::sqrt(fu * fu + r.b0 * r.b0);
    cu = std::clamp(cu, -1.0, 1.0);
    double xu = -(cu * r.z0) / std::sqrt(std::max(1.0 - cu * cu, 1e-300));
    xu = std::clamp(xu, r.x0, r.x1);
    // The row y within that column, uniform in the projected height.
    const double dd = std::sqrt(xu * xu + r.z0 * r.z0);
    const double h0 = r.y0 / std::sqrt(dd * dd + r.y0 * r.y0);
    const double h1 = r.y1 / std::sqrt(dd * dd + r.y1 * r.y1);
    const double hv = h0 + double(u.y) * (h1 - h0), hv2 = hv * hv;
    const double yv = hv2 < 1.0 - 1e-12 ? hv * dd / std::sqrt(1.0 - hv2) : r.y1;
    const double a = (xu - r.x0) / (r.x1 - r.x0), b = (yv - r.y0) / (r.y1 - r.y0);
    return {float(std::clamp(a, 0.0, 1.0)), float(std::clamp(b, 0.0, 1.0))};
}

}  // namespace mist
