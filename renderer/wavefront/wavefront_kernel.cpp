// The wavefront kernel (settings kernel=wavefront): 8 paths in lockstep, shaded all 8 at once with
// GCC's vector extensions and AVX2 gathers (this file and lane_probes.cpp are compiled with
// -mavx2 -mfma; written lane by lane instead, GCC vectorised none of it), their rays traced as
// rtcIntersect8 / rtcOccluded8 packets. A lane whose path ends takes the tile's next sample (path
// regeneration), so the packets stay full until the tile runs out of samples.
//
// render_tile is the loop over the stages, each in its header: regeneration and camera rays
// (path_lanes.h, lane_random.h), closest hits (ray_lanes.h), the hit rebuild and normals
// (surface_lanes.h), emission found (emission_lanes.h), the BSDFs (bsdf_lanes.h), light sampling
// (nee_lanes.h, quad_light_lanes.h, kernel_tables.h), the bounce and roulette (bounce_lanes.h),
// finished samples into the films (film_lanes.h). The stages that compute the shading are
// always_inline, so the loop's arithmetic is one body after inlining and FMA contraction joins
// the same operations across stages as it would within one function.
//
// It renders what mist's path tracer renders for the scenes it accepts (wavefront_scene.cpp
// checks them): the same estimator (emission found by a ray, weighted against light sampling
// under MIS; NEE to light_samples lights picked uniformly or by power, point and directional
// lights, quad lights sampled by area or, where mist's rule says so, by solid angle as mist's
// spherical_rectangle.h does it (in double, 4 lanes at a time: spherical_rectangle_lanes.h);
// under NEE off every delta light; hemisphere, cosine or BSDF bounces with weight
// f cos / pdf in the shading normal's frame; mist's roulette; under NEE on, with nothing emissive
// but the lights, the last bounce's ray not traced), the same hit-point rebuild and ray offsets
// (pbrt-v4 section 6.8.6; spheres through mist's own sphere_hit), but its own random numbers (a
// counter hash per sample and dimension, or under sampler=sobol its own hashes seeding mist's
// padded Owen-scrambled Sobol'), so its image agrees with mist's within noise, not bit for bit.
#include "renderer/wavefront/wavefront_kernel.h"

#include <embree3/rtcore.h>
#include <immintrin.h>

#include "renderer/wavefront/bounce_lanes.h"
#include "renderer/wavefront/bsdf_lanes.h"
#include "renderer/wavefront/emission_lanes.h"
#include "renderer/wavefront/film_lanes.h"
#include "renderer/wavefront/kernel_tables.h"
#include "renderer/wavefront/lane_random.h"
#include "renderer/wavefront/nee_lanes.h"
#include "renderer/wavefront/path_lanes.h"
#include "renderer/wavefront/quad_light_lanes.h"
#include "renderer/wavefront/ray_lanes.h"
#include "renderer/wavefront/simd_lanes.h"
#include "renderer/wavefront/surface_lanes.h"

