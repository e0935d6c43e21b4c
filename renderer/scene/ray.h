#pragma once
// Rays and robust spawning. Every ray handed to Embree goes through to_rtc(), which sets
// mask = -1 (Debian's Embree is built with ray masks: a zero mask misses everything) and checks
// that origin and direction are finite (a NaN ray walks the whole BVH).
#include <embree3/rtcore.h>

#include <bit>
#include <cstdint>
#include <limits>

#include "renderer/math/vec.h"
#include "renderer/util/check.h"

namespace mist {

struct Ray {
    Vec3f origin;
    Vec3f direction;
    float tnear = 0;
    float tfar = std::numeric_limits<float>::infinity();
};

inline bool is_valid_ray(const Ray& r) {
    return is_finite(r.origin) && is_finite(r.direction) && dot(r.direction, r.direction) > 0 &&
           r.tnear >= 0 && !(r.tfar < r.tnear);
}

inline RTCRay to_rtc(const Ray& r) {
    MIST_DCHECK(is_valid_ray(r));
    RTCRay ray;
    ray.org_x = r.origin.x, ray.org_y = r.origin.y, ray.org_z = r.origin.z;
    ray.dir_x = r.direction.x, ray.dir_y = r.direction.y, ray.dir_z = r.direction.z;
    ray.tnear = r.tnear;
    ray.tfar = r.tfar;
    ray.time = 0;
    ray.mask = 0xffffffffu;
    ray.id = 0;
    ray.flags = 0;
    return ray;
}

/// Moves `p` off the surface along `n` (the side the new ray leaves on) by a few float ulps,
/// scaled with |p| (Waechter & Binder, "A Fast and Robust Method for Avoiding Self-
/// Intersection", Ray Tracing Gems, ch. 6, 2019). Keeps tnear = 0 valid at any scene scale.
inline Vec3f offset_ray_origin(Vec3f p, Vec3f n) {
    constexpr float kOrigin = 1.0f / 32.0f;
    constexpr float kFloatScale = 1.0f / 65536.0f;
    constexpr float kIntScale = 256.0f;
    Vec3f out;
    for (int i = 0; i < 3; ++i) {
        const int32_t of = int32_t(kIntScale * n[i]);
        const int32_t bits = std::bit_cast<int32_t>(p[i]);
        const float p_int = std::bit_cast<float>(bits + (p[i] < 0 ? -of : of));
        out[i] = std::abs(p[i]) < kOrigin ? p[i] + kFloatScale * n[i] : p_int;
    }
    return out;
}

/// Ray leaving a surface point with geometric normal `ng` in direction `w`.
inline Ray spawn_ray(Vec3f p, Vec3f ng, Vec3f w) {
    const Vec3f n = dot(w, ng) >= 0 ? ng : -ng;
    return {offset_ray_origin(p, n), w, 0.0f, std::numeric_limits<float>::infinity()};
}

/// Shadow ray between two surface points, both ends offset off their surfaces (towards each
/// other), so neither end's own surface occludes it.
inline Ray spawn_shadow_ray(Vec3f p, Vec3f ng, Vec3f target, Vec3f target_ng) {
    const Vec3f to = target - p;
    const Vec3f o = offset_ray_origin(p, dot(to, ng) >= 0 ? ng : -ng);
    const Vec3f t = offset_ray_origin(target, dot(to, target_ng) <= 0 ? target_ng : -target_ng);
    const Vec3f d = t - o;
    const float dist = length(d);
    return {o, d / dist, 0.0f, dist * (1.0f - 1e-4f)};
}

/// Shadow ray towards a point light (`distance` finite) or along a direction (infinite).
inline Ray spawn_shadow_ray_towards(Vec3f p, Vec3f ng, Vec3f wi, float distance) {
    const Vec3f o = offset_ray_origin(p, dot(wi, ng) >= 0 ? ng : -ng);
    const float tfar = distance < std::numeric_limits<float>::infinity()
                           ? distance * (1.0f - 1e-4f)
                           : std::numeric_limits<float>::infinity();
    return {o, wi, 0.0f, tfar};
}

}  // namespace mist
