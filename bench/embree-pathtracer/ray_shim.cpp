// An LD_PRELOAD library that sits between a renderer and libembree3. It counts every ray the
// renderer traces through Embree's C API (rtcIntersect1, rtcOccluded1, and the lanes of
// rtcIntersect8 and rtcOccluded8) and, with MIST_RAY_SHIM_RECORD=N, keeps N rays of each rendering
// thread and replays them through the same scene, with the same context, in a loop that does
// nothing else: Embree alone on that renderer's own ray distribution, as `mist bench` measures it
// for mist. The ratio of the two (renderer rays/s over replay rays/s) is the "close to the
// hardware limit" figure, measured the same way for any renderer that calls Embree's C API: mist
// and Embree's own tutorial path tracer.
//
// Environment:
//   MIST_RAY_SHIM_OUT     file for the JSON report written at exit (default: standard error)
//   MIST_RAY_SHIM_RECORD  rays per thread to record and replay (default 0: count only)
//   MIST_RAY_SHIM_SKIP    rays per thread to let pass before recording (default 0), so that the
//                         recording comes from the middle of a render, not its first pixels or
//                         passes
//   MIST_RAY_SHIM_REPEAT  replays of the recordings, the fastest is reported (default 3)
//   MIST_RAY_SHIM_STREAM  also replay the single rays as streams of up to this many (default 0:
//                         not): rtcIntersect1M for the closest-hit rays and rtcOccluded1M for the
//                         shadow rays, each kind in its recorded order, as a wavefront renderer
//                         would trace them ("stream_seconds")
//
// The replay runs when the renderer releases the recorded scene (rtcReleaseScene), so after its
// render, never during it: one replay thread per thread that recorded, all started together, with
// the renderer's CPU affinity. Threads that did not fill their recording are not replayed. Counting
// costs one relaxed increment per call, so a counting run's wall time is the render's.
#include <embree3/rtcore.h>

#include <dlfcn.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <barrier>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace {

template <typename Fn>
Fn next_symbol(const char* name) {
    void* symbol = dlsym(RTLD_NEXT, name);
    if (symbol == nullptr) {
        std::fprintf(stderr, "ray_shim: %s not found after the shim (is libembree3 linked?)\n",
                     name);
        std::abort();
    }
    return reinterpret_cast<Fn>(symbol);
}

/// libembree3's own entry points, the ones this library stands in front of or replays with.
struct EmbreeFunctions {
    decltype(&rtcIntersect1) intersect1 = next_symbol<decltype(intersect1)>("rtcIntersect1");
    decltype(&rtcOccluded1) occluded1 = next_symbol<decltype(occluded1)>("rtcOccluded1");
    decltype(&rtcIntersect8) intersect8 = next_symbol<decltype(intersect8)>("rtcIntersect8");
    decltype(&rtcOccluded8) occluded8 = next_symbol<decltype(occluded8)>("rtcOccluded8");
    decltype(&rtcIntersect1M) intersect1m = next_symbol<decltype(intersect1m)>("rtcIntersect1M");
    decltype(&rtcOccluded1M) occluded1m = next_symbol<decltype(occluded1m)>("rtcOccluded1M");
    decltype(&rtcReleaseScene) release_scene =
        next_symbol<decltype(release_scene)>("rtcReleaseScene");
};

const EmbreeFunctions& embree() {
    static const EmbreeFunctions functions;
    return functions;
}

/// A recorded ray ready to trace again: its hit cleared, as the renderer passed it.
RTCRayHit fresh_hit(const RTCRay& ray) {
    RTCRayHit rayhit{};
    rayhit.ray = ray;
    rayhit.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rayhit.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    return rayhit;
}

std::size_t env_size(const char* name, std::size_t fallback) {
    const char* value = std::getenv(name);
    return value != nullptr ? std::strtoull(value, nullptr, 10) : fallback;
}

