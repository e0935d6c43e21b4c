#pragma once
// The statistics of a finished render as JSON, the same for `mist render --stats` and the
// server's job resource: spp, seconds, rays, samples, rates, variance summaries and invalid
// sample counts (with the first dropped sample, to re-render it alone), and which path-tracer
// kernel ran (with the reason where kernel=wavefront fell back to the specialised one).
#include <nlohmann/json.hpp>

#include "renderer/film/film.h"
#include "renderer/progressive.h"
#include "renderer/render_settings.h"
#include "renderer/scene/scene.h"

namespace mist {

nlohmann::json render_stats_json(const RenderResult& result, const Film& film, const Scene& scene,
                                 const RenderSettings& settings);

}  // namespace mist
