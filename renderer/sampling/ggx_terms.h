#pragma once
// The GGX microfacet terms (Walter, Marschner, Li and Torrance, "Microfacet Models for
// Refraction through Rough Surfaces", EGSR 2007) as templates over the float type: one source
// for mist's scalar code (warp.h's ggx_d, ggx.h's g1 and Fresnel weight) and the wavefront
// kernel's 8-wide lanes (renderer/wavefront/bsdf_lanes.h). It includes nothing, and the kernel,
// compiled for AVX2 and FMA, instantiates it for its vector type only: no float instantiation is
// compiled with FMA, so the scalar code's rounding is its own (renderer/wavefront/simd_lanes.h).

namespace mist {

/// GGX's D = alpha^2 / (pi (sin^2 + cos^2 alpha^2)^2) of a half vector with cos > 0, from its
/// squared sine (warp.h's ggx_d says why this form).
template <class F>
inline F ggx_d_term(F sin2, F cos_h, F alpha2) {
    const F k = sin2 + cos_h * cos_h * alpha2;
    return alpha2 / (3.14159265358979323846f * k * k);  // kPi (math/vec.h)
}

/// Smith's separable masking G1 = 2 / (1 + sqrt(1 + alpha^2 tan^2)) for cos > 0, written with
/// cos^2 so that tan^2 never overflows; `sqrt` is F's square root.
template <class F, class Sqrt>
inline F smith_g1_term(F cos_v, F alpha2, Sqrt sqrt) {
    const F c2 = cos_v * cos_v;
    return 2.0f * cos_v / (cos_v + sqrt(c2 + alpha2 * (1.0f - c2)));
}

/// Schlick's Fresnel weight (1 - cos)^5, without a pow call: F = F0 + (1 - F0) weight.
template <class F>
inline F schlick_weight(F cos_d) {
    const F m = 1.0f - cos_d, m2 = m * m;
    return m2 * m2 * m;
}

}  // namespace mist
