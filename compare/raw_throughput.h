#pragma once
// Raw Embree throughput on a scene (mist bench): the rays a path tracer traces, traced
// with rtcIntersect1 in a tight loop and nothing else (no hit rebuild, no shading, no sampling),
// so the renderer's rays/s can be read as a share of what Embree alone gives on that scene.
//
// The rays: one camera ray per sample through a jittered position in each pixel, and, for each
// camera ray that hits, one cosine-distributed bounce ray from the hit point (the distribution
// of a diffuse path's first bounce). They are generated once, untimed, then traced in passes
// over TBB threads of the calling arena until `min_seconds` of tracing are spent. The camera
// rays are also traced in 8-ray rtcIntersect8 packets, as the renderer traces them (reported
// apart; the combined figure stays rtcIntersect1's).
#include <cstdint>

#include "renderer/scene/ray_log.h"
#include "renderer/scene/scene.h"

namespace mist {

struct RawThroughputSettings {
    uint64_t target_camera_rays = 1u
                                  << 18;  ///< samples per pixel = ceil(this / pixels), at most 64
    double min_seconds = 0.5;             ///< tracing passes repeat until this much time is spent
    uint64_t seed = 0;
};

struct RawThroughputResult {
    uint64_t camera_rays = 0;  ///< rays in one pass
    uint64_t bounce_rays = 0;
    uint32_t passes = 0;
    double camera_seconds = 0;  ///< over all passes
    double bounce_seconds = 0;
    /// The camera rays again in 8-ray packets (rtcIntersect8; not in mrays_per_second()).
    double camera_packet_seconds = 0;
    double camera_mrays_per_second() const {
        return camera_seconds > 0 ? 1e-6 * double(camera_rays) * passes / camera_seconds : 0;
    }
    double camera_packet_mrays_per_second() const {
        return camera_packet_seconds > 0
                   ? 1e-6 * double(camera_rays) * passes / camera_packet_seconds
                   : 0;
    }
    double bounce_mrays_per_second() const {
        return bounce_seconds > 0 ? 1e-6 * double(bounce_rays) * passes / bounce_seconds : 0;
    }
    /// Camera and bounce rays together (the mix a path tracer's first two segments trace).
    double mrays_per_second() const {
        const double s = camera_seconds + bounce_seconds;
        return s > 0 ? 1e-6 * double(camera_rays + bounce_rays) * passes / s : 0;
    }
};

RawThroughputResult measure_raw_throughput(const Scene& scene,
                                           const RawThroughputSettings& settings);

/// A render's own rays traced again (ray_log.h): the same rays in the same order per tile, each
/// with the call the render made, and nothing else. The renderer's rays/s over this figure is
/// its overhead on exactly its ray distribution (shadow rays included).
struct RayReplayResult {
    uint64_t rays = 0;  ///< in one pass
    uint64_t occlusion_rays = 0;
    uint32_t passes = 0;
    double seconds = 0;  ///< over all passes
    double mrays_per_second() const {
        return seconds > 0 ? 1e-6 * double(rays) * passes / seconds : 0;
    }
};

/// Traces `logs` in passes over TBB threads of the calling arena (one task per tile, FTZ/DAZ on
/// as in render threads) until `min_seconds` of tracing are spent.
RayReplayResult replay_rays(const Scene& scene, const PassRayLogs& logs, double min_seconds);

}  // namespace mist
