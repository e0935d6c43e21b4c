#pragma once
// The parallel tile loop. A render is a sequence of passes; pass k adds samples
// [first_sample, first_sample + sample_count) to every pixel of the film. Each sample's random
// numbers depend only on (seed, pixel, sample index), and each pixel is rendered by one thread
// in sample order, so a fixed seed gives the same image whatever the thread count.
#include <atomic>
#include <cstdint>
#include <vector>

#include "renderer/film/film.h"
#include "renderer/render_settings.h"
#include "renderer/scene/scene.h"

namespace mist {

/// The first dropped sample in (sample index, pixel) order, so that it can be re-rendered
/// alone with the same seed (pbrt-v4's CheckCallbackScope idea).
struct InvalidSampleRecord {
    int x = -1, y = -1;
    uint32_t sample = 0;

    bool empty() const { return x < 0; }
    bool before(const InvalidSampleRecord& o, int width) const {
        if (o.empty()) return true;
        if (sample != o.sample) return sample < o.sample;
        return int64_t(y) * width + x < int64_t(o.y) * width + o.x;
    }
};

struct PassStats {
    uint64_t samples = 0;  ///< camera samples taken (valid or not)
    uint64_t rays = 0;     ///< every ray traced: camera, bounce and shadow
    InvalidSampleCounts invalid;
    InvalidSampleRecord first_invalid;
    bool canceled = false;
    bool wavefront = false;  ///< the pass ran the wavefront kernel (settings kernel=wavefront)

    /// Adds `o`; `width` orders the first-invalid records deterministically.
    void add(const PassStats& o, int width) {
        samples += o.samples, rays += o.rays, invalid += o.invalid;
        if (!o.first_invalid.empty() && o.first_invalid.before(first_invalid, width))
            first_invalid = o.first_invalid;
        canceled = canceled || o.canceled;
        wavefront = wavefront || o.wavefront;
    }
};

/// Cooperative control of a running pass: `cancel` is polled once per tile; `tiles_done`
/// counts finished tiles for progress reporting.
struct RenderControl {
    std::atomic<bool> cancel{false};
    std::atomic<uint64_t> tiles_done{0};
};

inline constexpr int kTileSize = 16;

/// Renders one pass into `film` using the calling thread's TBB arena (wrap the call in a
/// tbb::task_arena to limit threads). On cancellation the film holds a partial pass; the
/// returned stats say so.
/// The pass covers the film's window, which must lie inside the camera's image, in kTileSize
/// tiles anchored at the window's origin. A pixel's samples depend on its image coordinates,
/// never on the window: the scalar kernels give every window the full render's pixels bit
/// for bit. So does the wavefront kernel when the window's tiles are the image's (its origin a
/// multiple of kTileSize, its far edges too or the image's own), as a render farm's work units
/// are; on other tiles its lanes may finish a pixel's samples in another order, and their sums
/// may round differently.
/// `active` (the window's width * height, row-major from its origin), when given, limits the
/// pass to the pixels set to 1 (adaptive sampling); the others get no samples.
/// Throws std::invalid_argument when the window or `active` does not fit.
PassStats render_pass(const Scene& scene, const RenderSettings& settings, Film& film,
                      uint32_t first_sample, uint32_t sample_count,
                      RenderControl* control = nullptr,
                      const std::vector<uint8_t>* active = nullptr);

/// One pass of samples [first_sample, first_sample + sample_count) into a scratch film, with
/// every ray of the tiles that `logs.tile_stride` picks recorded into `logs` (ray_log.h).
PassStats record_pass_rays(const Scene& scene, const RenderSettings& settings,
                           uint32_t first_sample, uint32_t sample_count, PassRayLogs& logs);

}  // namespace mist