/// Per-thread ray counts, each on its own cache line. Only the owning thread writes them (a relaxed
/// load and store, no locked instruction); the exit report reads them.
struct alignas(64) ThreadCounts {
    std::atomic<std::uint64_t> intersect{0};
    std::atomic<std::uint64_t> occluded{0};
    std::atomic<std::uint64_t> packets{0};
    std::atomic<std::uint64_t> packet_lanes{0};
    std::atomic<std::uint64_t> occluded_packets{0};
    std::atomic<std::uint64_t> occluded_packet_lanes{0};
};

constexpr int kMaxThreads = 256;
ThreadCounts g_counts[kMaxThreads];
std::atomic<int> g_thread_count{0};

void bump(std::atomic<std::uint64_t>& counter, std::uint64_t by = 1) {
    counter.store(counter.load(std::memory_order_relaxed) + by, std::memory_order_relaxed);
}

enum class Kind : std::uint8_t { Intersect, Occluded, Packet, OccludedPacket };

struct RecordedCall {
    Kind kind;
    RTCScene scene;
    RTCIntersectContext context;
    std::uint32_t index;  ///< into rays (Intersect, Occluded), packets or occluded packets
};

struct RecordedPacket {
    std::array<int, 8> valid;
    RTCRayHit8 rays;
};

struct RecordedOccludedPacket {
    std::array<int, 8> valid;
    RTCRay8 rays;
};

struct ReplayResult {
    int thread = 0;
    std::uint64_t intersect = 0, occluded = 0, packets = 0, packet_lanes = 0;
    std::uint64_t occluded_packets = 0, occluded_packet_lanes = 0;
    std::uint64_t rays() const {
        return intersect + occluded + packet_lanes + occluded_packet_lanes;
    }
    double best_seconds = 0.0;
    double best_stream_seconds = 0.0;  ///< 0: no stream replay
};

// Embree's tutorials extend the context with one user pointer (IntersectContext::userRayExt) that
// their occlusion filter writes a transparency through; the recorded one pointed into a stack frame
// long gone, so a replay gives every call a scratch block instead.
struct ExtendedContext {
    RTCIntersectContext context;
    void* user;
};

/// One thread's recording: N rays in the order it traced them, after it let MIST_RAY_SHIM_SKIP
/// rays pass, all of one scene (the first it recorded). Written only by its thread while recording;
/// read by the replay after the render.
class Recording {
  public:
    explicit Recording(int thread)
        : m_thread(thread),
          m_skip(env_size("MIST_RAY_SHIM_SKIP", 0)),
          m_limit(env_size("MIST_RAY_SHIM_RECORD", 0)) {
        m_calls.reserve(m_limit);
        m_rays.reserve(m_limit);
    }

    /// Whether this call's rays are to be recorded; counts the skipped ones.
    bool wants(std::size_t rays) {
        if (m_limit == 0 || full()) return false;
        if (m_skipped >= m_skip) return true;
        m_skipped += rays;
        return false;
    }

    bool full() const { return m_ray_count.load(std::memory_order_acquire) >= m_limit; }
    bool traced(RTCScene scene) const { return !m_calls.empty() && m_calls.front().scene == scene; }

    void add_ray(Kind kind, RTCScene scene, const RTCIntersectContext* context, const RTCRay& ray) {
        if (!m_calls.empty() && scene != m_calls.front().scene) return;  // one scene per recording
        m_calls.push_back({kind, scene, *context, static_cast<std::uint32_t>(m_rays.size())});
        m_rays.push_back(ray);
        m_ray_count.store(m_ray_count.load(std::memory_order_relaxed) + 1,
                          std::memory_order_release);
    }

    void add_packet(const int* valid, RTCScene scene, const RTCIntersectContext* context,
                    const RTCRayHit8& rays, int lanes) {
        if (!m_calls.empty() && scene != m_calls.front().scene) return;  // one scene per recording
        RecordedPacket packet{};
        std::copy(valid, valid + 8, packet.valid.begin());
        packet.rays = rays;
        m_calls.push_back(
            {Kind::Packet, scene, *context, static_cast<std::uint32_t>(m_packets.size())});
        m_packets.push_back(packet);
        m_ray_count.store(
            m_ray_count.load(std::memory_order_relaxed) + static_cast<std::size_t>(lanes),
            std::memory_order_release);
    }

