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

    /// \param u used by area lights only.
    MIST_FORCE_INLINE LightSample sample(Vec3f p, Vec2f u,
                                         QuadLightSampling mode = QuadLightSampling::Area) const {
        switch (type) {
            case LightType::Quad:
                return quad.sample(p, u, mode);
            case LightType::Point:
                return point.sample(p);
            case LightType::Directional:
                return directional.sample(p);
        }
        return {};
    }
};

}  // namespace mist
