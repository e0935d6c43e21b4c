#pragma once
// Warps from the unit square to directions, each beside its pdf (solid-angle measure, local
// frame with +z the axis). Formulas follow CSE 168 lecture 9 (importance sampling and MIS) and
// pbrt-v4 util/sampling.h.
#include <algorithm>
#include <cmath>

#include "renderer/math/vec.h"
#include "renderer/sampling/ggx_terms.h"

namespace mist {

inline float safe_sqrt(float x) {
    return std::sqrt(std::max(0.0f, x));
}

/// Uniform hemisphere: z = xi1, phi = 2 pi xi2.
inline Vec3f sample_uniform_hemisphere(Vec2f u) {
    const float z = u.x;
    const float r = safe_sqrt(1.0f - z * z);
    const float phi = 2.0f * kPi * u.y;
    return {r * std::cos(phi), r * std::sin(phi), z};
}
inline float uniform_hemisphere_pdf(float cos_theta) {
    return cos_theta > 0 ? kInv2Pi : 0.0f;
}

/// Cosine-weighted hemisphere: theta = acos(sqrt(xi1)), phi = 2 pi xi2 (lecture 9).
inline Vec3f sample_cosine_hemisphere(Vec2f u) {
    const float z = std::sqrt(u.x);
    const float r = safe_sqrt(1.0f - u.x);
    const float phi = 2.0f * kPi * u.y;
    return {r * std::cos(phi), r * std::sin(phi), z};
}
inline float cosine_hemisphere_pdf(float cos_theta) {
    return cos_theta > 0 ? cos_theta * kInvPi : 0.0f;
}

/// Power-cosine lobe around +z, density (s+1)/(2 pi) cos^s: theta = acos(xi1^(1/(s+1))).
inline Vec3f sample_power_cosine(Vec2f u, float exponent) {
    const float z = std::pow(u.x, 1.0f / (exponent + 1.0f));
    const float r = safe_sqrt(1.0f - z * z);
    const float phi = 2.0f * kPi * u.y;
    return {r * std::cos(phi), r * std::sin(phi), z};
}
inline float power_cosine_pdf(float cos_theta, float exponent) {
    return cos_theta > 0 ? (exponent + 1.0f) * kInv2Pi * std::pow(cos_theta, exponent) : 0.0f;
}

/// GGX normal distribution D(h) of a unit half vector h around +z (Walter et al. 2007, eq. 33),
/// written as alpha^2 / (pi (sin^2 + cos^2 alpha^2)^2), which equals the course's
/// alpha^2 / (pi cos^4 (alpha^2 + tan^2)^2) without the tan^2 overflow near grazing, and
/// without the cancellation of the common form cos^2 (alpha^2 - 1) + 1, which is 0 in float
/// at cos = 1 for alpha below ~2e-4. sin^2 is h.x^2 + h.y^2, not (1 - cos)(1 + cos): near the
/// normal cos rounds to steps of 6e-8 below 1, so that form resolves sin^2 only in steps of
/// 1.2e-7, half of alpha^2 at alpha = 0.0005, and D near its peak came out up to 2.9x off.
inline float ggx_d(Vec3f h, float alpha) {
    if (h.z <= 0) return 0.0f;
    const float a2 = alpha * alpha;
    const float sin2 = h.x * h.x + h.y * h.y;
    return ggx_d_term(sin2, h.z, a2);
}

/// GGX half vector around +z: theta_h = atan(alpha sqrt(xi1) / sqrt(1 - xi1)), phi_h = 2 pi xi2.
/// Its density over half vectors is D(h) cos(theta_h).
inline Vec3f sample_ggx_half_vector(Vec2f u, float alpha) {
    // cos^2 theta_h = 1 / (1 + tan^2) with tan^2 = alpha^2 xi1 / (1 - xi1), and sin^2 computed
    // directly rather than as 1 - cos^2: for alpha below ~2e-4, 1 - cos^2 rounds to 0 in float
    // and every half vector would collapse onto +z.
    const float a2 = alpha * alpha;
    const float denom = (1.0f - u.x) + a2 * u.x;
    const float z = std::sqrt(std::clamp((1.0f - u.x) / denom, 0.0f, 1.0f));
    const float r = std::sqrt(std::clamp(a2 * u.x / denom, 0.0f, 1.0f));
    const float phi = 2.0f * kPi * u.y;
    return {r * std::cos(phi), r * std::sin(phi), z};
}

/// GGX normal visible from `wo` (wo.z > 0), Heitz 2018, "Sampling the GGX Distribution of
/// Visible Normals" (JCGT 7(4)): stretch wo to the alpha = 1 configuration, sample the projected
/// half disk it sees, lift to the hemisphere, unstretch. Density over normals
/// D_wo(h) = G1(wo) max(0, wo.h) D(h) / wo.z, with G1 the Smith masking of ggx.h.
inline Vec3f sample_ggx_visible_normal(Vec3f wo, Vec2f u, float alpha) {
    const Vec3f vh = normalize(Vec3f{alpha * wo.x, alpha * wo.y, wo.z});
    const float len2 = vh.x * vh.x + vh.y * vh.y;
    const Vec3f t1 = len2 > 0 ? Vec3f{-vh.y, vh.x, 0} * (1.0f / std::sqrt(len2)) : Vec3f{1, 0, 0};
    const Vec3f t2 = cross(vh, t1);
    const float r = std::sqrt(u.x);
    const float phi = 2.0f * kPi * u.y;
    const float p1 = r * std::cos(phi);
    const float s = 0.5f * (1.0f + vh.z);
    const float p2 = (1.0f - s) * safe_sqrt(1.0f - p1 * p1) + s * r * std::sin(phi);
    const Vec3f nh = t1 * p1 + t2 * p2 + vh * safe_sqrt(1.0f - p1 * p1 - p2 * p2);
    return normalize(Vec3f{alpha * nh.x, alpha * nh.y, std::max(0.0f, nh.z)});
}

/// Uniform point on the unit square (identity warp), for area lights.
inline Vec2f sample_unit_square(Vec2f u) {
    return u;
}

}  // namespace mist
