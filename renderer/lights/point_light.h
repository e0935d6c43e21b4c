#pragma once
/**
 * Point light with the course's attenuation: Le = I / (c + l d + q d^2) (CSE 167/168 hw1;
 * attenuation 0 0 1 is the inverse-square law, the default 1 0 0 means no falloff).
 * A delta light: reached by light sampling only.
 */
#include <cmath>

#include "renderer/lights/light_sample.h"

namespace mist {

struct PointLight {
    Vec3f position;
    Rgb intensity;
    Vec3f attenuation{1, 0, 0};

    LightSample sample(Vec3f p) const {
        LightSample s;
        const Vec3f d = position - p;
        const float dist = length(d);
        if (!(dist > 0)) return {};
        s.wi = d / dist;
        s.distance = dist;
        s.position = position;
        const float falloff = attenuation.x + attenuation.y * dist + attenuation.z * dist * dist;
        if (!(falloff > 0)) return {};
        s.radiance = intensity / falloff;
        s.pdf = 1;
        s.is_delta = true;
        return s;
    }

    float power() const { return 4.0f * kPi * luminance(intensity); }
};

}  // namespace mist
