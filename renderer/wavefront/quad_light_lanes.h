#pragma once
// Quad lights per lane: where mist samples one by solid angle rather than by area, and that
// solid angle and sample (spherical_rectangle_lanes.h, in double, 4 lanes at a time).
#include "renderer/wavefront/kernel_tables.h"
#include "renderer/wavefront/simd_lanes.h"
#include "renderer/wavefront/spherical_rectangle_lanes.h"
#include "renderer/wavefront/wavefront_kernel.h"

namespace mist_wavefront {

/// The lanes of `mask` where mist may sample quad light `light` by solid angle from p (its
/// rule, quad_light.h's solid_angle_setup); spherical_solid_angle() decides the rest (the
/// solid angle's limits).
inline vi solid_angle_lanes(const Tables& t, vi mask, vu light, vf px, vf py, vf pz) {
    const vi rule = t.quad_rule.as_int(light);
    mask &= rule != int32_t(kSolidAngleNever);
    if (!any(mask)) return mask;
    const vf dx = px - t.light_position[0](light), dy = py - t.light_position[1](light),
             dz = pz - t.light_position[2](light);
    const vi front = (dx * t.quad_normal[0](light) + dy * t.quad_normal[1](light) +
                      dz * t.quad_normal[2](light)) > 0;
    const vf cx = px - t.quad_centre[0](light), cy = py - t.quad_centre[1](light),
             cz = pz - t.quad_centre[2](light);
    const vi near = (cx * cx + cy * cy + cz * cz) < t.quad_near_distance2(light);
    return mask & ((rule == int32_t(kSolidAngleAlways)) | (front & near));
}

/// The low and high 4 lanes of x in double.
inline void to_double(vf x, spherical_lanes::vd& lo, spherical_lanes::vd& hi) {
    lo = spherical_lanes::vd(_mm256_cvtps_pd(_mm256_castps256_ps128(__m256(x))));
    hi = spherical_lanes::vd(_mm256_cvtps_pd(_mm256_extractf128_ps(__m256(x), 1)));
}
inline vf to_float(spherical_lanes::vd lo, spherical_lanes::vd hi) {
    return vf(_mm256_set_m128(_mm256_cvtpd_ps(__m256d(hi)), _mm256_cvtpd_ps(__m256d(lo))));
}

/// Quad lights' geometry per lane: the corner, the edges ab and ac, the emitting normal.
struct QuadLanes {
    vf cx, cy, cz, abx, aby, abz, acx, acy, acz, nx, ny, nz;
};

/// The quad lights of rows `quad` (the corner from the light table's rows `corner`, which for a
/// quad light are the same: quad lights come first there).
inline QuadLanes quad_lanes(const Tables& t, vu corner, vu quad) {
    return {t.light_position[0](corner), t.light_position[1](corner), t.light_position[2](corner),
            t.quad_ab[0](quad),          t.quad_ab[1](quad),          t.quad_ab[2](quad),
            t.quad_ac[0](quad),          t.quad_ac[1](quad),          t.quad_ac[2](quad),
            t.quad_normal[0](quad),      t.quad_normal[1](quad),      t.quad_normal[2](quad)};
}

/// mist's solid-angle sampling of the quad lights `q` from p on the lanes of `mask`
/// (solid_angle_lanes), as its QuadLight::sample and pdf_solid_angle do it: the solid angle
/// sampled, 0 where mist samples by area instead (outside `mask` or its limits); with `u1` not
/// null, (u1, u2) warped where it is not 0 to the sample's fractions of the edges ab and ac. In
/// double, 4 lanes at a time.
inline vf spherical_solid_angle(const KernelScene& sc, vi mask, const QuadLanes& q, vf px, vf py,
                                vf pz, vf* u1, vf* u2) {
    using spherical_lanes::vd;
    vd o[2][3], s[2][3], ex[2][3], ey[2][3];
    const vf p[3] = {px, py, pz}, corner[3] = {q.cx, q.cy, q.cz};
    const vf ab[3] = {q.abx, q.aby, q.abz}, ac[3] = {q.acx, q.acy, q.acz};
    for (int c = 0; c < 3; ++c) {
        to_double(p[c], o[0][c], o[1][c]);
        to_double(corner[c], s[0][c], s[1][c]);
        to_double(ab[c], ex[0][c], ex[1][c]);
        to_double(ac[c], ey[0][c], ey[1][c]);
    }
    spherical_lanes::Rectangle r[2];
    for (int h = 0; h < 2; ++h) r[h] = spherical_lanes::setup(o[h], s[h], ex[h], ey[h]);
    // mist keeps the solid angle as a float, and samples with that float.
    vf omega = to_float(r[0].solid_angle, r[1].solid_angle);
    const vi within =
        (omega >= sc.min_spherical_solid_angle) & (omega <= sc.max_spherical_solid_angle);
    omega = (mask & within) ? omega : vf{};
    if (u1 && any(omega > 0)) {
        vd omega_d[2], v1[2], v2[2], a[2], b[2];
        to_double(omega, omega_d[0], omega_d[1]);
        to_double(*u1, v1[0], v1[1]);
        to_double(*u2, v2[0], v2[1]);
        for (int h = 0; h < 2; ++h)
            spherical_lanes::sample(r[h], omega_d[h], v1[h], v2[h], a[h], b[h]);
        const vi sampled = omega > 0;
        *u1 = sampled ? to_float(a[0], a[1]) : *u1;
        *u2 = sampled ? to_float(b[0], b[1]) : *u2;
    }
    return omega;
}

}  // namespace mist_wavefront
