#pragma once
// The statistics of a finished render as JSON, the same for `mist render --stats` and the
// server's job resource: spp, seconds, rays, samples, rates, variance summaries and invalid
// sample counts (with the first dropped sample, to re-render it alone).
#include <nlohmann/json.hpp>

#include "renderer/film/film.h"
#include "renderer/progressive.h"

namespace mist {

nlohmann::json render_stats_json(const RenderResult& result, const Film& film);

}  // namespace mist