    void add_occluded_packet(const int* valid, RTCScene scene, const RTCIntersectContext* context,
                             const RTCRay8& rays, int lanes) {
        if (!m_calls.empty() && scene != m_calls.front().scene) return;  // one scene per recording
        RecordedOccludedPacket packet{};
        std::copy(valid, valid + 8, packet.valid.begin());
        packet.rays = rays;
        m_calls.push_back({Kind::OccludedPacket, scene, *context,
                           static_cast<std::uint32_t>(m_occluded_packets.size())});
        m_occluded_packets.push_back(packet);
        m_ray_count.store(
            m_ray_count.load(std::memory_order_relaxed) + static_cast<std::size_t>(lanes),
            std::memory_order_release);
    }

    ReplayResult summary() const {
        ReplayResult result;
        result.thread = m_thread;
        for (const RecordedCall& call : m_calls) {
            if (call.kind == Kind::Intersect) ++result.intersect;
            if (call.kind == Kind::Occluded) ++result.occluded;
            if (call.kind == Kind::Packet) {
                ++result.packets;
                for (int valid : m_packets[call.index].valid)
                    result.packet_lanes += valid != 0 ? 1 : 0;
            }
            if (call.kind == Kind::OccludedPacket) {
                ++result.occluded_packets;
                for (int valid : m_occluded_packets[call.index].valid)
                    result.occluded_packet_lanes += valid != 0 ? 1 : 0;
            }
        }
        return result;
    }

    /// Traces the recording again in a loop that does nothing else: a fresh copy of each ray (the
    /// call writes tfar and the hit), the recorded scene and context, results discarded.
    double replay_once() {
        const EmbreeFunctions& real = embree();
        alignas(64) float scratch[16] = {};
        const auto start = std::chrono::steady_clock::now();
        unsigned checksum = 0;
        for (const RecordedCall& call : m_calls) {
            ExtendedContext extended{call.context, scratch};
            RTCIntersectContext& context = extended.context;
            if (call.kind == Kind::Intersect) {
                RTCRayHit rayhit = fresh_hit(m_rays[call.index]);
                real.intersect1(call.scene, &context, &rayhit);
                checksum += rayhit.hit.geomID;
            } else if (call.kind == Kind::Occluded) {
                RTCRay ray = m_rays[call.index];
                real.occluded1(call.scene, &context, &ray);
                checksum += ray.tfar < 0.0f ? 1u : 0u;
            } else if (call.kind == Kind::Packet) {
                checksum += replay_packet(call, &context);
            } else {
                checksum += replay_occluded_packet(call, &context);
            }
        }
        const auto stop = std::chrono::steady_clock::now();
        m_checksum += checksum;  // keeps the results observable
        return std::chrono::duration<double>(stop - start).count();
    }

