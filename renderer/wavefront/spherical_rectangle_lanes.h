#pragma once
// Ureña, Fajardo and King's spherical-rectangle sampling (EGSR 2013) for 4 lanes at once, in
// double as mist's own scalar code does it (renderer/lights/spherical_rectangle.h: the solid
// angle is a difference of angles that nearly cancel), with its formulas. Included (through
// quad_light_lanes.h) by wavefront_kernel.cpp only: it is compiled for AVX2 and FMA and includes
// nothing of mist's, so atan, sin and cos are fitted here (GCC has no vector form of std::atan
// or std::sin to call).
// Its floats are within one float step of mist's in every lane tested
// (wavefront_spherical_test.cpp).
#include <immintrin.h>

#include <cstddef>
#include <cstdint>

namespace mist_wavefront {
namespace spherical_lanes {

typedef double vd __attribute__((vector_size(32)));
typedef int64_t vl __attribute__((vector_size(32)));

constexpr double kPiD = 3.14159265358979323846;
constexpr double kHalfPi = 1.57079632679489661923;
constexpr double kQuarterPi = 0.78539816339744830962;
constexpr double kTanEighthPi = 0.41421356237309504880;
// pi/2 in two parts for Cody and Waite's reduction: the double nearest, and the rest.
constexpr double kHalfPiHi = 1.5707963267948966;
constexpr double kHalfPiLo = 6.123233995736766e-17;

// Chebyshev fits (scripts/fit-spherical-polynomials.py: mpmath, 40 digits) on z = t^2, highest
// degree first: atan: (atan(t)/t - 1)/z for |t| <= tan(pi/8), error 1.2e-18; sin:
// (sin(t)/t - 1)/z and cos: (cos(t) - 1)/z for |t| <= pi/4, errors 1.2e-20 and 2.0e-19.
constexpr double kAtanFit[] = {0.016285756855221028, -0.034570561981427744, 0.04551593220626549,
                               -0.05230454270650244, 0.05878928997834775,   -0.06666424885738255,
                               0.07692296375032143,  -0.09090908753500877,  0.11111111105155447,
                               -0.14285714285659828, 0.19999999999999804,   -0.3333333333333333};
constexpr double kSinFit[] = {-7.586697117706918e-13,  1.6058531618986147e-10,
                              -2.5052106232447578e-08, 2.7557319219339167e-06,
                              -0.00019841269841265065, 0.008333333333333331,
                              -0.16666666666666666};
constexpr double kCosFit[] = {-1.1367998654022494e-11,
                              2.0875886738047052e-09,
                              -2.7557315566341895e-07,
                              2.480158729369346e-05,
                              -0.0013888888888880775,
                              0.04166666666666664,
                              -0.5};

inline vd splat(double x) {
    return vd{} + x;
}
inline vd vsqrt(vd x) {
    return vd(_mm256_sqrt_pd(__m256d(x)));
}
inline vd vabs(vd x) {
    return vd(vl(x) & 0x7fffffffffffffffLL);
}
inline vd vmin(vd a, vd b) {
    return a < b ? a : b;
}
inline vd vmax(vd a, vd b) {
    return a > b ? a : b;
}
inline vd clamp(vd x, vd lo, vd hi) {
    return vmin(vmax(x, lo), hi);
}
/// |magnitude| with the sign of `sign` (std::copysign).
inline vd copysign(vd magnitude, vd sign) {
    return vd((vl(magnitude) & 0x7fffffffffffffffLL) | (vl(sign) & (-0x7fffffffffffffffLL - 1)));
}
template <size_t N>
inline vd horner(vd z, const double (&c)[N]) {
    vd r = splat(c[0]);
    for (size_t i = 1; i < N; ++i) r = r * z + c[i];
    return r;
}

/// atan(n / d) for d > 0 with one division: reduced to |t| <= tan(pi/8) by
/// atan(r) = pi/2 - atan(1/r) for r = |n|/d > 1 and atan(r) = pi/4 + atan((r - 1)/(r + 1)),
/// each formed from n and d, then t + t z P(z). wavefront_spherical_test.cpp compares the whole
/// set-up and sampling with mist's (std::atan, std::sin, std::cos).
inline vd vatan_ratio(vd n, vd d) {
    const vd a = vabs(n);
    const vl big = a > d;
    const vd lo = big ? d : a, hi = big ? a : d;  // r or 1/r is lo/hi, in [0, 1]
    const vl mid = lo > kTanEighthPi * hi;
    const vd t = (mid ? lo - hi : lo) / (mid ? lo + hi : hi);
    const vd z = t * t;
    vd y = t + t * z * horner(z, kAtanFit);
    y = mid ? y + kQuarterPi : y;
    y = big ? kHalfPi - y : y;
    return copysign(y, n);
}

/// sin and cos of x for |x| < 2^20 (x <= 4 pi here): x = n pi/2 + t with |t| <= pi/4, then the
/// fits of t and the quadrant n mod 4.
inline void vsincos(vd x, vd& s, vd& c) {
    const vd n = vd(
        _mm256_round_pd(__m256d(x * (2.0 / kPiD)), _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC));
    const vd t = (x - n * kHalfPiHi) - n * kHalfPiLo;
    const vd z = t * t;
    const vd st = t + t * z * horner(z, kSinFit);
    const vd ct = 1.0 + z * horner(z, kCosFit);
    // n + 1.5 2^52 holds n in its low mantissa bits, two's complement for negative n.
    const vl q = vl(n + 6755399441055744.0);
    const vl swap = (q & 1) != 0;
    const vd s0 = swap ? ct : st, c0 = swap ? st : ct;
    s = (q & 2) != 0 ? -s0 : s0;
    c = ((q + 1) & 2) != 0 ? -c0 : c0;
}

/// spherical_rectangle.h's SphericalRectangle for 4 lanes (solid_angle in double here; the
/// caller rounds it to float as mist does).
struct Rectangle {
    vd x0, x1, y0, y1, z0, b0, b1, k, solid_angle;
    vl valid;  ///< the point is off the rectangle's plane (z0 < 0)
};

/// atan(x y / (h r)), spherical_rectangle.h's corner_term.
inline vd corner_term(vd x, vd y, vd h) {
    return vatan_ratio(x * y, h * vsqrt(x * x + y * y + h * h));
}

/// spherical_rectangle(o, s, ex, ey), lane by lane.
inline Rectangle setup(const vd o[3], const vd s[3], const vd ex[3], const vd ey[3]) {
    Rectangle r;
    const vd exl = vsqrt(ex[0] * ex[0] + ex[1] * ex[1] + ex[2] * ex[2]);
    const vd eyl = vsqrt(ey[0] * ey[0] + ey[1] * ey[1] + ey[2] * ey[2]);
    const vd inv_exl = 1.0 / exl, inv_eyl = 1.0 / eyl;
    const vd x[3] = {ex[0] * inv_exl, ex[1] * inv_exl, ex[2] * inv_exl};
    const vd y[3] = {ey[0] * inv_eyl, ey[1] * inv_eyl, ey[2] * inv_eyl};
    const vd z[3] = {x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2],
                     x[0] * y[1] - x[1] * y[0]};
    const vd d[3] = {s[0] - o[0], s[1] - o[1], s[2] - o[2]};
    r.x0 = d[0] * x[0] + d[1] * x[1] + d[2] * x[2];
    r.y0 = d[0] * y[0] + d[1] * y[1] + d[2] * y[2];
    const vd z0 = d[0] * z[0] + d[1] * z[1] + d[2] * z[2];
    r.z0 = -vabs(z0);  // z points from the rectangle's plane towards o
    r.valid = r.z0 < 0.0;
    r.x1 = r.x0 + exl;
    r.y1 = r.y0 + eyl;
    const vd h = -r.z0;
    const vd t00 = corner_term(r.x0, r.y0, h), t10 = corner_term(r.x1, r.y0, h),
             t11 = corner_term(r.x1, r.y1, h), t01 = corner_term(r.x0, r.y1, h);
    r.b0 = -r.y0 / vsqrt(h * h + r.y0 * r.y0);
    r.b1 = r.y1 / vsqrt(h * h + r.y1 * r.y1);
    r.k = kPiD + t01 - t00;
    r.solid_angle = r.valid ? (t11 - t10) + (t00 - t01) : vd{};
    return r;
}

/// sample_spherical_rectangle(r, u) with r's solid angle as mist keeps it (`solid_angle`, the
/// float rounding of r.solid_angle): the fractions (a, b) of the two edges.
inline void sample(const Rectangle& r, vd solid_angle, vd u1, vd u2, vd& a, vd& b) {
    const vd au = u1 * solid_angle + r.k;
    vd sin_au, cos_au;
    vsincos(au, sin_au, cos_au);
    const vd fu = (cos_au * r.b0 - r.b1) / sin_au;
    const vd cu =
        clamp(copysign(splat(1.0), fu) / vsqrt(fu * fu + r.b0 * r.b0), splat(-1.0), splat(1.0));
    const vd xu = clamp(-(cu * r.z0) / vsqrt(vmax(1.0 - cu * cu, splat(1e-300))), r.x0, r.x1);
    const vd dd = vsqrt(xu * xu + r.z0 * r.z0);
    const vd h0 = r.y0 / vsqrt(dd * dd + r.y0 * r.y0);
    const vd h1 = r.y1 / vsqrt(dd * dd + r.y1 * r.y1);
    const vd hv = h0 + u2 * (h1 - h0), hv2 = hv * hv;
    const vd yv = hv2 < 1.0 - 1e-12 ? hv * dd / vsqrt(1.0 - hv2) : r.y1;
    a = clamp((xu - r.x0) / (r.x1 - r.x0), vd{}, splat(1.0));
    b = clamp((yv - r.y0) / (r.y1 - r.y0), vd{}, splat(1.0));
}

}  // namespace spherical_lanes
}  // namespace mist_wavefront
