#include "compare/raw_throughput.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <vector>

#include "renderer/math/frame.h"
#include "renderer/sampling/rng.h"
#include "renderer/sampling/warp.h"
#include "renderer/util/fp_env.h"

namespace mist {
namespace {

using Clock = std::chrono::steady_clock;

/// rtcIntersect1 of one ray, nothing else; true when it hits.
bool closest_hit(RTCScene rtc, RTCIntersectContext& context, const RTCRay& ray) {
    RTCRayHit rh;
    rh.ray = ray;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(rtc, &context, &rh);
    return rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
}

/// Traces every ray once with rtcIntersect1; returns the wall seconds. The hit count is kept
/// (and returned through `hits`) so that the loop cannot be optimised away.
double trace_all(RTCScene rtc, const std::vector<RTCRay>& rays, bool coherent, uint64_t& hits) {
    std::atomic<uint64_t> total{0};
    const auto t0 = Clock::now();
    tbb::parallel_for(tbb::blocked_range<size_t>(0, rays.size(), 1024),
                      [&](const tbb::blocked_range<size_t>& r) {
                          FtzDazScope ftz;  // as in the render threads
                          RTCIntersectContext context;
                          rtcInitIntersectContext(&context);
                          context.flags = coherent ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT
                                                   : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
                          uint64_t local = 0;
                          for (size_t i = r.begin(); i != r.end(); ++i)
                              local += closest_hit(rtc, context, rays[i]);
                          total += local;
                      });
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    hits += total.load();
    return s;
}

/// `count` (1 to kRayPacketSize) camera rays as one packet, as Scene::intersect_packet traces
/// them; returns the hits.
uint64_t replay_packet(RTCScene rtc, const RTCRay* rays, size_t count) {
    alignas(32) RTCRayHit8 rh;
    intersect_packet8(rtc, rays, int(count), rh);
    uint64_t hits = 0;
    for (size_t k = 0; k < count; ++k) hits += rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
    return hits;
}

/// Traces the rays in groups of 8 consecutive ones (one pixel's samples when there are at least
/// 8 per pixel) with rtcIntersect8, as the renderer traces camera rays; returns the wall seconds.
double trace_all_packets8(RTCScene rtc, const std::vector<RTCRay>& rays, uint64_t& hits) {
    std::atomic<uint64_t> total{0};
    const auto t0 = Clock::now();
    constexpr size_t kN = kRayPacketSize;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, (rays.size() + kN - 1) / kN, 128),
                      [&](const tbb::blocked_range<size_t>& r) {
                          FtzDazScope ftz;  // as in the render threads
                          uint64_t local = 0;
                          for (size_t g = r.begin(); g != r.end(); ++g)
                              local += replay_packet(rtc, &rays[g * kN],
                                                     std::min(kN, rays.size() - g * kN));
                          total += local;
                      });
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    hits += total.load();
    return s;
}

/// One tile's logged rays traced again in order, each with the call the render made (the
/// coherence hint and the camera-ray packets included); returns the hits.
uint64_t replay_tile(RTCScene rtc, const RayLog& log) {
    uint64_t hits = 0;
    for (size_t i = 0; i < log.rays.size(); ++i) {
        const LoggedRayKind kind = log.kinds[i];
        if (kind == LoggedRayKind::PacketStart || kind == LoggedRayKind::PacketLane) {
            size_t n = 1;
            while (n < size_t(kRayPacketSize) && i + n < log.rays.size() &&
                   log.kinds[i + n] == LoggedRayKind::PacketLane)
                ++n;
            hits += replay_packet(rtc, &log.rays[i], n);
            i += n - 1;
            continue;
        }
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        if (kind == LoggedRayKind::Occlusion) {
            context.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
            RTCRay ray = log.rays[i];
            rtcOccluded1(rtc, &context, &ray);
            hits += ray.tfar < 0;
        } else {
            context.flags = kind == LoggedRayKind::ClosestCoherent
                                ? RTC_INTERSECT_CONTEXT_FLAG_COHERENT
                                : RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
            hits += closest_hit(rtc, context, log.rays[i]);
        }
    }
    return hits;
}

}  // namespace

