#pragma once
/**
 * Light: a closed set of light types behind one tag, dispatched with a switch. Quad lights come
 * first in Scene::lights, so quad light k (and its Embree primitives 2k, 2k+1) is light k.
 */
#include <cstdint>

#include "renderer/lights/directional_light.h"
#include "renderer/lights/point_light.h"
#include "renderer/lights/quad_light.h"

namespace mist {

enum class LightType : uint8_t { Quad, Point, Directional };

struct Light {
    LightType type = LightType::Quad;
    QuadLight quad;
    PointLight point;
    DirectionalLight directional;

    bool is_delta() const { return type != LightType::Quad; }

    /// \param u and \param mode (the job's quad_light_sampling) used by area lights only.
    MIST_FORCE_INLINE LightSample sample(Vec3f p, Vec2f u, QuadLightSampling mode) const {
        return type == LightType::Quad ? quad.sample(p, u, mode) : sample_delta(p);
    }
    /// The one sample of a delta light (point or directional); an invalid sample for a quad.
    LightSample sample_delta(Vec3f p) const {
        switch (type) {
            case LightType::Quad:
                return {};
            case LightType::Point:
                return point.sample(p);
            case LightType::Directional:
                return directional.sample(p);
        }
        return {};
    }
};

}  // namespace mist
