#pragma once
// Russian roulette (Arvo and Kirk, "Particle Transport and Image Synthesis", SIGGRAPH 1990):
// after a bounce the path goes on with probability q = min(max component of its throughput, 1)
// and its throughput is divided by q, so the estimate stays unbiased while dim paths end early.
// path_tracer.h applies it from rr_depth on; the wavefront kernel's lane copy
// (renderer/wavefront/bounce_lanes.h) is held against this function by bounce_lanes_test.cpp.
#include <algorithm>

#include "renderer/math/rgb.h"

namespace mist {

/// The probability that Russian roulette keeps a path whose throughput is `beta`.
inline float roulette_survival(const Rgb& beta) {
    return std::min(max_component(beta), 1.0f);
}

}  // namespace mist
