#pragma once
// Next-event estimation: direct light at a shading point from explicit light samples, shared
// by the `direct` and `pathtracer` integrators.
#include "renderer/integrators/integrator.h"

namespace mist {

/// Unshadowed-then-shadowed contribution f * Le / pdf of one light sample, or black when the
/// sample fails, lies below the surface or is occluded. `pdf` is the full density of the sample
/// (light choice included); `mis_other_pdf` > 0 applies the MIS weight against BSDF sampling.
template <class Bsdf = AnyBsdf>
inline Rgb light_sample_contribution(const IntegratorContext& ctx, const ShadingPoint& sp,
                                     const LightSample& ls, float pdf, float weight_pdf,
                                     bool apply_mis) {
    if (!ls.valid() || !(pdf > 0)) return {};
    // Reflection only: the light must be on the viewer's side of the geometric surface.
    if (dot(ls.wi, sp.ng) <= 0) return {};
    const Vec3f wi = sp.frame.to_local(ls.wi);
    const Rgb f = Bsdf::eval(*sp.material, sp.wo, wi);
    if (is_black(f)) return {};
    const Ray shadow =
        ls.is_delta
            ? spawn_shadow_ray_towards(sp.p, sp.p_error, sp.ng, ls.wi, ls.distance)
            : spawn_shadow_ray(sp.p, sp.p_error, sp.ng, ls.position, ls.position_error, ls.normal);
    if (!is_valid_ray(shadow) || ctx.scene.occluded(shadow, ctx.counters)) return {};
    float w = 1.0f;
    if (apply_mis && !ls.is_delta) {
        const float pdf_bsdf =
            direction_pdf<Bsdf>(ctx.settings.importance_sampling, *sp.material, sp.wo, wi);
        w = mis_weight(ctx.settings, weight_pdf, pdf_bsdf);
    }
    return f * ls.radiance * (w / pdf);
}

/// The course's direct lighting (hw2): every light, `light_samples` samples each (stratified
/// on a grid when light_stratify is on), delta lights once.
inline Rgb direct_light_all_lights(const IntegratorContext& ctx, const ShadingPoint& sp,
                                   Sampler& sampler) {
    Rgb sum;
    const int n = ctx.settings.light_samples;
    for (const Light& light : ctx.scene.lights) {
        if (light.is_delta()) {
            sum += light_sample_contribution(ctx, sp, light.sample_delta(sp.p), 1.0f, 1.0f, false);
            continue;
        }
        Rgb light_sum;
        for (int k = 0; k < n; ++k) {
            Vec2f u = sampler.next_2d();
            if (ctx.settings.light_stratify) u = stratified_2d(k, n, u);
            const LightSample ls = light.sample(sp.p, u, ctx.settings.quad_light_sampling);
            light_sum += light_sample_contribution(ctx, sp, ls, ls.pdf, ls.pdf, false);
        }
        sum += light_sum / float(n);
    }
    return sum;
}

/// NEE of the path tracer: `light_samples` samples, each choosing one light with the scene's
/// light sampler (uniform or by power), MIS-weighted against BSDF sampling when `apply_mis`.
/// With n light samples and one BSDF sample the weights use n * pdf_light (Veach 1997,
/// eq. 9.13, multi-sample model with sample counts).
template <class Bsdf = AnyBsdf>
inline Rgb direct_light_one_light(const IntegratorContext& ctx, const ShadingPoint& sp,
                                  Sampler& sampler, bool apply_mis) {
    const LightSampler& chooser = ctx.scene.light_sampler(ctx.settings.light_selection);
    if (chooser.empty()) return {};
    const int n = ctx.settings.light_samples;
    Rgb sum;
    for (int k = 0; k < n; ++k) {
        const float u_light = sampler.next_1d_if(chooser.size() > 1);
        Vec2f u = sampler.next_2d();
        if (ctx.settings.light_stratify) u = stratified_2d(k, n, u);
        const uint32_t l = chooser.sample(u_light);
        const float pmf = chooser.pmf(l);
        const LightSample ls =
            ctx.scene.lights[l].sample(sp.p, u, ctx.settings.quad_light_sampling);
        const float pdf = pmf * ls.pdf;
        sum += light_sample_contribution<Bsdf>(ctx, sp, ls, pdf, float(n) * pdf, apply_mis);
    }
    return sum / float(n);
}

/// Delta lights when NEE is off: they cannot be hit by BSDF rays, so light sampling is their
/// only estimator; every delta light is sampled once so that all strategies agree.
template <class Bsdf = AnyBsdf>
inline Rgb direct_light_delta_only(const IntegratorContext& ctx, const ShadingPoint& sp) {
    Rgb sum;
    for (uint32_t l : ctx.scene.delta_lights)
        sum += light_sample_contribution<Bsdf>(ctx, sp, ctx.scene.lights[l].sample_delta(sp.p),
                                               1.0f, 1.0f, false);
    return sum;
}

}  // namespace mist