RawThroughputResult measure_raw_throughput(const Scene& scene,
                                           const RawThroughputSettings& settings) {
    const Camera& cam = scene.camera;
    const uint64_t pixels = uint64_t(cam.width) * uint64_t(cam.height);
    const uint32_t spp =
        uint32_t(std::clamp<uint64_t>((settings.target_camera_rays + pixels - 1) / pixels, 1, 64));

    // Ray generation (untimed): camera rays in pixel order, bounce rays from their hits.
    const size_t n = size_t(pixels) * spp;
    std::vector<RTCRay> camera(n);
    std::vector<RTCRay> bounce(n);
    std::vector<uint8_t> has_bounce(n, 0);
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, n, 1024), [&](const tbb::blocked_range<size_t>& r) {
            TraceCounters counters;
            for (size_t i = r.begin(); i != r.end(); ++i) {
                const uint64_t pixel = i / spp;
                Pcg32 rng = Pcg32::for_sample(settings.seed, pixel, i % spp);
                const float x = float(pixel % uint64_t(cam.width)) + rng.next_float();
                const float y = float(pixel / uint64_t(cam.width)) + rng.next_float();
                const Ray ray = cam.generate_ray(x, y);
                camera[i] = to_rtc(ray);
                SurfaceHit hit;
                if (!scene.intersect(ray, hit, counters, true)) continue;
                // Face the normal towards the incoming ray, then a cosine lobe around it.
                const Vec3f n_in = dot(hit.ng, ray.direction) < 0 ? hit.ng : -hit.ng;
                const Vec3f local = sample_cosine_hemisphere({rng.next_float(), rng.next_float()});
                const Vec3f w = normalize(Frame::from_normal(n_in).to_world(local));
                const Ray b = spawn_ray(hit.p, hit.p_error, hit.ng, w);
                if (!is_valid_ray(b)) continue;
                bounce[i] = to_rtc(b);
                has_bounce[i] = 1;
            }
        });
    size_t kept = 0;
    for (size_t i = 0; i < n; ++i)
        if (has_bounce[i]) bounce[kept++] = bounce[i];
    bounce.resize(kept);

    RawThroughputResult out;
    out.camera_rays = camera.size();
    out.bounce_rays = bounce.size();
    uint64_t hits = 0;
    const RTCScene rtc = scene.rtc_scene();
    do {
        out.camera_seconds += trace_all(rtc, camera, true, hits);
        out.bounce_seconds += trace_all(rtc, bounce, false, hits);
        out.camera_packet_seconds += trace_all_packets8(rtc, camera, hits);
        ++out.passes;
    } while (out.camera_seconds + out.bounce_seconds + out.camera_packet_seconds <
                 settings.min_seconds &&
             out.passes < (1u << 20));
    // `hits` is the same every pass; reading it keeps the traces observable.
    if (hits == ~uint64_t(0)) out.passes = 0;
    return out;
}

RayReplayResult replay_rays(const Scene& scene, const PassRayLogs& logs, double min_seconds) {
    RayReplayResult out;
    out.rays = logs.ray_count();
    for (const RayLog& t : logs.tiles)
        for (LoggedRayKind k : t.kinds) out.occlusion_rays += k == LoggedRayKind::Occlusion;
    if (out.rays == 0) return out;
    const RTCScene rtc = scene.rtc_scene();
    uint64_t hits = 0;
    do {
        std::atomic<uint64_t> pass_hits{0};
        const auto t0 = Clock::now();
        tbb::parallel_for(tbb::blocked_range<size_t>(0, logs.tiles.size(), 1),
                          [&](const tbb::blocked_range<size_t>& r) {
                              FtzDazScope ftz;
                              uint64_t local = 0;
                              for (size_t t = r.begin(); t != r.end(); ++t)
                                  local += replay_tile(rtc, logs.tiles[t]);
                              pass_hits += local;
                          });
        out.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
        hits += pass_hits.load();
        ++out.passes;
    } while (out.seconds < min_seconds && out.passes < (1u << 20));
    // The hit count is the same every pass; reading it keeps the traces observable.
    if (hits == ~uint64_t(0)) out.passes = 0;
    return out;
}

}  // namespace mist
