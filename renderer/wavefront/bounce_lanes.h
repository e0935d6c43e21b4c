#pragma once
// The bounce stage: the next direction (uniform hemisphere, cosine, or BSDF sampling: Phong's
// power-cosine lobe around the mirror direction or GGX's visible normals, Heitz 2018), its
// weight f cos / pdf, mist's Russian roulette, and the paths moved on. Lane copies of mist's
// warp.h, phong.h and ggx.h sampling and russian_roulette.h; bounce_lanes_test.cpp holds
// them against the scalar code.
#include "renderer/wavefront/bsdf_lanes.h"
#include "renderer/wavefront/lane_math.h"
#include "renderer/wavefront/simd_lanes.h"

namespace mist_wavefront {

/// A sampled bounce direction (world space, unit) and the lobe it came from.
struct BounceDirection {
    vf nx, ny, nz;
    vi specular;      ///< Phong's power-cosine lobe
    vi ggx_specular;  ///< GGX's specular lobe
};

/// The direction for (u1, u2), the lobe picked by u_lobe under BSDF sampling (the specular
/// lobe with probability specular_probability): uniform over the hemisphere (z = u1) or cosine
/// weighted (z = sqrt(1 - u1), mist's sample_cosine_hemisphere up to u1 -> 1 - u1) around the
/// shading normal, a power-cosine lobe around Phong's mirror direction (z = u1^(1 / (s + 1)),
/// mist's sample_power_cosine), or GGX's visible normal reflected.
__attribute__((always_inline)) inline BounceDirection sample_bounce_direction(
    const BsdfLanes& b, vi surface_hit, bool brdf_sampling, bool hemisphere_sampling, vf u1, vf u2,
    vf u_lobe) {
    const vf zero = vf{}, one = splat(1.0f);
    const vf nsx = b.nsx, nsy = b.nsy, nsz = b.nsz;
    const vi specular_lobe = brdf_sampling ? (u_lobe < b.spec_p) : vi{};
    const vi specular = specular_lobe & ~b.is_ggx & surface_hit;  // Phong's power-cosine lobe
    const vi ggx_specular = specular_lobe & b.is_ggx & surface_hit;
    vf sp, cp;
    sincos_2pi(u2, sp, cp);
    const bool any_specular = any(specular);
    const vf z_cosine = hemisphere_sampling ? u1 : vsqrt(vmax(zero, 1.0f - u1));
    const vf z = any_specular ? (specular ? vpow(u1, 1.0f / (b.shin + 1.0f)) : z_cosine) : z_cosine;
    const vf rho = vsqrt(vmax(zero, 1.0f - z * z));
    const vf lxl = rho * cp, lyl = rho * sp, lzl = z;
    // Frame around the lobe's axis (Duff et al. 2017, branchless).
    const vf axx = specular ? b.rx : nsx, axy = specular ? b.ry : nsy, axz = specular ? b.rz : nsz;
    const vf sign = axz >= 0 ? one : splat(-1.0f);
    const vf a = -1.0f / (sign + axz);
    const vf bb = axx * axy * a;
    const vf t1x = 1.0f + sign * axx * axx * a, t1y = sign * bb, t1z = -sign * axx;
    const vf t2x = bb, t2y = sign + axy * axy * a, t2z = -axy;
    vf nx = t1x * lxl + t2x * lyl + axx * lzl, ny = t1y * lxl + t2y * lyl + axy * lzl,
       nz = t1z * lxl + t2z * lyl + axz * lzl;
    if (any(ggx_specular)) {
        // GGX's specular lobe: a normal visible from wo (Heitz 2018; mist's
        // sample_ggx_visible_normal), wo reflected about it, back to world space.
        const vf alpha = b.alpha, wo_x = b.wo_x, wo_y = b.wo_y, wo_z = b.wo_z;
        const vf vx0 = alpha * wo_x, vy0 = alpha * wo_y, vz0 = wo_z;
        const vf vinv = 1.0f / vsqrt(vmax(vx0 * vx0 + vy0 * vy0 + vz0 * vz0, splat(1e-30f)));
        const vf vhx = vx0 * vinv, vhy = vy0 * vinv, vhz = vz0 * vinv;
        const vf len2 = vhx * vhx + vhy * vhy;
        const vf tinv = 1.0f / vsqrt(vmax(len2, splat(1e-30f)));
        const vf e1x = len2 > 0 ? -vhy * tinv : one, e1y = len2 > 0 ? vhx * tinv : zero;
        // e2 = vh x e1 (e1.z = 0).
        const vf e2x = -vhz * e1y, e2y = vhz * e1x, e2z = vhx * e1y - vhy * e1x;
        const vf rr = vsqrt(u1);
        const vf p1 = rr * cp;
        const vf sw = 0.5f * (1.0f + vhz);
        const vf p2 = (1.0f - sw) * vsqrt(vmax(zero, 1.0f - p1 * p1)) + sw * rr * sp;
        const vf p3 = vsqrt(vmax(zero, 1.0f - p1 * p1 - p2 * p2));
        const vf nhx = e1x * p1 + e2x * p2 + vhx * p3, nhy = e1y * p1 + e2y * p2 + vhy * p3,
                 nhz = e2z * p2 + vhz * p3;
        const vf hx0 = alpha * nhx, hy0 = alpha * nhy, hz0 = vmax(zero, nhz);
        const vf hinv = 1.0f / vsqrt(vmax(hx0 * hx0 + hy0 * hy0 + hz0 * hz0, splat(1e-30f)));
        const vf hx = hx0 * hinv, hy = hy0 * hinv, hz = hz0 * hinv;
        const vf two_oh = 2.0f * (wo_x * hx + wo_y * hy + wo_z * hz);
        const vf lx = two_oh * hx - wo_x, ly = two_oh * hy - wo_y, lz = two_oh * hz - wo_z;
        nx = ggx_specular ? b.f1x * lx + b.f2x * ly + nsx * lz : nx;
        ny = ggx_specular ? b.f1y * lx + b.f2y * ly + nsy * lz : ny;
        nz = ggx_specular ? b.f1z * lx + b.f2z * ly + nsz * lz : nz;
    }
    return {nx, ny, nz, specular, ggx_specular};
}

/// A bounce's f cos and its direction's pdf, the sampling technique's (uniform 1 / (2 pi),
/// cosine cos / pi, or the BSDF's), and the weight f cos / pdf.
struct BounceWeight {
    vf cos_n;
    vf pdf_dir;
    vf wr, wg, wb;
};

__attribute__((always_inline)) inline BounceWeight bounce_weight(const BsdfLanes& b,
                                                                 const BounceDirection& d,
                                                                 bool brdf_sampling,
                                                                 bool hemisphere_sampling) {
    const vf cos_n = d.nx * b.nsx + d.ny * b.nsy + d.nz * b.nsz;
    vf fr, fg, fb, pdf_brdf;
    b.eval(d.nx, d.ny, d.nz, cos_n, fr, fg, fb, pdf_brdf);
    const vf pdf_dir = brdf_sampling         ? pdf_brdf
                       : hemisphere_sampling ? splat(0.5f * kInvPi)
                                             : cos_n * kInvPi;
    const vf inv_pdf = 1.0f / vmax(pdf_dir, splat(1e-30f));
    return {cos_n, pdf_dir, fr * inv_pdf, fg * inv_pdf, fb * inv_pdf};
}

/// mist's Russian roulette (integrators/russian_roulette.h) on the lanes of `played`: the path
/// continues with probability survive = min(max component of the throughput beta w after the
/// bounce, 1) where u_rr < survive, and its weight w is divided by survive. Returns the lanes that
/// go on.
__attribute__((always_inline)) inline vi russian_roulette(vi played, vf u_rr, vf beta_r, vf beta_g,
                                                          vf beta_b, vf& wr, vf& wg, vf& wb) {
    const vf zero = vf{}, one = splat(1.0f);
    const vf tr = beta_r * wr, tg = beta_g * wg, tb = beta_b * wb;
    const vf survive = vmax(vmax(vmax(tr, tg), tb) > 1.0f ? one : vmax(vmax(tr, tg), tb), zero);
    const vi go_on = ~played | (u_rr < survive);
    const vf inv_survive = played ? 1.0f / vmax(survive, splat(1e-30f)) : one;
    wr *= inv_survive, wg *= inv_survive, wb *= inv_survive;
    return go_on;
}

}  // namespace mist_wavefront