namespace mist_wavefront {

TileResult render_tile(const KernelScene& sc, const TileRequest& request, const TileFilms& films,
                       RayRecord* record) {
    TileResult out;
    const bool aovs = films.nee != nullptr;
    Lanes s{};  // empty lanes are read (and masked) too
    for (int k = 0; k < kLanes; ++k) s.pixel[k] = -1;
    SampleCursor cursor(request);

    alignas(32) RTCRayHit8 rh;
    alignas(32) int valid[kLanes], kind[kLanes];
    RTCIntersectContext context;
    init_context(context);
    const Tables t(sc);

    for (;;) {
        // Regenerate: empty lanes take the tile's next samples.
        const int active = regenerate(sc, s, cursor);
        if (active == 0) break;

        // Closest hits.
        for (int k = 0; k < kLanes; ++k) {
            valid[k] = s.pixel[k] >= 0 ? -1 : 0;
            kind[k] = s.camera[k] ? kRecordedCamera : kRecordedBounce;
        }
        set_closest_rays(rh, ldf(s.ox), ldf(s.oy), ldf(s.oz), ldf(s.dx), ldf(s.dy), ldf(s.dz));
        record_rays(record, rh.ray, valid, kind);
        intersect(sc, valid, context, rh);
        out.rays += uint64_t(active);

        // Shade all 8 lanes at once. Lanes that are empty, missed, or compute what does not
        // apply to them, do so on clamped indices, and their results are masked.
        const vf one = splat(1.0f);
        SurfaceLanes h = rebuild_hits(sc, t, s, valid, rh);
        const vf dx = ldf(s.dx), dy = ldf(s.dy), dz = ldf(s.dz);
        const vi depth = ldi(s.depth);
        const vf beta_r = ldf(s.beta_r), beta_g = ldf(s.beta_g), beta_b = ldf(s.beta_b);
        add_found_emission(sc, t, h, dx, dy, dz, depth, beta_r, beta_g, beta_b, aovs, s);

        // Shading is in the frame of the shading normal ns; the geometric normal g only
        // offsets rays and keeps them on the viewer's side of the surface.
        shading_normals(sc, h, dx, dy, dz);
        const BsdfLanes b = make_bsdf_lanes(read_materials(t, h.material), h.surface_hit, h.nsx,
                                            h.nsy, h.nsz, dx, dy, dz);
        // mist's Material::reflects(): every material but the lights' black one (a GGX lobe
        // with ks = 0 still has Schlick's Fresnel term at grazing angles).
        const vi reflects = h.surface_hit & (t.reflects.as_int(h.material) != 0);

        // Random numbers (SampleNumbers: a counter hash, or Sobol'), per lane and dimension, in
        // mist's order: per light sample the light pick (when there are several lights) and the
        // point on the light, then the bounce and the roulette.
        const vu dim = ldu(s.dim);
        const SampleNumbers rn{ldu(s.key), ldu(s.rev), sc.sobol_dim1_reversed};
        const uint32_t light_dims = sc.light_count > 1 ? 3u : 2u;
        const vu bounce_dim = dim + uint32_t(sc.light_samples) * light_dims;
        vf u1, u2;
        rn.get2(bounce_dim, u1, u2);
        const vf u_lobe = rn.get1(bounce_dim + 2u);
        const vf u_rr = rn.get1(bounce_dim + 3u);
        st(s.dim, bounce_dim + 4u);

        sample_lights(sc, t, rn, dim, h, b, reflects, depth, beta_r, beta_g, beta_b, aovs, s,
                      context, record, out);

        // Bounce: weight f cos / pdf. Not after the last bounce; under NEE on, with nothing
        // emissive but the lights, the last bounce's ray could find nothing that counts and is
        // not traced.
        const BounceDirection d = sample_bounce_direction(b, h.surface_hit, sc.brdf_sampling,
                                                          sc.hemisphere_sampling, u1, u2, u_lobe);
        const vf nx = d.nx, ny = d.ny, nz = d.nz;
        BounceWeight w = bounce_weight(b, d, sc.brdf_sampling, sc.hemisphere_sampling);
        const bool last_ray_useless = !sc.nee_off && !sc.mis && !sc.material_emission;
        vi bounce = reflects &
                    (last_ray_useless ? depth + 1 < sc.max_bounces : depth < sc.max_bounces) &
                    (w.cos_n > 0) & (w.pdf_dir > 0) & ((w.wr > 0) | (w.wg > 0) | (w.wb > 0)) &
                    // mist's path_trace: no bounce below the geometric surface.
                    ((nx * h.gx + ny * h.gy + nz * h.gz) > 0) &
                    // mist's is_valid_ray: a path whose next ray is not finite ends there.
                    finite(h.ox) & finite(h.oy) & finite(h.oz) & finite(nx) & finite(ny) &
                    finite(nz) & ((nx * nx + ny * ny + nz * nz) > 0);
        if (sc.russian_roulette)
            bounce &= russian_roulette(bounce & (depth >= sc.rr_depth), u_rr, beta_r, beta_g,
                                       beta_b, w.wr, w.wg, w.wb);

        // The paths that bounce move on; the others end.
        st(s.ox, bounce ? h.ox : ldf(s.ox));
        st(s.oy, bounce ? h.oy : ldf(s.oy));
        st(s.oz, bounce ? h.oz : ldf(s.oz));
        st(s.dx, bounce ? nx : dx);
        st(s.dy, bounce ? ny : dy);
        st(s.dz, bounce ? nz : dz);
        st(s.beta_r, beta_r * (bounce ? w.wr : one));
        st(s.beta_g, beta_g * (bounce ? w.wg : one));
        st(s.beta_b, beta_b * (bounce ? w.wb : one));
        st(s.prev_pdf, w.pdf_dir);
        st(s.prev_x, h.px), st(s.prev_y, h.py), st(s.prev_z, h.pz);
        st(s.depth, depth - bounce);  // bounce is -1 where true
        st(s.camera, vi{});
        vi path_ends = h.live & ~bounce;

        // A bounce whose ray is its path's last (traced under MIS and NEE off only).
        const vi last = bounce & (depth + 1 >= sc.max_bounces);
        if (any(last)) {
            trace_last_bounces(sc, t, last, h.ox, h.oy, h.oz, nx, ny, nz, h.px, h.py, h.pz,
                               w.pdf_dir, depth, beta_r, beta_g, beta_b, w.wr, w.wg, w.wb, aovs, s,
                               rh, context, record, out);
            path_ends |= last;
        }
        if (any(path_ends)) finish_samples(films, s, path_ends, out);
    }
    return out;
}

void sample_numbers(const KernelScene& sc, uint32_t pixel, const uint32_t sample[8], uint32_t dim,
                    bool pair, float x[8], float y[8]) {
    // The caller's arrays need not be 32-byte aligned: copied through aligned ones.
    alignas(32) uint32_t samples[kLanes];
    alignas(32) float out_x[kLanes], out_y[kLanes];
    __builtin_memcpy(samples, sample, sizeof samples);
    const SampleNumbers rn = numbers_for(sc, vu{} + pixel, ldu(samples));
    vf a = splat(0.0f), b = splat(0.0f);
    if (pair) {
        rn.get2(vu{} + dim, a, b);
    } else {
        a = rn.get1(vu{} + dim);
    }
    st(out_x, a), st(out_y, b);
    __builtin_memcpy(x, out_x, sizeof out_x);
    __builtin_memcpy(y, out_y, sizeof out_y);
}

void quad_solid_angle_lanes(const KernelScene& sc, const int32_t light[8], const float px[8],
                            const float py[8], const float pz[8], float u1[8], float u2[8],
                            float solid_angle[8]) {
    alignas(32) int32_t rows[kLanes];
    alignas(32) float p[3][kLanes], u[2][kLanes], out[kLanes];
    __builtin_memcpy(rows, light, sizeof rows);
    __builtin_memcpy(p[0], px, sizeof p[0]), __builtin_memcpy(p[1], py, sizeof p[1]);
    __builtin_memcpy(p[2], pz, sizeof p[2]);
    __builtin_memcpy(u[0], u1, sizeof u[0]), __builtin_memcpy(u[1], u2, sizeof u[1]);
    const Tables t(sc);
    const vu row = vu(ldi(rows));
    const vi mask = solid_angle_lanes(t, vi{} - 1, row, ldf(p[0]), ldf(p[1]), ldf(p[2]));
    vf a = ldf(u[0]), b = ldf(u[1]);
    st(out, spherical_solid_angle(sc, mask, quad_lanes(t, row, row), ldf(p[0]), ldf(p[1]),
                                  ldf(p[2]), &a, &b));
    st(u[0], a), st(u[1], b);
    __builtin_memcpy(u1, u[0], sizeof u[0]), __builtin_memcpy(u2, u[1], sizeof u[1]);
    __builtin_memcpy(solid_angle, out, sizeof out);
}

}  // namespace mist_wavefront