    /// The recording again with its single rays in streams of up to `stream` rays per call, each
    /// kind (closest hit, shadow) in its recorded order, the context of a stream's first ray for
    /// all of it; packets (closest hit and shadow) as recorded. Returns the wall seconds.
    double replay_streams_once(std::size_t stream) {
        const EmbreeFunctions& real = embree();
        std::vector<RTCRayHit> hits(stream);
        std::vector<RTCRay> shadows(stream);
        alignas(64) float scratch[16] = {};
        unsigned checksum = 0;
        const auto start = std::chrono::steady_clock::now();
        for (const Kind kind :
             {Kind::Packet, Kind::OccludedPacket, Kind::Intersect, Kind::Occluded}) {
            std::size_t i = 0;
            while (i < m_calls.size()) {
                while (i < m_calls.size() && m_calls[i].kind != kind) ++i;
                if (i == m_calls.size()) break;
                const RecordedCall& first = m_calls[i];
                ExtendedContext extended{first.context, scratch};
                if (kind == Kind::Packet || kind == Kind::OccludedPacket) {
                    checksum += kind == Kind::Packet
                                    ? replay_packet(first, &extended.context)
                                    : replay_occluded_packet(first, &extended.context);
                    ++i;
                    continue;
                }
                unsigned m = 0;
                for (; i < m_calls.size() && m < stream; ++i) {
                    const RecordedCall& call = m_calls[i];
                    if (call.kind != kind) continue;
                    if (kind == Kind::Intersect) {
                        hits[m] = fresh_hit(m_rays[call.index]);
                    } else {
                        shadows[m] = m_rays[call.index];
                    }
                    ++m;
                }
                if (kind == Kind::Intersect) {
                    real.intersect1m(first.scene, &extended.context, hits.data(), m,
                                     sizeof(RTCRayHit));
                    checksum += hits[0].hit.geomID;
                } else {
                    real.occluded1m(first.scene, &extended.context, shadows.data(), m,
                                    sizeof(RTCRay));
                    checksum += shadows[0].tfar < 0.0f ? 1u : 0u;
                }
            }
        }
        const auto stop = std::chrono::steady_clock::now();
        m_checksum += checksum;
        return std::chrono::duration<double>(stop - start).count();
    }

    /// Frees the recording: it has been replayed.
    void clear() {
        std::vector<RecordedCall>().swap(m_calls);
        std::vector<RTCRay>().swap(m_rays);
        std::vector<RecordedPacket>().swap(m_packets);
        std::vector<RecordedOccludedPacket>().swap(m_occluded_packets);
    }

  private:
    /// One recorded rtcIntersect8 packet traced again (fresh hits); returns a hit for the checksum.
    unsigned replay_packet(const RecordedCall& call, RTCIntersectContext* context) const {
        RecordedPacket packet = m_packets[call.index];
        for (int lane = 0; lane < 8; ++lane) {
            packet.rays.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
            packet.rays.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
        }
        embree().intersect8(packet.valid.data(), call.scene, context, &packet.rays);
        return packet.rays.hit.geomID[0];
    }

    /// One recorded rtcOccluded8 packet traced again; returns an occlusion for the checksum.
    unsigned replay_occluded_packet(const RecordedCall& call, RTCIntersectContext* context) const {
        RecordedOccludedPacket packet = m_occluded_packets[call.index];
        embree().occluded8(packet.valid.data(), call.scene, context, &packet.rays);
        return packet.rays.tfar[0] < 0.0f ? 1u : 0u;
    }

    int m_thread;
    std::size_t m_skip;
    std::size_t m_skipped = 0;
    std::size_t m_limit;
    std::atomic<std::size_t> m_ray_count{0};
    unsigned m_checksum = 0;
    std::vector<RecordedCall> m_calls;
    std::vector<RTCRay> m_rays;
    std::vector<RecordedPacket> m_packets;
    std::vector<RecordedOccludedPacket> m_occluded_packets;
};

// Recordings outlive their threads (a renderer may end its worker threads before it releases the
// scene), so they are owned here and never freed before exit.
std::mutex g_recordings_mutex;
std::vector<std::unique_ptr<Recording>> g_recordings;

std::mutex g_results_mutex;
std::vector<ReplayResult> g_results;
bool g_replayed = false;

struct ThreadState {
    ThreadCounts* counts;
    Recording* recording;
    explicit ThreadState(int thread) : counts(&g_counts[thread]) {
        auto owned = std::make_unique<Recording>(thread);
        recording = owned.get();
        std::lock_guard lock(g_recordings_mutex);
        g_recordings.push_back(std::move(owned));
    }
};

ThreadState& thread_state() {
    thread_local ThreadState state(std::min(g_thread_count.fetch_add(1), kMaxThreads - 1));
    return state;
}

