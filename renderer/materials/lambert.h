#pragma once
/**
 * Ideal diffuse reflection, f = kd / pi.
 *
 * Parameters: kd (RGB in [0,1], the albedo). Sampled with the cosine-weighted hemisphere, so the
 * sample weight is exactly kd (a zero-variance estimator of the albedo).
 */
#include "renderer/materials/bsdf_sample.h"
#include "renderer/sampling/warp.h"

namespace mist {

struct Lambert {
    Rgb kd;

    Rgb eval(Vec3f wo, Vec3f wi) const {
        return wi.z > 0 && wo.z > 0 ? kd * (kInvPi * wi.z) : Rgb{};
    }
    float pdf(Vec3f wo, Vec3f wi) const { return wo.z > 0 ? cosine_hemisphere_pdf(wi.z) : 0.0f; }
    BsdfSample sample(Vec3f wo, Vec2f u) const {
        if (wo.z <= 0) return {};
        const Vec3f wi = sample_cosine_hemisphere(u);
        const float pdf = cosine_hemisphere_pdf(wi.z);
        if (!(pdf > 0)) return {};
        return {wi, kd, pdf};
    }
};

}  // namespace mist
