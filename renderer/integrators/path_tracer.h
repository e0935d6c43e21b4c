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
 *
 * One loop serves two kernels: the general one (path_tracer_li, all decisions at run time) and
 * the specialised ones (path_tracer_li_fixed), which render the same image.
 */
#include <algorithm>

#include "renderer/integrators/light_sampling.h"
#include "renderer/integrators/russian_roulette.h"

namespace mist {

/// What the path loop needs to know about the scene and the settings beyond the ray. The
/// general kernel fills it at run time; the specialised kernels (instantiated in render.cpp) use
/// PathConfigFixed, whose members are constants, so the compiler drops the branches and the
/// BSDF dispatch that the scene does not need.
struct PathConfigRuntime {
    using Bsdf = AnyBsdf;
    NeeMode nee = NeeMode::Mis;
    bool delta_lights = true;
    bool emissive_surfaces = true;
};
template <NeeMode kNee, bool kDeltaLights, bool kEmissiveSurfaces, class BsdfPolicy>
struct PathConfigFixed {
    using Bsdf = BsdfPolicy;
    static constexpr NeeMode nee = kNee;
    static constexpr bool delta_lights = kDeltaLights;
    static constexpr bool emissive_surfaces = kEmissiveSurfaces;
};

template <class Config>
inline RadianceSample path_trace(const IntegratorContext& ctx, const CameraHit& camera,
                                 Sampler& sampler, const Config& cfg) {
    using Bsdf = typename Config::Bsdf;
    const RenderSettings& s = ctx.settings;
    const Scene& scene = ctx.scene;
    const int max_bounces = s.max_depth < 0 ? kMaxPathBounces : s.max_depth;
    const LightSampler& chooser = scene.light_sampler(s.light_selection);
    // With NEE on, emission that a BSDF ray finds on a light counts zero; without emissive
    // ordinary surfaces, the ray of the last bounce can then find nothing that counts.
    const bool last_bounce_ray_useless = cfg.nee == NeeMode::On && !cfg.emissive_surfaces;

    RadianceSample out;
    Rgb beta{1, 1, 1};
    float prev_pdf = 0;  // solid-angle pdf of the direction that led here
    Vec3f prev_p;        // the vertex it left from
    Ray ray = camera.ray;
    SurfaceHit hit = camera.hit;
    bool found = camera.found;
    for (int depth = 0;; ++depth) {
        if (!found) break;
        const Vec3f wo_world = -ray.direction;

        // Emission found by this ray: a path of `depth` bounces.
        const Rgb le = surface_emission(scene, hit, wo_world);
        if (!is_black(le)) {
            if (depth == 0) {
                out.L += beta * le;
            } else {
                float w = 1.0f;
                if (hit.light >= 0 && cfg.nee == NeeMode::On) {
                    w = 0.0f;
                } else if (hit.light >= 0 && cfg.nee == NeeMode::Mis) {
                    const float pdf_light = float(s.light_samples) *
                                            chooser.pmf(uint32_t(hit.light)) *
                                            scene.lights[uint32_t(hit.light)].quad.pdf_solid_angle(
                                                prev_p, hit.p, s.quad_light_sampling);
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
        if (cfg.nee != NeeMode::Off) {
            direct = direct_light_one_light<Bsdf>(ctx, sp, sampler, cfg.nee == NeeMode::Mis);
        } else if (cfg.delta_lights) {
            direct = direct_light_delta_only<Bsdf>(ctx, sp);
        }
        if (!is_black(direct)) {
            out.L += beta * direct;
            out.nee += beta * direct;
        }
        if (last_bounce_ray_useless && depth + 1 >= max_bounces) break;

        // Bounce.
        const DirectionSample ds =
            sample_direction<Bsdf>(s.importance_sampling, *sp.material, sp.wo, sampler);
        if (!(ds.pdf > 0) || is_black(ds.weight)) break;
        const Vec3f wi_world = sp.frame.to_world(ds.wi);
        if (dot(wi_world, sp.ng) <= 0) break;  // below the geometric surface: no transmission
        beta *= ds.weight;
        if (s.russian_roulette && depth >= s.rr_depth) {
            const float survive = roulette_survival(beta);
            if (!(sampler.next_1d() < survive)) break;
            beta = beta / survive;
        }
        prev_pdf = ds.pdf;
        prev_p = sp.p;
        ray = spawn_ray(sp.p, sp.p_error, sp.ng, wi_world);
        if (!is_valid_ray(ray)) break;
        found = scene.intersect(ray, hit, ctx.counters);
    }
    return out;
}

/// The general kernel: every scene feature and setting decided per vertex at run time.
inline RadianceSample path_tracer_li(const IntegratorContext& ctx, const CameraHit& camera,
                                     Sampler& sampler) {
    const SceneFeatures& f = ctx.scene.features;
    const PathConfigRuntime cfg{ctx.settings.nee, f.has_delta_lights, f.has_emissive_surfaces};
    return path_trace(ctx, camera, sampler, cfg);
}

/// A specialised kernel (render.cpp chooses it from the scene's features).
template <class Config>
inline RadianceSample path_tracer_li_fixed(const IntegratorContext& ctx, const CameraHit& camera,
                                           Sampler& sampler) {
    return path_trace(ctx, camera, sampler, Config{});
}

}  // namespace mist
