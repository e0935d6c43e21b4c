#pragma once
/**
 * Whitted ray tracer of CSE 167/168 hw1: at each hit,
 *   ambient + emission + sum over point / directional lights of
 *   V * Le * (kd max(n.l, 0) + ks max(n.h, 0)^shininess)      (Blinn-Phong, h = half vector)
 * with the course's point-light attenuation and shadow rays, plus ks times the mirror
 * reflection, recursing up to max_depth bounces (-1: until ks vanishes, capped at
 * kMaxPathBounces). Quad lights are seen as emitters but do not illuminate here.
 */
#include <cmath>

#include "renderer/integrators/integrator.h"

namespace mist {

inline RadianceSample raytracer_li(const IntegratorContext& ctx, const CameraHit& camera,
                                   Sampler& /*sampler*/) {
    const Scene& scene = ctx.scene;
    const int max_bounces = ctx.settings.max_depth < 0 ? kMaxPathBounces : ctx.settings.max_depth;
    RadianceSample out;
    Rgb throughput{1, 1, 1};
    Ray ray = camera.ray;
    SurfaceHit hit = camera.hit;
    bool found = camera.found;
    for (int depth = 0;; ++depth) {
        if (!found) break;
        const Vec3f wo = -ray.direction;
        if (hit.light >= 0) {
            out.L += throughput * surface_emission(scene, hit, wo);
            break;
        }
        const Material& m = scene.materials[hit.material];
        const Vec3f ng = dot(hit.ng, wo) < 0 ? -hit.ng : hit.ng;
        const Vec3f n = dot(hit.ns, wo) < 0 ? -hit.ns : hit.ns;
        Rgb c = m.ambient + m.emission;
        for (uint32_t l : scene.delta_lights) {
            const LightSample ls = scene.lights[l].sample_delta(hit.p);
            if (!ls.valid()) continue;
            const float n_dot_l = dot(n, ls.wi);
            if (n_dot_l <= 0 || dot(ng, ls.wi) <= 0) continue;
            const Ray shadow = spawn_shadow_ray_towards(hit.p, hit.p_error, ng, ls.wi, ls.distance);
            if (!is_valid_ray(shadow) || scene.occluded(shadow, ctx.counters)) continue;
            const Vec3f h = normalize(ls.wi + wo);
            const float spec = std::pow(std::max(0.0f, dot(n, h)), m.shininess);
            c += ls.radiance * (m.kd * n_dot_l + m.ks * spec);
        }
        out.L += throughput * c;
        if (depth >= max_bounces || is_black(m.ks)) break;
        throughput *= m.ks;
        ray = spawn_ray(hit.p, hit.p_error, ng, reflect(wo, n));
        if (!is_valid_ray(ray)) break;
        found = scene.intersect(ray, hit, ctx.counters);
    }
    return out;
}

}  // namespace mist
