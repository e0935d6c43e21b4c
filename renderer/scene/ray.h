#pragma once
// Rays and robust spawning. Every ray handed to Embree goes through to_rtc(), which sets
// mask = -1 (Debian's Embree is built with ray masks: a zero mask misses everything) and checks
// that origin and direction are finite (a NaN ray walks the whole BVH).
#include <embree3/rtcore.h>

#include <cstdint>
#include <limits>

#include "renderer/math/float_error.h"
#include "renderer/math/vec.h"
#include "renderer/util/check.h"
#include "renderer/util/force_inline.h"

namespace mist {

struct Ray {
    Vec3f origin;
    Vec3f direction;
    float tnear = 0;
    float tfar = std::numeric_limits<float>::infinity();
};

MIST_FORCE_INLINE bool is_valid_ray(const Ray& r) {
    return is_finite(r.origin) && is_finite(r.direction) && dot(r.direction, r.direction) > 0 &&
           r.tnear >= 0 && !(r.tfar < r.tnear);
}

MIST_FORCE_INLINE RTCRay to_rtc(const Ray& r) {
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

inline constexpr int kRayPacketSize = 8;

/// Closest hits of rays[0 .. count) (count 1 to kRayPacketSize) as one rtcIntersect8 packet
/// with the coherent hint (camera rays): the renderer's and mist bench's replay's one way of
/// tracing a packet. Lanes from `count` on are masked off; `out.hit.geomID[k]` tells a hit.
inline void intersect_packet8(RTCScene scene, const RTCRay* rays, int count, RTCRayHit8& out) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(32) int valid[kRayPacketSize];
    for (int k = 0; k < kRayPacketSize; ++k) {
        valid[k] = k < count ? -1 : 0;
        const RTCRay& r = rays[k < count ? k : 0];  // masked lanes repeat ray 0
        out.ray.org_x[k] = r.org_x, out.ray.org_y[k] = r.org_y, out.ray.org_z[k] = r.org_z;
        out.ray.dir_x[k] = r.dir_x, out.ray.dir_y[k] = r.dir_y, out.ray.dir_z[k] = r.dir_z;
        out.ray.tnear[k] = r.tnear, out.ray.tfar[k] = r.tfar, out.ray.time[k] = r.time;
        out.ray.mask[k] = r.mask, out.ray.id[k] = r.id, out.ray.flags[k] = r.flags;
        out.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        out.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect8(valid, scene, &context, &out);
}

/// How far beyond the rounding-error bound of a hit point a spawned ray starts. The bound
/// (pbrt-v4 section 6.8.6) covers the error of the point itself; the intersectors add their own
/// (Embree's triangle test subtracts the origin from the vertices first; the sphere test's roots
/// cancel), for which pbrt has conservative t tests and Embree has none. Measured by
/// tests/stress/self_intersection_test.cpp over 1.4 million rays leaving triangles and
/// ellipsoids of size 1e-6 to 1e6, down to 1e-4 from grazing: triangles are never hit again
/// from a margin of 1, ellipsoids from 8 (4: 8 self-hits). 16 is twice that.
inline constexpr float kSpawnErrorMargin = 16.0f;

/// Moves `p`, whose absolute rounding error per axis is at most `p_error`, off its surface
/// along the unit normal `n` (the side the new ray leaves on), past the error bound, and rounds
/// away from the surface (pbrt-v4 OffsetRayOrigin). Every term scales with the coordinates of
/// the primitive, so the offset is the same fraction of the scene at any scale (the fixed
/// 1/65536 of Waechter & Binder near the origin leaked light through the corners of a box 2e-4
/// wide). `margin` other than the default is for tests.
MIST_FORCE_INLINE Vec3f offset_ray_origin(Vec3f p, Vec3f p_error, Vec3f n,
                                          float margin = kSpawnErrorMargin) {
    const float d = margin * dot(abs(n), p_error);
    const Vec3f offset = n * d;
    Vec3f out = p + offset;
    for (int i = 0; i < 3; ++i) {
        if (offset[i] > 0) {
            out[i] = next_float_up(out[i]);
        } else if (offset[i] < 0) {
            out[i] = next_float_down(out[i]);
        }
    }
    return out;
}

/// Ray leaving a surface point (error bound `p_error`, geometric normal `ng`) in direction `w`.
MIST_FORCE_INLINE Ray spawn_ray(Vec3f p, Vec3f p_error, Vec3f ng, Vec3f w) {
    const Vec3f n = dot(w, ng) >= 0 ? ng : -ng;
    return {offset_ray_origin(p, p_error, n), w, 0.0f, std::numeric_limits<float>::infinity()};
}

/// Fraction of a shadow ray's length left out at its far end (pbrt-v4's ShadowEpsilon): the
/// target is offset off its surface too, this is a second guard for grazing targets.
inline constexpr float kShadowEpsilon = 1e-4f;

/// Shadow ray between two surface points, both ends offset off their surfaces (towards each
/// other) by their error bounds, so neither end's own surface occludes it.
MIST_FORCE_INLINE Ray spawn_shadow_ray(Vec3f p, Vec3f p_error, Vec3f ng, Vec3f target,
                                       Vec3f target_error, Vec3f target_ng) {
    const Vec3f to = target - p;
    const Vec3f o = offset_ray_origin(p, p_error, dot(to, ng) >= 0 ? ng : -ng);
    const Vec3f t =
        offset_ray_origin(target, target_error, dot(to, target_ng) <= 0 ? target_ng : -target_ng);
    const Vec3f d = t - o;
    const float dist = length(d);
    return {o, d / dist, 0.0f, dist * (1.0f - kShadowEpsilon)};
}

/// Shadow ray towards a point light (`distance` finite) or along a direction (infinite).
MIST_FORCE_INLINE Ray spawn_shadow_ray_towards(Vec3f p, Vec3f p_error, Vec3f ng, Vec3f wi,
                                               float distance) {
    const Vec3f o = offset_ray_origin(p, p_error, dot(wi, ng) >= 0 ? ng : -ng);
    const float tfar = distance < std::numeric_limits<float>::infinity()
                           ? distance * (1.0f - kShadowEpsilon)
                           : std::numeric_limits<float>::infinity();
    return {o, wi, 0.0f, tfar};
}

}  // namespace mist
