#pragma once
// The BSDFs per lane: mist's modified Phong (Lambert is ks = 0; renderer/materials/phong.h,
// lambert.h) and GGX with a diffuse base (renderer/materials/ggx.h), each eval (f cos) beside its
// BSDF-sampling pdf, in world space around the shading normal. GGX's D, G1 and Fresnel weight
// are mist's own templates (sampling/ggx_terms.h); the rest are lane copies of the scalar
// formulas (the scalar headers cannot be compiled here: simd_lanes.h). bsdf_lanes_test.cpp
// holds each against its scalar twin.
#include "renderer/sampling/ggx_terms.h"
#include "renderer/wavefront/kernel_tables.h"
#include "renderer/wavefront/lane_math.h"
#include "renderer/wavefront/simd_lanes.h"

namespace mist_wavefront {

/// A material's parameters per lane (KernelScene's per-material columns).
struct MaterialLanes {
    vf kr, kg, kb;  ///< kd
    vf sr, sg, sb;  ///< ks (GGX: F0)
    vf shininess, specular_probability, alpha;
    vi is_ggx;  ///< -1 for GGX, 0 for Phong
};

inline MaterialLanes read_materials(const Tables& t, vu material) {
    return {t.kd[0](material),     t.kd[1](material),
            t.kd[2](material),     t.ks[0](material),
            t.ks[1](material),     t.ks[2](material),
            t.shininess(material), t.specular_probability(material),
            t.alpha(material),     t.is_ggx.as_int(material) != 0};
}

/// The BSDFs of the lanes' hits, seen from rays of direction d (wo = -d), with their shading
/// frame: Phong's mirror direction r in world space, GGX's frame (f1, f2, n) (Duff et al.,
/// JCGT 2017, as mist's Frame::from_normal) and wo in it.
struct BsdfLanes {
    vf kr, kg, kb, sr, sg, sb, shin, spec_p, alpha, alpha2;
    vi is_ggx, has_lobe;
    /// Whether any lane that hit a surface has GGX, Phong, or a Phong lobe: what no lane
    /// needs is skipped for all 8 (a uniform branch, as a wavefront renderer would sort or skip
    /// per material).
    bool any_ggx, any_phong, any_lobe;
    vf nsx, nsy, nsz;
    vf rx, ry, rz;
    vf f1x, f1y, f1z, f2x, f2y, f2z;
    vf wo_x, wo_y, wo_z;
    vf g1_o;  ///< GGX's G1(wo), where any_ggx

    /// Separable Smith masking G1 (ggx.h's g1), 0 where c <= 0.
    __attribute__((always_inline)) vf g1(vf c) const {
        return c > 0 ? mist::smith_g1_term(c, alpha2, [](vf x) { return vsqrt(x); }) : vf{};
    }
    /// D of the half vector with sin^2 from its x and y, as mist's ggx_d (warp.h: from the
    /// cosine, sin^2 near the normal resolves only steps of 1.2e-7), 0 where c <= 0.
    __attribute__((always_inline)) vf ggx_d(vf sin2, vf c) const {
        return c > 0 ? mist::ggx_d_term(sin2, c, alpha2) : vf{};
    }

    /// mist's Phong::eval (times cos) and ::pdf for world direction w, cos_i = w . n > 0:
    /// f cos = (kd / pi + ks (s + 2) / (2 pi) max(0, r . w)^s) cos_i,
    /// pdf = (1 - t) cos_i / pi + t (s + 1) / (2 pi) max(0, r . w)^s.
    __attribute__((always_inline)) void phong(vf wx, vf wy, vf wz, vf cos_i, vf& fr, vf& fg, vf& fb,
                                              vf& pdf) const {
        const vf zero = vf{};
        const vf cos_r = vmax(zero, rx * wx + ry * wy + rz * wz);
        const vf lobe = any_lobe ? (has_lobe ? vpow(cos_r, shin) * (0.5f * kInvPi) : zero) : zero;
        const vf spec = (shin + 2.0f) * lobe;
        fr = (kr * kInvPi + sr * spec) * cos_i;
        fg = (kg * kInvPi + sg * spec) * cos_i;
        fb = (kb * kInvPi + sb * spec) * cos_i;
        pdf = (1.0f - spec_p) * cos_i * kInvPi + spec_p * (shin + 1.0f) * lobe;
    }

