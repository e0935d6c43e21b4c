#pragma once
/**
 * Unidirectional path tracer (CSE 168 hw3/hw4; the shape of pbrt-v4 PathIntegrator::Li).
 *
 * Settings: importance_sampling (hemisphere | cosine | brdf) draws bounce directions; nee
 * (off | on | mis) adds light samples at every vertex: `off` reaches area lights by BSDF rays
 * only, `on` by light samples only (emission found by BSDF rays is skipped for sampled
 * lights), `mis` weights both with the balance or power heuristic (Veach & Guibas 1995).
 * Emissive ordinary surfaces are never light-sampled, so BSDF rays always count them.
 * max_depth counts bounces: 0 = emission seen by the camera only, 1 = direct lighting, -1 =
 * unbounded (terminated by Russian roulette, capped at kMaxPathBounces). Russian roulette, when
 * on, continues with probability min(max component of throughput, 1) after each bounce.
 */
#include <algorithm>

#include "renderer/integrators/light_sampling.h"

namespace mist {

inline RadianceSample path_tracer_li(const IntegratorContext& ctx, Ray ray, Sampler& sampler) {
    const RenderSettings& s = ctx.settings;
    const Scene& scene = ctx.scene;
    const int max_bounces = s.max_depth < 0 ? kMaxPathBounces : s.max_depth;
    const LightSampler& chooser = scene.light_sampler(s.light_selection);

    RadianceSample out;
    Rgb beta{1, 1, 1};
    float prev_pdf = 0;  // solid-angle pdf of the direction that led here
    Vec3f prev_p;        // the vertex it left from
    for (int depth = 0;; ++depth) {
        SurfaceHit hit;
        if (!scene.intersect(ray, hit, ctx.counters, depth == 0)) break;
        const Vec3f wo_world = -ray.direction;

        // Emission found by this ray: a path of `depth` bounces.
        const Rgb le = surface_emission(scene, hit, wo_world);
        if (!is_black(le)) {
            if (depth == 0) {
                out.L += beta * le;
            } else {
                float w = 1.0f;
                if (hit.light >= 0 && s.nee == NeeMode::On) {
                    w = 0.0f;
                } else if (hit.light >= 0 && s.nee == NeeMode::Mis) {
                    const float pdf_light =
                        float(s.light_samples) * chooser.pmf(uint32_t(hit.light)) *
                        scene.lights[uint32_t(hit.light)].quad.pdf_solid_angle(prev_p, hit.p);
                    w = mis_weight(s, prev_pdf, pdf_light);
                }
                const Rgb c = beta * le * w;
                out.L += c;
                out.bsdf += c;
            }
        }
        if (depth >= max_bounces) break;
        const ShadingPoint sp = make_shading_point(scene, hit, wo_world);
        if (!sp.material->reflects()) break;

        // Next-event estimation: paths of depth + 1 bounces ending on a light.
        Rgb direct;
        if (s.nee != NeeMode::Off) {
            direct = direct_light_one_light(ctx, sp, sampler, s.nee == NeeMode::Mis);
        } else if (scene.features.has_delta_lights) {
            direct = direct_light_delta_only(ctx, sp);
        }
        if (!is_black(direct)) {
            out.L += beta * direct;
            out.nee += beta * direct;
        }

        // Bounce.
        const DirectionSample ds =
            sample_direction(s.importance_sampling, *sp.material, sp.wo, sampler);
        if (!(ds.pdf > 0) || is_black(ds.weight)) break;
        const Vec3f wi_world = sp.frame.to_world(ds.wi);
        if (dot(wi_world, sp.ng) <= 0) break;  // below the geometric surface: no transmission
        beta *= ds.weight;
        if (s.russian_roulette) {
            const float survive = std::min(max_component(beta), 1.0f);
            if (!(sampler.next_1d() < survive)) break;
            beta = beta / survive;
        }
        prev_pdf = ds.pdf;
        prev_p = sp.p;
        ray = spawn_ray(sp.p, sp.ng, wi_world);
        if (!is_valid_ray(ray)) break;
    }
    return out;
}

}  // namespace mist
