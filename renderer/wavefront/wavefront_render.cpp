#include "renderer/wavefront/wavefront_render.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <mutex>
#include <vector>

#include "renderer/util/fp_env.h"
#include "renderer/wavefront/wavefront_scene.h"

namespace mist {
namespace {

namespace wf = mist_wavefront;

#ifdef MIST_HAS_WAVEFRONT_KERNEL
/// A tile's kernel results as the tile loop's PassStats.
PassStats pass_stats(const wf::TileResult& r, int width) {
    PassStats out;
    out.samples = r.samples;
    out.rays = r.rays;
    out.invalid.nan = r.nan, out.invalid.inf = r.inf, out.invalid.negative = r.negative;
    if (r.first_invalid_pixel >= 0)
        out.first_invalid = {int(r.first_invalid_pixel % width), int(r.first_invalid_pixel / width),
                             r.first_invalid_sample};
    return out;
}

/// Every ray of a tile, up to 2 per bounce plus the camera ray per sample, or the first 2^18
/// of them where roulette allows very long paths.
size_t record_capacity(const wf::KernelScene& k, const wf::TileRequest& t) {
    const size_t per_sample = size_t(2 * std::max(k.max_bounces, 0) + 1);
    return std::min<size_t>(size_t(t.x1 - t.x0) * size_t(t.y1 - t.y0) * t.sample_count * per_sample,
                            size_t(1) << 18);
}
#endif

}  // namespace

bool wavefront_available() {
#ifdef MIST_HAS_WAVEFRONT_KERNEL
    static const bool cpu = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    return cpu;
#else
    return false;
#endif
}

std::string wavefront_fallback_reason(const Scene& scene, const RenderSettings& settings) {
#ifdef MIST_HAS_WAVEFRONT_KERNEL
    if (!wavefront_available()) return "this CPU has no AVX2 and FMA";
    return wavefront_unsupported(scene, settings);
#else
    (void)scene, (void)settings;
    return "this build has no wavefront kernel (it needs an x86-64 compiler with AVX2 and FMA)";
#endif
}

PassStats render_pass_wavefront(const Scene& scene, const RenderSettings& settings, Film& film,
                                uint32_t first_sample, uint32_t sample_count,
                                RenderControl* control, const uint8_t* active, PassRayLogs* logs,
                                const WavefrontOptions& options) {
    PassStats total;
    total.wavefront = true;
#ifdef MIST_HAS_WAVEFRONT_KERNEL
    WavefrontScene tables(scene, settings);
    tables.kernel().single_rays = options.single_rays;
    const wf::KernelScene& k = tables.kernel();
    const int tiles_x = (film.width() + kTileSize - 1) / kTileSize;
    const int tiles_y = (film.height() + kTileSize - 1) / kTileSize;
    const int stride = logs ? std::max(logs->tile_stride, 1) : 1;
    if (logs) logs->tiles.assign(size_t((tiles_x * tiles_y + stride - 1) / stride), RayLog{});
    std::mutex total_mutex;
    tbb::parallel_for(
        tbb::blocked_range<int>(0, tiles_x * tiles_y, 1), [&](const tbb::blocked_range<int>& r) {
            FtzDazScope ftz;
            PassStats local;
            wf::PixelAccumulator tile_film[kTileSize * kTileSize];
            std::vector<RTCRay> buffer;
            std::vector<uint8_t> kinds;
            for (int t = r.begin(); t != r.end(); ++t) {
                if (control && control->cancel.load(std::memory_order_relaxed)) {
                    local.canceled = true;
                    break;
                }
                if (logs && t % stride != 0) continue;  // recording: only the logged tiles
                wf::TileRequest req;
                req.x0 = (t % tiles_x) * kTileSize, req.y0 = (t / tiles_x) * kTileSize;
                req.x1 = std::min(req.x0 + kTileSize, film.width());
                req.y1 = std::min(req.y0 + kTileSize, film.height());
                req.first_sample = first_sample, req.sample_count = sample_count;
                req.active = active;
                wf::RayRecord record;
                if (logs) {
                    const size_t cap = record_capacity(k, req);
                    buffer.resize(cap), kinds.resize(cap);
                    record = {buffer.data(), kinds.data(), cap, 0};
                }
                std::fill(std::begin(tile_film), std::end(tile_film), wf::PixelAccumulator{});
                const wf::TileResult res =
                    wf::render_tile(k, req, tile_film, logs ? &record : nullptr);
                local.add(pass_stats(res, film.width()), film.width());
                const int tile_w = req.x1 - req.x0;
                for (int y = req.y0; y < req.y1; ++y)
                    for (int x = req.x0; x < req.x1; ++x) {
                        const wf::PixelAccumulator& a =
                            tile_film[(y - req.y0) * tile_w + (x - req.x0)];
                        PixelStats p;
                        p.count = a.count;
                        p.mean = {a.mean[0], a.mean[1], a.mean[2]};
                        p.m2 = {a.m2[0], a.m2[1], a.m2[2]};
                        film.pixel(x, y).merge(p);
                    }
                if (logs) {
                    RayLog& log = logs->tiles[size_t(t / stride)];
                    for (size_t i = 0; i < record.size; ++i)
                        log.add(buffer[i],
                                kinds[i] == wf::kRecordedShadow   ? LoggedRayKind::Occlusion
                                : kinds[i] == wf::kRecordedCamera ? LoggedRayKind::ClosestCoherent
                                                                  : LoggedRayKind::Closest);
                }
                if (control) control->tiles_done.fetch_add(1, std::memory_order_relaxed);
            }
            std::lock_guard lock(total_mutex);  // once per task, not per sample
            total.add(local, film.width());
        });
#else
    (void)scene, (void)settings, (void)film, (void)first_sample, (void)sample_count, (void)control,
        (void)active, (void)logs, (void)options;
#endif
    return total;
}

}  // namespace mist