    /// mist's Ggx::eval (times cos) and ::pdf (Walter et al. 2007 with a diffuse base), for
    /// world direction w, cos_i = w . n.
    __attribute__((always_inline)) void ggx(vf wx, vf wy, vf wz, vf cos_i, vf& fr, vf& fg, vf& fb,
                                            vf& pdf) const {
        const vf zero = vf{};
        const vf wi_x = wx * f1x + wy * f1y + wz * f1z, wi_y = wx * f2x + wy * f2y + wz * f2z;
        const vf sx = wi_x + wo_x, sy = wi_y + wo_y, sz = cos_i + wo_z;
        const vf len = vsqrt(sx * sx + sy * sy + sz * sz);
        const vi has_h = len > 0;
        const vf inv_len = 1.0f / vmax(len, splat(1e-30f));
        const vf hz = sz * inv_len;
        const vf wi_h = vmax(zero, (wi_x * sx + wi_y * sy + cos_i * sz) * inv_len);
        const vf schlick = mist::schlick_weight(wi_h);
        const vf d = ggx_d((sx * sx + sy * sy) * inv_len * inv_len, hz);
        const vf spec = has_h ? g1(cos_i) * g1_o * d / (4.0f * cos_i * wo_z) : zero;
        fr = (kr * kInvPi + (sr + (1.0f - sr) * schlick) * spec) * cos_i;
        fg = (kg * kInvPi + (sg + (1.0f - sg) * schlick) * spec) * cos_i;
        fb = (kb * kInvPi + (sb + (1.0f - sb) * schlick) * spec) * cos_i;
        pdf = (1.0f - spec_p) * cos_i * kInvPi + (has_h ? spec_p * g1_o * d / (4.0f * wo_z) : zero);
    }

    /// The material's f cos and BSDF-sampling pdf for world direction w, cos_i = w . n, Phong
    /// or GGX per lane (GGX's 0 below the surface on either side; Phong's callers test cos_i).
    __attribute__((always_inline)) void eval(vf wx, vf wy, vf wz, vf cos_i, vf& fr, vf& fg, vf& fb,
                                             vf& pdf) const {
        const vf zero = vf{};
        if (any_phong) {
            phong(wx, wy, wz, cos_i, fr, fg, fb, pdf);
        } else {
            fr = fg = fb = pdf = zero;
        }
        if (!any_ggx) return;
        vf gr, gg, gb, gpdf;
        ggx(wx, wy, wz, cos_i, gr, gg, gb, gpdf);
        fr = is_ggx ? gr : fr, fg = is_ggx ? gg : fg, fb = is_ggx ? gb : fb;
        pdf = is_ggx ? gpdf : pdf;
        const vi above = (cos_i > 0) & (wo_z > 0);
        fr = above ? fr : zero, fg = above ? fg : zero, fb = above ? fb : zero;
        pdf = above ? pdf : zero;
    }
};

/// The BSDFs of materials `m` on the lanes of `surface_hit`, with unit shading normal ns, seen
/// from rays of unit direction d.
__attribute__((always_inline)) inline BsdfLanes make_bsdf_lanes(const MaterialLanes& m,
                                                                vi surface_hit, vf nsx, vf nsy,
                                                                vf nsz, vf dx, vf dy, vf dz) {
    const vf zero = vf{}, one = splat(1.0f);
    BsdfLanes b;
    b.kr = m.kr, b.kg = m.kg, b.kb = m.kb, b.sr = m.sr, b.sg = m.sg, b.sb = m.sb;
    b.shin = m.shininess, b.spec_p = m.specular_probability;
    b.is_ggx = m.is_ggx;
    b.any_ggx = any(b.is_ggx & surface_hit);
    b.any_phong = any(~b.is_ggx & surface_hit);
    // A GGX material's specular_probability is its own lobe's, not Phong's.
    b.has_lobe = (b.spec_p > 0) & ~b.is_ggx;
    b.any_lobe = any(b.has_lobe & surface_hit);
    b.nsx = nsx, b.nsy = nsy, b.nsz = nsz;
    // The mirror direction of wo = -d about the normal, for the Phong lobe.
    const vf cos_o = -(dx * nsx + dy * nsy + dz * nsz);
    b.rx = 2.0f * cos_o * nsx + dx, b.ry = 2.0f * cos_o * nsy + dy, b.rz = 2.0f * cos_o * nsz + dz;
    b.alpha = m.alpha, b.alpha2 = b.alpha * b.alpha;
    const vf nsign = nsz >= 0 ? one : splat(-1.0f);
    const vf na = -1.0f / (nsign + nsz), nb = nsx * nsy * na;
    b.f1x = 1.0f + nsign * nsx * nsx * na, b.f1y = nsign * nb, b.f1z = -nsign * nsx;
    b.f2x = nb, b.f2y = nsign + nsy * nsy * na, b.f2z = -nsy;
    b.wo_x = -(dx * b.f1x + dy * b.f1y + dz * b.f1z);
    b.wo_y = -(dx * b.f2x + dy * b.f2y + dz * b.f2z);
    b.wo_z = cos_o;
    b.g1_o = b.any_ggx ? b.g1(b.wo_z) : zero;
    return b;
}

}  // namespace mist_wavefront
