#include "renderer/wavefront/wavefront_render.h"

#include <algorithm>
#include <vector>

#include "renderer/tile_loop.h"
#include "renderer/wavefront/wavefront_scene.h"

namespace mist {
namespace {

namespace wf = mist_wavefront;

#ifdef MIST_HAS_WAVEFRONT_KERNEL
/// A tile's kernel results as the tile loop's PassStats (`width`: the image's, by which the
/// kernel numbers pixels).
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

/// A pixel's sums as mist's mean and M2 (M2 = sum of squares - sum * mean, in double: its
/// rounding error is about 1e-16 of the sum of squares).
PixelStats pixel_stats(const wf::PixelAccumulator& a) {
    PixelStats p;
    p.count = a.count;
    if (a.count == 0) return p;
    for (int c = 0; c < 3; ++c) {
        const double mean = a.sum[c] / double(a.count);
        p.mean[c] = float(mean);
        p.m2[c] = float(std::max(0.0, a.sum_sq[c] - a.sum[c] * mean));
    }
    return p;
}

/// Every ray of a tile, up to 2 per bounce plus the camera ray per sample, or the first 2^18
/// of them where roulette allows very long paths.
size_t record_capacity(const wf::KernelScene& k, const wf::TileRequest& t) {
    // Per bounce its ray and light_samples shadow rays, and the camera ray.
    const size_t per_sample = size_t((k.light_samples + 1) * std::max(k.max_bounces, 0) + 1);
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
#ifdef MIST_HAS_WAVEFRONT_KERNEL
    WavefrontScene tables(scene, settings);
    tables.kernel().single_rays = options.single_rays;
    const wf::KernelScene& k = tables.kernel();
    const bool aovs = film.has_technique_aovs();
    const PixelRect window = film.window();
    total = for_each_tile(window, k.width, control, logs, [&](int x0, int y0, RayLog* log) {
        wf::TileRequest req;
        req.x0 = x0, req.y0 = y0;
        req.x1 = std::min(x0 + kTileSize, window.x1);
        req.y1 = std::min(y0 + kTileSize, window.y1);
        req.first_sample = first_sample, req.sample_count = sample_count;
        req.active = active;
        req.active_x0 = window.x0, req.active_y0 = window.y0;
        req.active_width = window.width();
        // The rays of a recorded tile (mist bench's replay only: no buffer otherwise).
        std::vector<RTCRay> buffer;
        std::vector<uint8_t> kinds;
        wf::RayRecord record;
        if (log) {
            const size_t cap = record_capacity(k, req);
            buffer.resize(cap), kinds.resize(cap);
            record = {buffer.data(), kinds.data(), cap, 0};
        }
        wf::PixelAccumulator tile_film[kTileSize * kTileSize] = {};
        // The technique AOVs' tiles, where the film keeps them (heap: rarely asked for).
        std::vector<wf::PixelAccumulator> tile_nee, tile_bsdf;
        wf::TileFilms films{tile_film, nullptr, nullptr};
        if (aovs) {
            tile_nee.assign(kTileSize * kTileSize, {}), tile_bsdf.assign(tile_nee.size(), {});
            films.nee = tile_nee.data(), films.bsdf = tile_bsdf.data();
        }
        const wf::TileResult res = wf::render_tile(k, req, films, log ? &record : nullptr);
        const int tile_w = req.x1 - req.x0;
        for (int y = req.y0; y < req.y1; ++y)
            for (int x = req.x0; x < req.x1; ++x) {
                const size_t i = size_t((y - req.y0) * tile_w + (x - req.x0));
                film.pixel(x, y).merge(pixel_stats(tile_film[i]));
                if (aovs) {
                    film.nee(x, y).merge(pixel_stats(tile_nee[i]));
                    film.bsdf(x, y).merge(pixel_stats(tile_bsdf[i]));
                }
            }
        for (size_t i = 0; log && i < record.size; ++i)
            log->add(buffer[i], kinds[i] == wf::kRecordedShadow   ? LoggedRayKind::Occlusion
                                : kinds[i] == wf::kRecordedCamera ? LoggedRayKind::ClosestCoherent
                                                                  : LoggedRayKind::Closest);
        return pass_stats(res, k.width);
    });
#else
    (void)scene, (void)settings, (void)film, (void)first_sample, (void)sample_count, (void)control,
        (void)active, (void)logs, (void)options;
#endif
    total.wavefront = true;
    return total;
}

bool wavefront_sample_numbers(const Scene& scene, const RenderSettings& settings, uint32_t pixel,
                              const uint32_t sample[8], uint32_t dim, bool pair, float x[8],
                              float y[8]) {
#ifdef MIST_HAS_WAVEFRONT_KERNEL
    if (!wavefront_available()) return false;
    const WavefrontScene tables(scene, settings);
    wf::sample_numbers(tables.kernel(), pixel, sample, dim, pair, x, y);
    return true;
#else
    (void)scene, (void)settings, (void)pixel, (void)sample, (void)dim, (void)pair, (void)x, (void)y;
    return false;
#endif
}

bool wavefront_quad_solid_angle(const Scene& scene, const RenderSettings& settings,
                                const int32_t light[8], const Vec3f p[8], Vec2f u[8],
                                float solid_angle[8]) {
#ifdef MIST_HAS_WAVEFRONT_KERNEL
    if (!wavefront_available()) return false;
    const WavefrontScene tables(scene, settings);
    float px[8], py[8], pz[8], u1[8], u2[8];
    for (int l = 0; l < 8; ++l) px[l] = p[l].x, py[l] = p[l].y, pz[l] = p[l].z;
    for (int l = 0; l < 8; ++l) u1[l] = u[l].x, u2[l] = u[l].y;
    wf::quad_solid_angle_lanes(tables.kernel(), light, px, py, pz, u1, u2, solid_angle);
    for (int l = 0; l < 8; ++l) u[l] = {u1[l], u2[l]};
    return true;
#else
    (void)scene, (void)settings, (void)light, (void)p, (void)u, (void)solid_angle;
    return false;
#endif
}

}  // namespace mist
