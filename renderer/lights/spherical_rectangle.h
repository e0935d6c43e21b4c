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
/// In double: the solid angle is a difference of angles that nearly cancel for a small or
/// distant rectangle, and in float that cancellation biased the sampled density by ~1 % at
/// grazing views.
struct SphericalRectangle {
    double x0 = 0, x1 = 0, y0 = 0, y1 = 0, z0 = 0;
    double b0 = 0, b1 = 0, k = 0;
    float solid_angle = 0;  ///< 0 when o lies in the rectangle's plane
};

namespace spherical_detail {
/// pi in double: with mist's float kPi in k below, every sampled angle was off by its rounding
/// (8.7e-8), which moved the sampled point by up to 1.2e-3 of the edge at the smallest solid
/// angles sampled so (wavefront_spherical_test.cpp).
inline constexpr double kPiDouble = 3.14159265358979323846;
struct D3 {
    double x, y, z;
};
inline D3 cross(D3 a, D3 b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double dot(D3 a, D3 b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}
/// atan(x y / (h r)) for the rectangle's corner (x, y), h below o's height and r from o. At
/// that corner the planes through o and the two edges that meet there make the interior angle
/// of the spherical rectangle; its cosine is +-x y / (l1 l2) and its sine h r / (l1 l2), so the
/// angle is atan2(h r, +-x y) = pi/2 -+ corner_term, with full precision where acos has none.
inline double corner_term(double x, double y, double h) {
    return std::atan(x * y / (h * std::sqrt(x * x + y * y + h * h)));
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
    // Ureña et al.'s interior angles g0..g3 (at the corners (x1, y0), (x1, y1), (x0, y1),
    // (x0, y0)) are pi/2 - t10, pi/2 + t11, pi/2 - t01 and pi/2 + t00 in the terms of
    // corner_term. Their sum minus 2 pi, the solid angle, is then the classic sum of four
    // arctangents, and k = 2 pi - g2 - g3.
    const double h = -r.z0;
    const double t00 = corner_term(r.x0, r.y0, h), t10 = corner_term(r.x1, r.y0, h),
                 t11 = corner_term(r.x1, r.y1, h), t01 = corner_term(r.x0, r.y1, h);
    // b0, b1: the z components of the unit normals of the planes through o and the edges
    // y = y0 and y = y1.
    r.b0 = -r.y0 / std::sqrt(h * h + r.y0 * r.y0);
    r.b1 = r.y1 / std::sqrt(h * h + r.y1 * r.y1);
    r.k = kPiDouble + t01 - t00;
    r.solid_angle = float((t11 - t10) + (t00 - t01));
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
