#pragma once
/**
 * GGX microfacet BRDF with a diffuse base (Walter, Marschner, Li, Torrance, "Microfacet Models
 * for Refraction through Rough Surfaces", EGSR 2007; CSE 168 hw4):
 *   f = kd / pi + F(wi.h) G(wi, wo) D(h) / (4 (n.wi) (n.wo))
 * with D = GGX, G = G1(wi) G1(wo), G1(v) = 2 / (1 + sqrt(1 + alpha^2 tan^2 theta_v)) (separable
 * Smith), and Schlick's Fresnel F = ks + (1 - ks)(1 - wi.h)^5.
 *
 * Parameters: kd, ks (RGB; ks is F0), alpha = roughness used directly (clamped below at
 * kMinAlpha so D stays finite in float).
 * Sampling: the specular lobe with probability t = max(0.25, avg(ks) / (avg(kd) + avg(ks)))
 * (the floor keeps Fresnel highlights sampled when ks is small), a GGX normal visible from wo
 * (Heitz 2018; density D_wo(h) = G1(wo) (wo.h) D(h) / (n.wo)), reflected about h; the Jacobian
 * of the reflection is 1 / (4 h.wo), so
 * pdf = (1 - t) cos(theta_i) / pi + t G1(wo) D(h) / (4 n.wo).
 * The specular lobe's sample weight is then F G1(wi) <= 1: sampling D(h) (n.h) instead (the
 * course's rule, Walter 2007) has weights G (wo.h) / ((n.wo)(n.h)) that grow without bound at
 * grazing wo, which is where a glossy floor seen by the camera is.
 *
 * Energy: the diffuse base is added to the Fresnel-weighted specular lobe without coupling (as
 * the course defines the model), so at grazing angles the albedo can exceed 1 even when
 * kd + ks <= 1 (measured: 1.39 for kd 0.9, ks 0.1, alpha 0.05 at 85 degrees). The specular
 * lobe alone never exceeds 1.
 */
#include <algorithm>
#include <cmath>

#include "renderer/materials/bsdf_sample.h"
#include "renderer/sampling/ggx_terms.h"
#include "renderer/sampling/warp.h"

namespace mist {

struct Ggx {
    static constexpr float kMinAlpha = 1e-4f;

    Rgb kd, ks;
    float alpha = 0.5f;
    float specular_probability = 0.25f;

    static Ggx make(Rgb kd, Rgb ks, float roughness) {
        const float d = average(kd), s = average(ks);
        const float ratio = d + s > 0 ? s / (d + s) : 0.0f;
        return {kd, ks, std::max(roughness, kMinAlpha),
                std::clamp(std::max(0.25f, ratio), 0.0f, 1.0f)};
    }

    /// Separable Smith masking for one direction, written with cos^2 so that tan^2 never
    /// overflows: 2 / (1 + sqrt(1 + alpha^2 (1 - cos^2) / cos^2)).
    float g1(float cos_v) const {
        if (cos_v <= 0) return 0.0f;
        return smith_g1_term(cos_v, alpha * alpha, [](float x) { return std::sqrt(x); });
    }

    Rgb eval(Vec3f wo, Vec3f wi) const {
        if (wi.z <= 0 || wo.z <= 0) return {};
        const Vec3f sum = wi + wo;
        const float len = length(sum);
        Rgb f = kd * kInvPi;
        if (len > 0) {
            const Vec3f h = sum / len;
            const float wi_h = std::max(0.0f, dot(wi, h));
            const float schlick = schlick_weight(wi_h);  // (1 - wi.h)^5
            const Rgb fresnel = ks + (Rgb{1, 1, 1} - ks) * schlick;
            const float spec = g1(wi.z) * g1(wo.z) * ggx_d(h, alpha) / (4.0f * wi.z * wo.z);
            f += fresnel * spec;
        }
        return f * wi.z;
    }

    float pdf(Vec3f wo, Vec3f wi) const {
        if (wi.z <= 0 || wo.z <= 0) return 0.0f;
        float p = (1.0f - specular_probability) * cosine_hemisphere_pdf(wi.z);
        const Vec3f sum = wi + wo;
        const float len = length(sum);
        if (len > 0) {
            // Both directions are above the surface, so wo.h = wi.h > 0 for their half vector.
            const Vec3f h = sum / len;
            p += specular_probability * g1(wo.z) * ggx_d(h, alpha) / (4.0f * wo.z);
        }
        return p;
    }

    BsdfSample sample(Vec3f wo, float u_lobe, Vec2f u) const {
        if (wo.z <= 0) return {};
        Vec3f wi;
        if (u_lobe < specular_probability) {
            const Vec3f h = sample_ggx_visible_normal(wo, u, alpha);
            wi = reflect(wo, h);
        } else {
            wi = sample_cosine_hemisphere(u);
        }
        const float p = pdf(wo, wi);
        if (!(p > 0)) return {};
        return {wi, eval(wo, wi) / p, p};
    }
};

}  // namespace mist
