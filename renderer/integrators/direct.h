#pragma once
/**
 * Direct lighting by light sampling (CSE 168 hw2 `direct`): emission seen by the camera plus,
 * at the first hit, every light sampled `light_samples` times (on an n x n grid of jittered
 * cells when light_stratify is on), with shadow rays. One bounce, no BSDF sampling.
 */
#include "renderer/integrators/light_sampling.h"

namespace mist {

inline RadianceSample direct_li(const IntegratorContext& ctx, const CameraHit& camera,
                                Sampler& sampler) {
    RadianceSample out;
    if (!camera.found) return out;
    const SurfaceHit& hit = camera.hit;
    const Vec3f wo_world = -camera.ray.direction;
    out.L = surface_emission(ctx.scene, hit, wo_world);
    if (ctx.settings.max_depth == 0) return out;
    const ShadingPoint sp = make_shading_point(ctx.scene, hit, wo_world);
    if (!sp.material->reflects()) return out;
    out.nee = direct_light_all_lights(ctx, sp, sampler);
    out.L += out.nee;
    return out;
}

}  // namespace mist
