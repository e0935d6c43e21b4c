#pragma once
/**
 * Directional light: radiance arriving from `direction` (unit, pointing towards the light) at
 * every point, no falloff. A delta light: reached by light sampling only.
 */
#include <limits>

#include "renderer/lights/light_sample.h"

namespace mist {

struct DirectionalLight {
    Vec3f direction;
    Rgb radiance;

    LightSample sample(Vec3f /*p*/) const {
        LightSample s;
        s.wi = direction;
        s.distance = std::numeric_limits<float>::infinity();
        s.radiance = radiance;
        s.pdf = 1;
        s.is_delta = true;
        return s;
    }

    /// Power through a disk of the scene's bounding radius (pbrt-v4 DistantLight::Phi).
    float power(float scene_radius) const {
        return kPi * scene_radius * scene_radius * luminance(radiance);
    }
};

}  // namespace mist
