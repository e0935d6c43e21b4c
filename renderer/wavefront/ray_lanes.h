#pragma once
// Packets of 8 rays for Embree 3: set up, recorded for the replay, and traced as rtcIntersect8 /
// rtcOccluded8 packets or, with KernelScene::single_rays, one ray at a time.
#include <embree3/rtcore.h>

#include "renderer/wavefront/simd_lanes.h"
#include "renderer/wavefront/wavefront_kernel.h"

namespace mist_wavefront {

/// Lane k of a packet as one ray.
inline RTCRay lane_ray(const RTCRay8& r, int k) {
    RTCRay one;
    one.org_x = r.org_x[k], one.org_y = r.org_y[k], one.org_z = r.org_z[k];
    one.dir_x = r.dir_x[k], one.dir_y = r.dir_y[k], one.dir_z = r.dir_z[k];
    one.tnear = r.tnear[k], one.tfar = r.tfar[k], one.time = 0;
    one.mask = 0xffffffffu, one.id = 0, one.flags = 0;
    return one;
}

/// The valid lanes of `rays`, before they are traced, appended to `record` until it is full.
inline void record_rays(RayRecord* record, const RTCRay8& rays, const int* valid, const int* kind) {
    if (!record) return;
    for (int k = 0; k < kLanes; ++k) {
        if (!valid[k] || record->size == record->capacity) continue;
        record->rays[record->size] = lane_ray(rays, k);
        record->kinds[record->size++] = uint8_t(kind[k]);
    }
}

/// rtcIntersect8 of the valid lanes, or each of them with rtcIntersect1.
inline void intersect(const KernelScene& sc, const int* valid, RTCIntersectContext& context,
                      RTCRayHit8& rh) {
    if (!sc.single_rays) {
        rtcIntersect8(valid, sc.rtc, &context, &rh);
        return;
    }
    for (int k = 0; k < kLanes; ++k) {
        if (!valid[k]) continue;
        RTCRayHit one;
        one.ray = lane_ray(rh.ray, k);
        one.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        one.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(sc.rtc, &context, &one);
        rh.hit.geomID[k] = one.hit.geomID, rh.hit.primID[k] = one.hit.primID;
        rh.hit.u[k] = one.hit.u, rh.hit.v[k] = one.hit.v;
        rh.hit.Ng_x[k] = one.hit.Ng_x, rh.hit.Ng_y[k] = one.hit.Ng_y;
        rh.hit.Ng_z[k] = one.hit.Ng_z, rh.ray.tfar[k] = one.ray.tfar;
    }
}

/// rtcOccluded8 of the valid lanes, or each of them with rtcOccluded1 (tfar < 0: occluded).
inline void occluded(const KernelScene& sc, const int* valid, RTCIntersectContext& context,
                     RTCRay8& rays) {
    if (!sc.single_rays) {
        rtcOccluded8(valid, sc.rtc, &context, &rays);
        return;
    }
    for (int k = 0; k < kLanes; ++k) {
        if (!valid[k]) continue;
        RTCRay one = lane_ray(rays, k);
        rtcOccluded1(sc.rtc, &context, &one);
        rays.tfar[k] = one.tfar;
    }
}

/// Every lane of `r` set to the ray (o, d) over [0, tfar], as Embree wants a fresh ray.
inline void set_rays(RTCRay8& r, vf ox, vf oy, vf oz, vf dx, vf dy, vf dz, vf tfar) {
    st(r.org_x, ox), st(r.org_y, oy), st(r.org_z, oz);
    st(r.dir_x, dx), st(r.dir_y, dy), st(r.dir_z, dz);
    st(r.tnear, vf{}), st(r.tfar, tfar), st(r.time, vf{});
    st(r.mask, vu{} + 0xffffffffu), st(r.id, vu{}), st(r.flags, vu{});
}

/// Closest-hit rays (o, d) in every lane of `rh`, their hits cleared.
inline void set_closest_rays(RTCRayHit8& rh, vf ox, vf oy, vf oz, vf dx, vf dy, vf dz) {
    set_rays(rh.ray, ox, oy, oz, dx, dy, dz, splat(kInfinity));
    st(rh.hit.geomID, vu{} + RTC_INVALID_GEOMETRY_ID);
    st(rh.hit.instID[0], vu{} + RTC_INVALID_GEOMETRY_ID);
}

inline void init_context(RTCIntersectContext& c) {
    // rtcInitIntersectContext by hand: that inline function is not compiled in this file.
    c.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    c.filter = nullptr;
    c.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

}  // namespace mist_wavefront
