#pragma once
#include "renderer/math/rgb.h"
#include "renderer/math/vec.h"

namespace mist {

/// Result of sampling a BSDF. `wi` is in the shading frame (+z = normal). `weight` is
/// eval(wo, wi) / pdf, i.e. f * cos(theta_i) / pdf. A failed sample (direction below the
/// horizon, degenerate input) has pdf == 0 and must not be traced.
struct BsdfSample {
    Vec3f wi;
    Rgb weight;
    float pdf = 0;

    bool valid() const { return pdf > 0; }
};

}  // namespace mist