/// Replays every recording of `scene`, one thread each, all at once, MIST_RAY_SHIM_REPEAT times
/// (each round starts together); keeps each thread's fastest round.
void replay_recordings_of(RTCScene scene) {
    std::vector<Recording*> recordings;
    {
        std::lock_guard lock(g_recordings_mutex);
        // Only full recordings: a thread that traced a few rays would replay them in no time and
        // add a meaningless rate to the sum.
        for (const auto& recording : g_recordings)
            if (recording->traced(scene) && recording->full())
                recordings.push_back(recording.get());
    }
    if (recordings.empty()) return;
    const std::size_t repeats = std::max<std::size_t>(1, env_size("MIST_RAY_SHIM_REPEAT", 3));
    const std::size_t stream = env_size("MIST_RAY_SHIM_STREAM", 0);
    std::barrier round(static_cast<std::ptrdiff_t>(recordings.size()));
    std::vector<ReplayResult> results(recordings.size());
    std::vector<std::thread> threads;
    for (std::size_t i = 0; i < recordings.size(); ++i) {
        threads.emplace_back([&, i] {
            ReplayResult result = recordings[i]->summary();
            for (std::size_t r = 0; r < repeats; ++r) {
                round.arrive_and_wait();
                const double seconds = recordings[i]->replay_once();
                if (r == 0 || seconds < result.best_seconds) result.best_seconds = seconds;
            }
            for (std::size_t r = 0; stream > 1 && r < repeats; ++r) {
                round.arrive_and_wait();
                const double seconds = recordings[i]->replay_streams_once(stream);
                if (r == 0 || seconds < result.best_stream_seconds)
                    result.best_stream_seconds = seconds;
            }
            results[i] = result;
        });
    }
    for (std::thread& thread : threads) thread.join();
    for (Recording* recording : recordings) recording->clear();
    std::lock_guard lock(g_results_mutex);
    g_results.insert(g_results.end(), results.begin(), results.end());
    g_replayed = true;
}

std::string report_json() {
    ReplayResult total;  // the counts of every thread (no replay figures)
    const int threads = std::min(g_thread_count.load(), kMaxThreads);
    for (int t = 0; t < threads; ++t) {
        total.intersect += g_counts[t].intersect.load(std::memory_order_relaxed);
        total.occluded += g_counts[t].occluded.load(std::memory_order_relaxed);
        total.packets += g_counts[t].packets.load(std::memory_order_relaxed);
        total.packet_lanes += g_counts[t].packet_lanes.load(std::memory_order_relaxed);
        total.occluded_packets += g_counts[t].occluded_packets.load(std::memory_order_relaxed);
        total.occluded_packet_lanes +=
            g_counts[t].occluded_packet_lanes.load(std::memory_order_relaxed);
    }
    auto counts = [](const ReplayResult& r) {
        char buffer[384];
        std::snprintf(buffer, sizeof buffer,
                      "\"intersect\": %llu, \"occluded\": %llu, \"packets\": %llu, "
                      "\"packet_lanes\": %llu, \"occluded_packets\": %llu, "
                      "\"occluded_packet_lanes\": %llu, \"rays\": %llu",
                      static_cast<unsigned long long>(r.intersect),
                      static_cast<unsigned long long>(r.occluded),
                      static_cast<unsigned long long>(r.packets),
                      static_cast<unsigned long long>(r.packet_lanes),
                      static_cast<unsigned long long>(r.occluded_packets),
                      static_cast<unsigned long long>(r.occluded_packet_lanes),
                      static_cast<unsigned long long>(r.rays()));
        return std::string(buffer);
    };
    std::string json =
        "{\"threads\": " + std::to_string(threads) + ", " + counts(total) + ", \"replay\": [";
    std::lock_guard lock(g_results_mutex);
    for (std::size_t i = 0; i < g_results.size(); ++i) {
        const ReplayResult& r = g_results[i];
        const double rays = static_cast<double>(r.rays());
        char buffer[256];
        std::snprintf(buffer, sizeof buffer,
                      ", \"seconds\": %.6f, \"mrays_per_second\": %.4f, "
                      "\"stream_seconds\": %.6f, \"stream_mrays_per_second\": %.4f}",
                      r.best_seconds, r.best_seconds > 0.0 ? rays / r.best_seconds * 1e-6 : 0.0,
                      r.best_stream_seconds,
                      r.best_stream_seconds > 0.0 ? rays / r.best_stream_seconds * 1e-6 : 0.0);
        json += std::string(i == 0 ? "" : ", ") + "{\"thread\": " + std::to_string(r.thread) +
                ", " + counts(r) + buffer;
    }
    json += "]}\n";
    return json;
}

