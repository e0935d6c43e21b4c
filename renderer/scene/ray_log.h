#pragma once
// The rays a render traces, recorded in the order it traces them, so that mist bench can trace
// exactly the same rays again with nothing else around them (compare/raw_throughput.h):
// the renderer's rays/s over that replay's is its overhead on the same ray distribution.
// Recording costs one predictable branch per ray when off (TraceCounters::log is null).
#include <embree3/rtcore.h>

#include <cstdint>
#include <vector>

namespace mist {

enum class LoggedRayKind : uint8_t {
    Closest,          ///< rtcIntersect1, incoherent (bounce rays)
    ClosestCoherent,  ///< rtcIntersect1 with the coherent hint (Scene::intersect(.., true))
    Occlusion,        ///< rtcOccluded1 (shadow rays)
    PacketStart,      ///< first ray of an rtcIntersect8 packet (camera rays, coherent hint)
    PacketLane,       ///< a further ray of the packet that the last PacketStart began
};

struct RayLog {
    std::vector<RTCRay> rays;
    std::vector<LoggedRayKind> kinds;
    void add(const RTCRay& r, LoggedRayKind k) {
        rays.push_back(r);
        kinds.push_back(k);
    }
};

/// The logs of one recorded pass: tiles t with t % tile_stride == 0, one log each (in the
/// pass's tile order), so that a large image is recorded on a spread-out subset of its tiles.
struct PassRayLogs {
    int tile_stride = 1;
    std::vector<RayLog> tiles;
    uint64_t ray_count() const {
        uint64_t n = 0;
        for (const RayLog& t : tiles) n += t.rays.size();
        return n;
    }
};

}  // namespace mist
