#pragma once
/**
 * Modified Phong BRDF (Lafortune & Willems 1994; CSE 168 hw4):
 *   f = kd / pi + ks (s + 2) / (2 pi) max(0, r . wi)^s,  r = reflect(wo, n).
 *
 * Parameters: kd, ks (RGB), s = shininess (> 0). Energy conserving when kd + ks <= 1.
 * Sampling (lecture 9): the specular lobe is chosen with probability t = avg(ks) / (avg(kd) +
 * avg(ks)) (t = 0 when both are black, so sampling and pdf agree) and sampled with a power-cosine
 * lobe around r; otherwise a cosine-weighted hemisphere around n. The pdf is the mixture
 *   (1 - t) cos(theta_i) / pi + t (s + 1) / (2 pi) max(0, r . wi)^s.
 */
#include <algorithm>
#include <cmath>

#include "renderer/materials/bsdf_sample.h"
#include "renderer/math/frame.h"
#include "renderer/sampling/warp.h"

namespace mist {

struct Phong {
    Rgb kd, ks;
    float shininess = 1;
    float specular_probability = 0;  ///< t above, precomputed by make()

    static Phong make(Rgb kd, Rgb ks, float shininess) {
        const float d = average(kd), s = average(ks);
        const float t = d + s > 0 ? s / (d + s) : 0.0f;
        return {kd, ks, shininess, std::clamp(t, 0.0f, 1.0f)};
    }

    static Vec3f mirror(Vec3f wo) { return {-wo.x, -wo.y, wo.z}; }

    Rgb eval(Vec3f wo, Vec3f wi) const {
        if (wi.z <= 0 || wo.z <= 0) return {};
        if (specular_probability == 0) return kd * kInvPi * wi.z;  // no lobe: skip the powf
        const float cos_r = std::max(0.0f, dot(mirror(wo), wi));
        const float spec = (shininess + 2.0f) * kInv2Pi * std::pow(cos_r, shininess);
        return (kd * kInvPi + ks * spec) * wi.z;
    }

    float pdf(Vec3f wo, Vec3f wi) const {
        if (wi.z <= 0 || wo.z <= 0) return 0.0f;
        if (specular_probability == 0) return cosine_hemisphere_pdf(wi.z);
        const float cos_r = dot(mirror(wo), wi);
        return (1.0f - specular_probability) * cosine_hemisphere_pdf(wi.z) +
               specular_probability * power_cosine_pdf(cos_r, shininess);
    }

    /// `u_lobe` picks the lobe, `u` places the direction inside it.
    BsdfSample sample(Vec3f wo, float u_lobe, Vec2f u) const {
        if (wo.z <= 0) return {};
        Vec3f wi;
        if (u_lobe < specular_probability) {
            wi = Frame::from_normal(mirror(wo)).to_world(sample_power_cosine(u, shininess));
        } else {
            wi = sample_cosine_hemisphere(u);
        }
        const float p = pdf(wo, wi);
        if (!(p > 0)) return {};
        return {wi, eval(wo, wi) / p, p};
    }
};

}  // namespace mist
