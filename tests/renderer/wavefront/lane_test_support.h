#pragma once
// Shared by the tests that hold the wavefront kernel's lane functions against their scalar
// twins (lane_probes.h): the skip where this build or CPU has no kernel, float distances, the
// kernel's random numbers, exact float text, and random shading points.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

#include "renderer/math/frame.h"
#include "renderer/math/vec.h"
#include "renderer/wavefront/lane_probes.h"
#include "renderer/wavefront/wavefront_render.h"

namespace mist::test {

/// Skips the test where the build has no wavefront kernel or the CPU lacks AVX2 or FMA (the
/// probes would not run there).
#define MIST_SKIP_WITHOUT_WAVEFRONT()                                                   \
    do {                                                                                \
        if (!::mist::wavefront_available() || !__builtin_cpu_supports("avx2") ||        \
            !__builtin_cpu_supports("fma"))                                             \
            GTEST_SKIP() << "this build or CPU has no wavefront kernel (AVX2 and FMA)"; \
    } while (0)

/// Floats between a and b (0: equal; both finite, same sign assumed by callers that care).
inline int64_t ulps_apart(float a, float b) {
    int32_t ia, ib;
    std::memcpy(&ia, &a, 4), std::memcpy(&ib, &b, 4);
    // Map the sign-magnitude bits to a monotonic integer line.
    const int64_t la = ia < 0 ? int64_t(INT32_MIN) - ia : ia;
    const int64_t lb = ib < 0 ? int64_t(INT32_MIN) - ib : ib;
    return la > lb ? la - lb : lb - la;
}

/// The kernel's random numbers: multiples of 2^-24 in [0, 1).
inline float random_u(std::mt19937& rng) {
    return float(rng() >> 8) * (1.0f / 16777216.0f);
}

/// A float as text that reads back as the same float (for scenes written as .test text).
inline std::string exact(float x) {
    char text[32];
    std::snprintf(text, sizeof text, "%.9g", double(x));
    return text;
}

/// |a - b| / max(|b|, floor): relative error, absolute below `floor`.
inline double rel_error(double a, double b, double floor = 1e-30) {
    return std::abs(a - b) / std::max(std::abs(b), floor);
}

/// A uniformly distributed unit vector.
inline Vec3f random_unit(std::mt19937& rng) {
    std::normal_distribution<float> g(0.0f, 1.0f);
    for (;;) {
        const Vec3f v{g(rng), g(rng), g(rng)};
        const float l = length(v);
        if (l > 1e-3f) return v / l;
    }
}

/// A unit vector with local z (around frame f's normal) at least `min_z`: above the surface by
/// a margin, so that the kernel and the scalar code take the same side of every cos > 0 test.
inline Vec3f random_above(std::mt19937& rng, const Frame& f, float min_z) {
    for (;;) {
        Vec3f v = random_unit(rng);
        if (std::abs(v.z) < 1.0f && std::abs(dot(v, f.n)) >= min_z)
            return dot(v, f.n) > 0 ? v : v - f.n * (2.0f * dot(v, f.n));
    }
}

/// A lane's value of a 3 x 8 array.
inline Vec3f lane(const float v[3][8], int l) {
    return {v[0][l], v[1][l], v[2][l]};
}
inline void set_lane(float v[3][8], int l, Vec3f x) {
    v[0][l] = x.x, v[1][l] = x.y, v[2][l] = x.z;
}

}  // namespace mist::test
