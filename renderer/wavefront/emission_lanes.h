#pragma once
// The emission that a ray finds on a quad light, weighted as mist's path tracer weighs it:
// fully at the camera and under NEE off, against light sampling under MIS, 0 under NEE on.
#include <embree3/rtcore.h>

#include "renderer/wavefront/kernel_tables.h"
#include "renderer/wavefront/lane_math.h"
#include "renderer/wavefront/path_lanes.h"
#include "renderer/wavefront/quad_light_lanes.h"
#include "renderer/wavefront/ray_lanes.h"
#include "renderer/wavefront/simd_lanes.h"
#include "renderer/wavefront/surface_lanes.h"
#include "renderer/wavefront/wavefront_kernel.h"

namespace mist_wavefront {

/// A ray that found quad light emission: the hit (lanes light_hit, prim, u, v), the ray's
/// direction, the vertex it left with the solid-angle pdf of its direction there, its depth and
/// the path throughput.
struct EmissionQuery {
    vi light_hit;
    vu prim;
    vf u, v;
    vf dx, dy, dz;
    vf from_x, from_y, from_z, from_pdf;
    vi depth;
    vf beta_r, beta_g, beta_b;
};
struct Emission {
    vf r, g, b;
};

/// The emission a ray found, times the throughput: counted at the camera and under NEE off,
/// weighted against light sampling from the vertex it left under MIS, 0 under NEE on.
__attribute__((always_inline)) inline Emission emission(const KernelScene& sc, const Tables& t,
                                                        const EmissionQuery& q) {
    const vf zero = vf{}, one = splat(1.0f);
    const vu light = q.light_hit ? q.prim >> 1 : vu{};
    // Light sampling's density, n light samples in all (mist's path_trace: n pmf pdf).
    const vf pmf = t.pick_probability(sc, light) * float(sc.light_samples);
    const QuadLanes ql = quad_lanes(t, light, light);
    const vf cx = ql.cx, cy = ql.cy, cz = ql.cz, abx = ql.abx, aby = ql.aby, abz = ql.abz;
    const vf acx = ql.acx, acy = ql.acy, acz = ql.acz, nlx = ql.nx, nly = ql.ny, nlz = ql.nz;
    // Triangles (a, b, c) and (a, c, d) of the quad a, a+ab, a+ab+ac, a+ac.
    const vi odd = (q.prim & 1u) != 0;
    const vf wab = odd ? q.u : q.u + q.v, wac = odd ? q.u + q.v : q.v;
    const vf lx = cx + abx * wab + acx * wac, ly = cy + aby * wab + acy * wac,
             lz = cz + abz * wab + acz * wac;
    const vi front = (q.dx * nlx + q.dy * nly + q.dz * nlz) < 0;
    const vf qx = lx - q.from_x, qy = ly - q.from_y, qz = lz - q.from_z;
    const vf dist2 = qx * qx + qy * qy + qz * qz;
    const vf cos_l = -(qx * nlx + qy * nly + qz * nlz) / vsqrt(vmax(dist2, splat(1e-30f)));
    const vf area = t.quad_area(light);
    vf pdf_light =
        ((cos_l > 0) & (dist2 > 0)) ? pmf * dist2 / (vmax(cos_l, splat(1e-30f)) * area) : zero;
    if (sc.mis) {
        // Where light sampling from the vertex before would have been by solid angle.
        const vi near = solid_angle_lanes(t, q.light_hit & front & (q.depth > 0) & (pdf_light > 0),
                                          light, q.from_x, q.from_y, q.from_z);
        if (any(near)) {
            const vf omega =
                spherical_solid_angle(sc, near, ql, q.from_x, q.from_y, q.from_z, nullptr, nullptr);
            pdf_light = omega > 0 ? pmf / vmax(omega, splat(1e-30f)) : pdf_light;
        }
    }
    const vf w = q.depth == 0 || sc.nee_off ? one
                 : sc.mis ? mis_weight(q.from_pdf, pdf_light, sc.balance, sc.mis_power)
                          : zero;
    const vf e = (q.light_hit & front) ? w : zero;
    return {q.beta_r * t.light_intensity[0](light) * e, q.beta_g * t.light_intensity[1](light) * e,
            q.beta_b * t.light_intensity[2](light) * e};
}

/// The emission that the lanes' rays (direction d, from paths at `depth` with throughput beta)
/// found at their hits `h`, into the lanes' radiance in `s` (and with `aovs` the bounces' AOV):
/// a quad light's by emission(); an emissive surface's counted fully at every depth under every
/// NEE mode, as in mist's path_trace (it is not a light NEE samples).
__attribute__((always_inline)) inline void add_found_emission(const KernelScene& sc,
                                                              const Tables& t,
                                                              const SurfaceLanes& h, vf dx, vf dy,
                                                              vf dz, vi depth, vf beta_r, vf beta_g,
                                                              vf beta_b, bool aovs, Lanes& s) {
    const Emission e =
        emission(sc, t,
                 {h.light_hit, h.prim, h.u, h.v, dx, dy, dz, ldf(s.prev_x), ldf(s.prev_y),
                  ldf(s.prev_z), ldf(s.prev_pdf), depth, beta_r, beta_g, beta_b});
    vf er = e.r, eg = e.g, eb = e.b;
    if (sc.material_emission) {
        const vf zero_f = vf{};
        er += h.surface_hit ? beta_r * t.emission[0](h.material) : zero_f;
        eg += h.surface_hit ? beta_g * t.emission[1](h.material) : zero_f;
        eb += h.surface_hit ? beta_b * t.emission[2](h.material) : zero_f;
    }
    accumulate(s.l_r, s.l_g, s.l_b, er, eg, eb);
    if (aovs) {
        // The bounces' technique: emission found after at least one bounce.
        const vi bounced = depth > 0;
        const vf zero_f = vf{};
        accumulate(s.bsdf_r, s.bsdf_g, s.bsdf_b, bounced ? er : zero_f, bounced ? eg : zero_f,
                   bounced ? eb : zero_f);
    }
}

/// The last bounce's rays (lanes `last`, from p in direction n, with pdf_dir, after `depth`
/// bounces, throughput beta w): a ray that can find nothing but emission is traced at once and
/// its emission added, so that its lane's path ends in this round instead of taking a round of
/// full shading for that alone (the same estimator, the same rays). Uses `rh` as scratch.
__attribute__((always_inline)) inline void trace_last_bounces(
    const KernelScene& sc, const Tables& t, vi last, vf ox, vf oy, vf oz, vf nx, vf ny, vf nz,
    vf px, vf py, vf pz, vf pdf_dir, vi depth, vf beta_r, vf beta_g, vf beta_b, vf wr, vf wg, vf wb,
    bool aovs, Lanes& s, RTCRayHit8& rh, RTCIntersectContext& context, RayRecord* record,
    TileResult& out) {
    const vf zero = vf{};
    const vu zero_u = vu{};
    const int bounce_kind[kLanes] = {kRecordedBounce, kRecordedBounce, kRecordedBounce,
                                     kRecordedBounce, kRecordedBounce, kRecordedBounce,
                                     kRecordedBounce, kRecordedBounce};
    alignas(32) int last_valid[kLanes];
    st(last_valid, last);
    set_closest_rays(rh, ox, oy, oz, nx, ny, nz);
    record_rays(record, rh.ray, last_valid, bounce_kind);
    intersect(sc, last_valid, context, rh);
    out.rays += uint64_t(__builtin_popcount(unsigned(_mm256_movemask_ps(__m256(last)))));
    const vi found = last & (ldu(rh.hit.geomID) != RTC_INVALID_GEOMETRY_ID);
    const vu found_geom = found ? ldu(rh.hit.geomID) : zero_u;
    const vi found_kind = t.geom_kind.as_int(found_geom);
    const vi found_light = found & (found_kind == int32_t(kGeometryQuadLights));
    const Emission e =
        emission(sc, t,
                 {found_light, found_light ? ldu(rh.hit.primID) : zero_u,
                  found_light ? ldf(rh.hit.u) : zero, found_light ? ldf(rh.hit.v) : zero, nx, ny,
                  nz, px, py, pz, pdf_dir, depth + 1, beta_r * wr, beta_g * wg, beta_b * wb});
    vf er = found_light ? e.r : zero, eg = found_light ? e.g : zero, eb = found_light ? e.b : zero;
    if (sc.material_emission) {
        // An emissive surface found by the last ray: its material without the rebuild.
        const vi found_mesh = found & (found_kind == int32_t(kGeometryMesh));
        const vi found_sphere = found & (found_kind == int32_t(kGeometrySpheres));
        const vu found_prim = found ? ldu(rh.hit.primID) : zero_u;
        const vu found_tri =
            found_mesh ? vu(t.geom_triangle_offset.as_int(found_geom)) + found_prim : zero_u;
        const vu m = found_sphere ? gather(sc.sphere_material, found_prim)
                                  : gather(sc.triangle_material, found_tri);
        const vi surface = found_mesh | found_sphere;
        er += surface ? beta_r * wr * t.emission[0](m) : zero;
        eg += surface ? beta_g * wg * t.emission[1](m) : zero;
        eb += surface ? beta_b * wb * t.emission[2](m) : zero;
    }
    accumulate(s.l_r, s.l_g, s.l_b, er, eg, eb);
    if (aovs) accumulate(s.bsdf_r, s.bsdf_g, s.bsdf_b, er, eg, eb);  // after a bounce
}

}  // namespace mist_wavefront