/// Writes the report when the process exits normally.
struct ExitReport {
    ~ExitReport() {
        const std::string json = report_json();
        const char* path = std::getenv("MIST_RAY_SHIM_OUT");
        FILE* out = path != nullptr ? std::fopen(path, "w") : stderr;
        if (out == nullptr) {
            std::fprintf(stderr, "ray_shim: cannot write %s\n", path);
            return;
        }
        std::fputs(json.c_str(), out);
        if (out != stderr) std::fclose(out);
    }
} g_exit_report;

int valid_lanes(const int* valid) {
    int lanes = 0;
    for (int lane = 0; lane < 8; ++lane) lanes += valid[lane] != 0 ? 1 : 0;
    return lanes;
}

}  // namespace

extern "C" {

RTC_API void rtcIntersect1(RTCScene scene, RTCIntersectContext* context, RTCRayHit* rayhit) {
    ThreadState& state = thread_state();
    bump(state.counts->intersect);
    if (state.recording->wants(1)) {
        const RTCRay ray = rayhit->ray;
        embree().intersect1(scene, context, rayhit);
        state.recording->add_ray(Kind::Intersect, scene, context, ray);
        return;
    }
    embree().intersect1(scene, context, rayhit);
}

RTC_API void rtcOccluded1(RTCScene scene, RTCIntersectContext* context, RTCRay* ray) {
    ThreadState& state = thread_state();
    bump(state.counts->occluded);
    if (state.recording->wants(1)) {
        const RTCRay copy = *ray;
        embree().occluded1(scene, context, ray);
        state.recording->add_ray(Kind::Occluded, scene, context, copy);
        return;
    }
    embree().occluded1(scene, context, ray);
}

RTC_API void rtcIntersect8(const int* valid, RTCScene scene, RTCIntersectContext* context,
                           RTCRayHit8* rayhit) {
    ThreadState& state = thread_state();
    const int lanes = valid_lanes(valid);
    bump(state.counts->packets);
    bump(state.counts->packet_lanes, static_cast<std::uint64_t>(lanes));
    if (state.recording->wants(static_cast<std::size_t>(lanes))) {
        const RTCRayHit8 copy = *rayhit;
        embree().intersect8(valid, scene, context, rayhit);
        state.recording->add_packet(valid, scene, context, copy, lanes);
        return;
    }
    embree().intersect8(valid, scene, context, rayhit);
}

RTC_API void rtcOccluded8(const int* valid, RTCScene scene, RTCIntersectContext* context,
                          RTCRay8* ray) {
    ThreadState& state = thread_state();
    const int lanes = valid_lanes(valid);
    bump(state.counts->occluded_packets);
    bump(state.counts->occluded_packet_lanes, static_cast<std::uint64_t>(lanes));
    if (state.recording->wants(static_cast<std::size_t>(lanes))) {
        const RTCRay8 copy = *ray;
        embree().occluded8(valid, scene, context, ray);
        state.recording->add_occluded_packet(valid, scene, context, copy, lanes);
        return;
    }
    embree().occluded8(valid, scene, context, ray);
}

/// The renderer is done with the scene: replay what was recorded on it while it still exists.
RTC_API void rtcReleaseScene(RTCScene scene) {
    if (env_size("MIST_RAY_SHIM_RECORD", 0) > 0 && !g_replayed) replay_recordings_of(scene);
    embree().release_scene(scene);
}

}  // extern "C"
