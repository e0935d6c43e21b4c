#include "formats/render_stats.h"

#include <algorithm>
#include <string>

#include "renderer/wavefront/wavefront_render.h"

namespace mist {

nlohmann::json render_stats_json(const RenderResult& r, const Film& film, const Scene& scene,
                                 const RenderSettings& settings) {
    const double secs = std::max(r.seconds, 1e-9);
    const InvalidSampleRecord& first = r.stats.first_invalid;
    // The path tracer's kernel (null for the other integrators), decided per render by the
    // settings, the scene and the CPU, so it is reported even for a render canceled at once.
    nlohmann::json kernel = nullptr, fallback = nullptr;
    if (settings.integrator == IntegratorKind::PathTracer) {
        kernel = settings.kernel == KernelChoice::General ? "general" : "specialized";
        if (settings.kernel == KernelChoice::Auto || settings.kernel == KernelChoice::Wavefront) {
            const std::string why = wavefront_fallback_reason(scene, settings);
            if (why.empty())
                kernel = "wavefront";
            else
                fallback = why;
        }
    }
    return {
        {"spp", r.spp_done},
        {"seconds", r.seconds},
        {"rays", r.stats.rays},
        {"samples", r.stats.samples},
        {"samples_per_second", double(r.stats.samples) / secs},
        {"rays_per_second", double(r.stats.rays) / secs},
        {"mean_variance", film.mean_variance()},
        {"mean_relative_variance", film.mean_relative_variance()},
        {"invalid_samples",
         {{"nan", r.stats.invalid.nan},
          {"inf", r.stats.invalid.inf},
          {"negative", r.stats.invalid.negative}}},
        {"first_invalid_sample",
         first.empty() ? nlohmann::json(nullptr)
                       : nlohmann::json{{"x", first.x}, {"y", first.y}, {"sample", first.sample}}},
        {"width", film.width()},
        {"height", film.height()},
        {"kernel", kernel},
        {"kernel_fallback", fallback},
    };
}

}  // namespace mist
