#pragma once
/**
 * Noise-free direct lighting from polygonal lights on diffuse surfaces (CSE 168 hw2
 * `analyticdirect`): the irradiance vector of a polygon with constant radiance Le,
 *   Phi(r) = 1/2 sum_k theta_k Gamma_k,  theta_k = angle between v_k - r and v_k+1 - r,
 *   Gamma_k = normalize((v_k - r) x (v_k+1 - r)),
 * gives L = kd / pi * Le * (Phi . n) (Arvo, "Applications of Irradiance Tensors to the
 * Simulation of Non-Lambertian Phenomena", SIGGRAPH 1995). No shadows, no horizon clipping
 * (as in the course); a receiver behind a one-sided light, or a negative Phi . n, gets nothing
 * from that light. Vertices are taken in the order a, a+ab, a+ab+ac, a+ac.
 */
#include <algorithm>
#include <cmath>

#include "renderer/integrators/integrator.h"

namespace mist {

inline Vec3f polygon_irradiance_vector(const QuadLight& q, Vec3f r) {
    const Vec3f v[4] = {q.corner, q.corner + q.edge_ab, q.corner + q.edge_ab + q.edge_ac,
                        q.corner + q.edge_ac};
    Vec3f phi;
    for (int k = 0; k < 4; ++k) {
        const Vec3f a = v[k] - r, b = v[(k + 1) % 4] - r;
        const float cos_theta = std::clamp(dot(normalize(a), normalize(b)), -1.0f, 1.0f);
        const float theta = std::acos(cos_theta);
        const Vec3f g = cross(a, b);
        const float len = length(g);
        if (len > 0) phi += g * (theta / len);
    }
    return phi * 0.5f;
}

inline RadianceSample analytic_direct_li(const IntegratorContext& ctx, const CameraHit& camera,
                                         Sampler& /*sampler*/) {
    RadianceSample out;
    if (!camera.found) return out;
    const SurfaceHit& hit = camera.hit;
    const Vec3f wo_world = -camera.ray.direction;
    out.L = surface_emission(ctx.scene, hit, wo_world);
    if (hit.light >= 0) return out;
    const Material& m = ctx.scene.materials[hit.material];
    const Vec3f n = dot(hit.ng, wo_world) < 0 ? -hit.ng : hit.ng;
    for (uint32_t l = 0; l < ctx.scene.quad_light_count; ++l) {
        const QuadLight& q = ctx.scene.lights[l].quad;
        if (dot(hit.p - q.corner, q.normal) <= 0) continue;  // behind the emitting side
        const float e = dot(polygon_irradiance_vector(q, hit.p), n);
        if (e > 0) out.nee += m.kd * q.radiance * (kInvPi * e);
    }
    out.L += out.nee;
    return out;
}

}  // namespace mist
