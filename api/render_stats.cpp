#include "api/render_stats.h"

#include <algorithm>

namespace mist {

nlohmann::json render_stats_json(const RenderResult& r, const Film& film) {
    const double secs = std::max(r.seconds, 1e-9);
    const InvalidSampleRecord& first = r.stats.first_invalid;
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
    };
}

}  // namespace mist
