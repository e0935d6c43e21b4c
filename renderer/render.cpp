#include "renderer/render.h"

#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>

#include "renderer/integrators/analytic_direct.h"
#include "renderer/integrators/direct.h"
#include "renderer/integrators/path_tracer.h"
#include "renderer/integrators/raytracer.h"
#include "renderer/tile_loop.h"
#include "renderer/wavefront/wavefront_render.h"

namespace mist {
namespace {

/// Adds a sample to `stats` unless it is not a finite, non-negative radiance, which is counted
/// by kind and dropped (never written to an image).
inline bool classify_sample(Rgb x, InvalidSampleCounts& invalid) {
    bool nan = false, inf = false, negative = false;
    for (int c = 0; c < 3; ++c) {
        nan |= std::isnan(x[c]);
        inf |= std::isinf(x[c]);
        negative |= x[c] < 0;
    }
    if (nan) return ++invalid.nan, false;
    if (inf) return ++invalid.inf, false;
    if (negative) return ++invalid.negative, false;
    return true;
}

template <RadianceSample (*Li)(const IntegratorContext&, const CameraHit&, Sampler&)>
PassStats render_tile(const Scene& scene, const RenderSettings& settings, Film& film, int x0,
                      int y0, uint32_t first_sample, uint32_t sample_count, const uint8_t* active,
                      RayLog* log) {
    constexpr int kPacket = Scene::kPacketSize;
    PassStats stats;
    TraceCounters counters;
    counters.log = log;
    const IntegratorContext ctx{scene, settings, counters};
    const PixelRect window = film.window();
    const int x1 = std::min(x0 + kTileSize, window.x1), y1 = std::min(y0 + kTileSize, window.y1);
    const int image_width = scene.camera.width;
    const bool aovs = film.has_technique_aovs();
    for (int y = y0; y < y1; ++y) {
        for (int x = x0; x < x1; ++x) {
            // The random numbers follow the image pixel; the active mask, the film's window.
            const uint64_t pixel_index = uint64_t(y) * uint64_t(image_width) + uint64_t(x);
            if (active &&
                !active[size_t(y - window.y0) * size_t(window.width()) + size_t(x - window.x0)])
                continue;
            PixelStats pass_pixel, pass_nee, pass_bsdf;
            const uint32_t end = first_sample + sample_count;
            // The pixel's camera rays, up to one packet at a time, traced together; each
            // sample's path then goes on alone with the sampler that made its camera ray.
            for (uint32_t s0 = first_sample; s0 < end; s0 += kPacket) {
                const int n = int(std::min<uint32_t>(kPacket, end - s0));
                std::optional<Sampler> samplers[kPacket];
                Ray rays[kPacket];
                SurfaceHit hits[kPacket];
                bool found[kPacket];
                for (int k = 0; k < n; ++k) {
                    const uint32_t s = s0 + uint32_t(k);
                    Sampler& sampler =
                        samplers[k].emplace(settings.sampler, settings.seed, pixel_index, s);
                    const Vec2f offset = sampler.pixel_offset(settings.sampler, s);
                    rays[k] = scene.camera.generate_ray(float(x) + offset.x, float(y) + offset.y);
                }
                scene.intersect_packet(rays, n, hits, found, counters);
                for (int k = 0; k < n; ++k) {
                    const RadianceSample r = Li(ctx, {rays[k], found[k], hits[k]}, *samplers[k]);
                    ++stats.samples;
                    if (!classify_sample(r.L, stats.invalid)) {
                        const InvalidSampleRecord rec{x, y, s0 + uint32_t(k)};
                        if (rec.before(stats.first_invalid, image_width)) stats.first_invalid = rec;
                        continue;
                    }
                    pass_pixel.add(r.L);
                    if (aovs) {
                        pass_nee.add(r.nee);
                        pass_bsdf.add(r.bsdf);
                    }
                }
            }
            film.pixel(x, y).merge(pass_pixel);
            if (aovs) {
                film.nee(x, y).merge(pass_nee);
                film.bsdf(x, y).merge(pass_bsdf);
            }
        }
    }
    stats.rays = counters.rays;
    return stats;
}

template <RadianceSample (*Li)(const IntegratorContext&, const CameraHit&, Sampler&)>
PassStats render_tiles(const Scene& scene, const RenderSettings& settings, Film& film,
                       uint32_t first_sample, uint32_t sample_count, RenderControl* control,
                       const uint8_t* active, PassRayLogs* logs) {
    return for_each_tile(film.window(), scene.camera.width, control, logs,
                         [&](int x0, int y0, RayLog* log) {
                             return render_tile<Li>(scene, settings, film, x0, y0, first_sample,
                                                    sample_count, active, log);
                         });
}

// The specialised path kernels: one instantiation per combination of the features that change
// the loop (scene analysis in scene_build.cpp, SceneFeatures). Only combinations that differ are
// instantiated: delta lights matter only without NEE (with NEE every light is sampled the same
// way), emissive ordinary surfaces only with NEE on (they decide whether the last bounce's ray
// can find anything), and the BSDF policy everywhere.
struct TileArgs {
    const Scene& scene;
    const RenderSettings& settings;
    Film& film;
    uint32_t first_sample, sample_count;
    RenderControl* control;
    const uint8_t* active;
    PassRayLogs* logs;
};

template <NeeMode kNee, bool kDelta, bool kEmissive, class Bsdf>
PassStats render_fixed(const TileArgs& a) {
    using Config = PathConfigFixed<kNee, kDelta, kEmissive, Bsdf>;
    return render_tiles<path_tracer_li_fixed<Config>>(a.scene, a.settings, a.film, a.first_sample,
                                                      a.sample_count, a.control, a.active, a.logs);
}

template <NeeMode kNee, bool kDelta, bool kEmissive>
PassStats render_fixed_bsdf(const TileArgs& a) {
    return a.scene.features.only_lambert ? render_fixed<kNee, kDelta, kEmissive, LambertBsdf>(a)
                                         : render_fixed<kNee, kDelta, kEmissive, AnyBsdf>(a);
}

PassStats render_path_specialized(const TileArgs& a) {
    const SceneFeatures& f = a.scene.features;
    switch (a.settings.nee) {
        case NeeMode::Off:
            return f.has_delta_lights ? render_fixed_bsdf<NeeMode::Off, true, true>(a)
                                      : render_fixed_bsdf<NeeMode::Off, false, true>(a);
        case NeeMode::On:
            return f.has_emissive_surfaces ? render_fixed_bsdf<NeeMode::On, true, true>(a)
                                           : render_fixed_bsdf<NeeMode::On, true, false>(a);
        case NeeMode::Mis:
            return render_fixed_bsdf<NeeMode::Mis, true, true>(a);
    }
    return {};
}

/// One pass with the kernel the settings and the scene's features choose.
PassStats run_pass(const TileArgs& a) {
    switch (a.settings.integrator) {
        case IntegratorKind::Raytracer:
            return render_tiles<raytracer_li>(a.scene, a.settings, a.film, a.first_sample,
                                              a.sample_count, a.control, a.active, a.logs);
        case IntegratorKind::AnalyticDirect:
            return render_tiles<analytic_direct_li>(a.scene, a.settings, a.film, a.first_sample,
                                                    a.sample_count, a.control, a.active, a.logs);
        case IntegratorKind::Direct:
            return render_tiles<direct_li>(a.scene, a.settings, a.film, a.first_sample,
                                           a.sample_count, a.control, a.active, a.logs);
        case IntegratorKind::PathTracer:
            switch (a.settings.kernel) {
                case KernelChoice::Auto:
                case KernelChoice::Wavefront:
                    if (wavefront_fallback_reason(a.scene, a.settings).empty())
                        return render_pass_wavefront(a.scene, a.settings, a.film, a.first_sample,
                                                     a.sample_count, a.control, a.active, a.logs);
                    return render_path_specialized(a);
                case KernelChoice::Specialized:
                    return render_path_specialized(a);
                case KernelChoice::General:
                    return render_tiles<path_tracer_li>(a.scene, a.settings, a.film, a.first_sample,
                                                        a.sample_count, a.control, a.active,
                                                        a.logs);
            }
            break;
    }
    return {};
}

}  // namespace

PassStats render_pass(const Scene& scene, const RenderSettings& settings, Film& film,
                      uint32_t first_sample, uint32_t sample_count, RenderControl* control,
                      const std::vector<uint8_t>* active_pixels) {
    const PixelRect image{0, 0, scene.camera.width, scene.camera.height};
    if (!image.contains(film.window()) || film.window().empty())
        throw std::invalid_argument("render_pass: the film's window does not lie inside the " +
                                    std::to_string(image.x1) + " x " + std::to_string(image.y1) +
                                    " image");
    if (active_pixels && active_pixels->size() != film.window().pixel_count())
        throw std::invalid_argument("render_pass: " + std::to_string(active_pixels->size()) +
                                    " active flags for a window of " +
                                    std::to_string(film.window().pixel_count()) + " pixels");
    const uint8_t* active = active_pixels ? active_pixels->data() : nullptr;
    return run_pass({scene, settings, film, first_sample, sample_count, control, active, nullptr});
}

PassStats record_pass_rays(const Scene& scene, const RenderSettings& settings,
                           uint32_t first_sample, uint32_t sample_count, PassRayLogs& logs) {
    Film scratch(scene.camera.width, scene.camera.height, false);
    return run_pass(
        {scene, settings, scratch, first_sample, sample_count, nullptr, nullptr, &logs});
}

}  // namespace mist
