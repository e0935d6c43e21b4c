#pragma once
// The NEE stage: light_samples light samples per vertex, each a light picked uniformly or by
// power and a point on it, its contribution f cos Le / pdf (MIS-weighted against the bounce's
// pdf under MIS), and its shadow rays traced as one packet; under NEE off every delta light
// once. Each lane as mist's direct_light_one_light and light_sample_contribution do it.
#include <embree3/rtcore.h>

#include "renderer/wavefront/bsdf_lanes.h"
#include "renderer/wavefront/kernel_tables.h"
#include "renderer/wavefront/lane_math.h"
#include "renderer/wavefront/lane_random.h"
#include "renderer/wavefront/path_lanes.h"
#include "renderer/wavefront/quad_light_lanes.h"
#include "renderer/wavefront/ray_lanes.h"
#include "renderer/wavefront/simd_lanes.h"
#include "renderer/wavefront/surface_lanes.h"
#include "renderer/wavefront/wavefront_kernel.h"

namespace mist_wavefront {

/// A point on each lane's light, as mist's Light::sample makes it (quad_light.h, point_light.h,
/// directional_light.h), and what NEE needs of it.
struct LightPointLanes {
    vi is_quad;
    vu qrow;         ///< the quad tables' row (0 for point and directional lights)
    QuadLanes quad;  ///< the quad light's corner, edges and normal (a point light's position)
    vf yx, yy, yz;   ///< the point on the light (a point light's position)
    vf wx, wy, wz;   ///< unit direction from p towards it (a directional light's direction)
    vf dist;         ///< distance to it (infinity for a directional light)
    vf falloff;      ///< a point light's attenuation at that distance (1 for a directional one)
    vf pdf_quad;     ///< a quad light's density in solid angle at p, times pmf
    vi ok;           ///< the quad light faces p, or the point light's falloff is positive
};

/// The light sample of each lane's light `lrow` (picked with probability pmf) from p, with
/// (ul1, ul2) warped by solid angle where mist samples the quad light so (on the lanes of
/// wants_light). Held against mist's Light::sample by light_sample_lanes_test.cpp.
__attribute__((always_inline)) inline LightPointLanes sample_light_point(const KernelScene& sc,
                                                                         const Tables& t, vu lrow,
                                                                         vf pmf, vi wants_light,
                                                                         vf px, vf py, vf pz,
                                                                         vf ul1, vf ul2) {
    const vf zero = vf{}, one = splat(1.0f);
    const vu zero_u = vu{};
    const vi l = vi(lrow);
    const vi is_quad = l < sc.quad_light_count;
    const vi is_directional = t.light_directional.as_int(lrow) != 0;
    const vu qrow = is_quad ? lrow : zero_u;  // quad tables: clamped for point lights
    // The point light's position, the directional light's direction (towards it), or the
    // quad light's corner, edges and normal.
    const QuadLanes ql = quad_lanes(t, lrow, qrow);
    const vf lpx = ql.cx, lpy = ql.cy, lpz = ql.cz, abx = ql.abx, aby = ql.aby, abz = ql.abz;
    const vf acx = ql.acx, acy = ql.acy, acz = ql.acz, nlx = ql.nx, nly = ql.ny, nlz = ql.nz;
    // Where mist samples the quad light by solid angle, (ul1, ul2) are warped as mist's.
    const vi near = solid_angle_lanes(t, wants_light & is_quad, qrow, px, py, pz);
    vf s1 = ul1, s2 = ul2;
    const vf omega = any(near) ? spherical_solid_angle(sc, near, ql, px, py, pz, &s1, &s2) : zero;
    // The light point: the point light itself, or corner + s1 ab + s2 ac.
    const vf yx = is_quad ? lpx + abx * s1 + acx * s2 : lpx;
    const vf yy = is_quad ? lpy + aby * s1 + acy * s2 : lpy;
    const vf yz = is_quad ? lpz + abz * s1 + acz * s2 : lpz;
    const vf lx = is_directional ? lpx : yx - px, ly = is_directional ? lpy : yy - py,
             lz = is_directional ? lpz : yz - pz;
    const vf dist2 = lx * lx + ly * ly + lz * lz;
    const vf inv_dist = 1.0f / vmax(vsqrt(dist2), splat(1e-30f));
    const vf wx = lx * inv_dist, wy = ly * inv_dist, wz = lz * inv_dist;
    // A directional light is infinitely far, with no falloff (mist's DirectionalLight).
    const vf dist = is_directional ? splat(kInfinity) : vsqrt(dist2);
    const vf cos_l = -(wx * nlx + wy * nly + wz * nlz);  // at a quad light
    const vf falloff = is_directional
                           ? one
                           : t.light_attenuation[0](lrow) + t.light_attenuation[1](lrow) * dist +
                                 t.light_attenuation[2](lrow) * dist2;
    const vf area = t.quad_area(qrow);
    // Light sample density in solid angle, light choice included (1 for a point light:
    // its contribution is intensity / falloff, divided by the pmf).
    const vf pdf_quad = omega > 0 ? pmf / vmax(omega, splat(1e-30f))
                                  : pmf * dist2 / (vmax(cos_l, splat(1e-30f)) * area);
    const vi ok = is_quad ? (cos_l > 0) : (falloff > 0);
    LightPointLanes r;
    r.is_quad = is_quad, r.qrow = qrow, r.quad = ql;
    r.yx = yx, r.yy = yy, r.yz = yz, r.wx = wx, r.wy = wy, r.wz = wz;
    r.dist = dist, r.falloff = falloff, r.pdf_quad = pdf_quad, r.ok = ok;
    return r;
}

/// Light sampling at the hits `h` (BSDFs `b`; `reflects`: what may take light) of paths at
/// `depth` with throughput beta, with the random numbers of dimensions from `dim` on: the lit
/// contributions are added to the lanes' radiance in `s` (and its NEE AOV with `aovs`).
__attribute__((always_inline)) inline void sample_lights(
    const KernelScene& sc, const Tables& t, const SampleNumbers& rn, vu dim, const SurfaceLanes& h,
    const BsdfLanes& b, vi reflects, vi depth, vf beta_r, vf beta_g, vf beta_b, bool aovs, Lanes& s,
    RTCIntersectContext& context, RayRecord* record, TileResult& out) {
    const vf zero = vf{}, one = splat(1.0f);
    const vf px = h.px, py = h.py, pz = h.pz, gx = h.gx, gy = h.gy, gz = h.gz;
    const vf nsx = h.nsx, nsy = h.nsy, nsz = h.nsz, ox = h.ox, oy = h.oy, oz = h.oz;
    const uint32_t light_dims = sc.light_count > 1 ? 3u : 2u;
    alignas(32) RTCRay8 shadow;
    alignas(32) int shadow_valid[kLanes];
    alignas(32) float contrib_r[kLanes], contrib_g[kLanes], contrib_b[kLanes];
    const int shadow_kind[kLanes] = {kRecordedShadow, kRecordedShadow, kRecordedShadow,
                                     kRecordedShadow, kRecordedShadow, kRecordedShadow,
                                     kRecordedShadow, kRecordedShadow};

    // NEE: light_samples times one light picked uniformly or by power; a point or
    // directional light's one sample or a quad light's area sample, the shadow ray's ends
    // offset as mist's spawn_shadow_ray(_towards) does; each sample's shadow rays traced as
    // one packet. With n samples each counts 1 / n, and its MIS weight takes n times its
    // pdf (mist's direct_light_one_light: Veach 1997, eq. 9.13). Under NEE off, instead,
    // every delta light once, with weight 1 (mist's direct_light_delta_only: no ray can
    // find them).
    const float n_samples = sc.nee_off ? 1.0f : float(sc.light_samples);
    const int nee_rounds = sc.nee_off           ? sc.delta_light_count
                           : sc.light_count > 0 ? sc.light_samples
                                                : 0;  // lit by emissive surfaces alone
    for (int k = 0; k < nee_rounds; ++k) {
        const vu dk = dim + uint32_t(k) * light_dims;
        vf u_light = zero, ul1 = zero, ul2 = zero;
        if (!sc.nee_off) {
            if (sc.light_count > 1) u_light = rn.get1(dk);
            rn.get2(sc.light_count > 1 ? dk + 1u : dk, ul1, ul2);
        }
        if (sc.light_stratum && k < sc.light_strata_side * sc.light_strata_side) {
            // mist's stratified_2d: sample k in cell (k mod side, k / side) of a side x side
            // grid, clamped to the floats whose exact values lie in the cell.
            float cell[6];
            sc.light_stratum(sc.light_strata_side, k, cell);
            const float side = float(sc.light_strata_side);
            ul1 = vmin(vmax((cell[0] + ul1) / side, splat(cell[2])), splat(cell[3]));
            ul2 = vmin(vmax((cell[1] + ul2) / side, splat(cell[4])), splat(cell[5]));
        }
        const vu lrow = sc.nee_off ? vu{} + sc.delta_lights[k] : t.pick_light(sc, u_light);
        const vf pmf = sc.nee_off ? one : t.pick_probability(sc, lrow);
        const vi wants_light = reflects & (depth < sc.max_bounces);
        const LightPointLanes lp =
            sample_light_point(sc, t, lrow, pmf, wants_light, px, py, pz, ul1, ul2);
        const vi is_quad = lp.is_quad, ok = lp.ok;
        const vu qrow = lp.qrow;
        const vf nlx = lp.quad.nx, nly = lp.quad.ny, nlz = lp.quad.nz;
        const vf yx = lp.yx, yy = lp.yy, yz = lp.yz, wx = lp.wx, wy = lp.wy, wz = lp.wz;
        const vf dist = lp.dist, falloff = lp.falloff, pdf_quad = lp.pdf_quad;
        const vf cos_s = wx * nsx + wy * nsy + wz * nsz;  // at the surface
        // mist's light_sample_contribution: the light above the geometric surface too.
        vi lit = wants_light & (cos_s > 0) & ((wx * gx + wy * gy + wz * gz) > 0) & (dist > 0) & ok;
        vf fr, fg, fb, pdf_brdf;
        b.eval(wx, wy, wz, cos_s, fr, fg, fb, pdf_brdf);
        // mist traces no shadow ray where the BSDF is black for the light's direction.
        lit &= (fr > 0) | (fg > 0) | (fb > 0);
        const vf pdf_bsdf = sc.brdf_sampling         ? pdf_brdf
                            : sc.hemisphere_sampling ? splat(0.5f * kInvPi)
                                                     : cos_s * kInvPi;
        const vf w =
            sc.mis ? (is_quad ? mis_weight(n_samples * pdf_quad, pdf_bsdf, sc.balance, sc.mis_power)
                              : one)
                   : one;
        const vf scale =
            lit ? w / (n_samples * (is_quad ? pdf_quad : pmf * vmax(falloff, splat(1e-30f))))
                : zero;
        st(contrib_r, beta_r * fr * t.light_intensity[0](lrow) * scale);
        st(contrib_g, beta_g * fg * t.light_intensity[1](lrow) * scale);
        st(contrib_b, beta_b * fb * t.light_intensity[2](lrow) * scale);
        // A quad light's end is moved off the light towards the surface (its normal faces
        // the surface wherever cos_l > 0) by mist's margin times its error bound.
        const vf eyx = t.quad_error[0](qrow), eyy = t.quad_error[1](qrow),
                 eyz = t.quad_error[2](qrow);
        const vf toff = kSpawnErrorMargin * (vabs(nlx) * eyx + vabs(nly) * eyy + vabs(nlz) * eyz);
        const vf tx = yx + nlx * toff - ox, ty = yy + nly * toff - oy, tz = yz + nlz * toff - oz;
        const vf tlen = vsqrt(tx * tx + ty * ty + tz * tz);
        const vf tinv = 1.0f / vmax(tlen, splat(1e-30f));
        const vf sdx = is_quad ? tx * tinv : wx, sdy = is_quad ? ty * tinv : wy,
                 sdz = is_quad ? tz * tinv : wz;
        const vf tfar = (is_quad ? tlen : dist) * (1.0f - kShadowEpsilon);
        // mist's is_valid_ray: a NaN ray would walk the whole tree.
        lit &= finite(ox) & finite(oy) & finite(oz) & finite(sdx) & finite(sdy) & finite(sdz) &
               ((sdx * sdx + sdy * sdy + sdz * sdz) > 0) & ~(tfar < 0);
        st(shadow_valid, lit);
        set_rays(shadow, ox, oy, oz, sdx, sdy, sdz, tfar);

        int shadows = 0;
        for (int lane = 0; lane < kLanes; ++lane) shadows += shadow_valid[lane] != 0;
        if (shadows > 0) {
            record_rays(record, shadow, shadow_valid, shadow_kind);
            occluded(sc, shadow_valid, context, shadow);
            out.rays += uint64_t(shadows);
            const vi add = ldi(shadow_valid) & (ldf(shadow.tfar) >= 0);
            const vf cr = add ? ldf(contrib_r) : zero, cg = add ? ldf(contrib_g) : zero,
                     cb = add ? ldf(contrib_b) : zero;
            accumulate(s.l_r, s.l_g, s.l_b, cr, cg, cb);
            if (aovs) accumulate(s.nee_r, s.nee_g, s.nee_b, cr, cg, cb);  // its technique
        }
    }
}

}  // namespace mist_wavefront
