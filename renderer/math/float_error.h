#pragma once
// Bounds on floating-point rounding error, for spawning rays off surfaces at any scene scale
// (pbrt-v4, section 6.8 "Managing Rounding Error"; Higham, "Accuracy and Stability of Numerical
// Algorithms", 2002, gamma_n).
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "renderer/util/force_inline.h"

#include "renderer/math/vec.h"

namespace mist {

/// Half a float ulp at 1: the relative error of one correctly rounded operation.
inline constexpr float kMachineEpsilon = std::numeric_limits<float>::epsilon() * 0.5f;

/// gamma_n = n e / (1 - n e): bounds the relative error of n chained roundings.
constexpr float gamma_bound(int n) {
    return (float(n) * kMachineEpsilon) / (1.0f - float(n) * kMachineEpsilon);
}

/// The next float above `v` (identity for +inf and NaN; -0 and +0 both step to the smallest
/// positive subnormal).
MIST_FORCE_INLINE float next_float_up(float v) {
    if (std::isinf(v) && v > 0) return v;
    if (v == -0.0f) v = 0.0f;
    uint32_t bits = std::bit_cast<uint32_t>(v);
    bits = v >= 0 ? bits + 1 : bits - 1;
    return std::bit_cast<float>(bits);
}

/// The next float below `v`.
MIST_FORCE_INLINE float next_float_down(float v) {
    if (std::isinf(v) && v < 0) return v;
    if (v == 0.0f) v = -0.0f;
    uint32_t bits = std::bit_cast<uint32_t>(v);
    bits = v > 0 ? bits - 1 : bits + 1;
    return std::bit_cast<float>(bits);
}

}  // namespace mist
