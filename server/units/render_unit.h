#pragma once
// Renders one work unit of a render job: the unit's rectangle over its sample range, into a
// film covering that rectangle only, and the statistics the job's totals are summed from.
#include <functional>
#include <nlohmann/json.hpp>

#include "renderer/film/film.h"
#include "renderer/progressive.h"
#include "server/units/work_units.h"

namespace mist::server {

struct RenderedUnit {
    Film film;
    RenderResult result;
    bool complete = false;  ///< every sample of the range (or adaptive sampling converged)
};

/// `seconds_limit` > 0 stops the unit early (the job's time limit): complete is then false.
/// `on_pass`, when given, is called after each pass with the unit's samples so far.
RenderedUnit render_unit(const Scene& scene, const RenderSettings& settings, const WorkUnit& unit,
                         double seconds_limit, RenderControl* control,
                         const std::function<void(uint64_t samples)>& on_pass = {});

/// The statistics of a unit as its commit carries them, and their sum in unit order.
nlohmann::json unit_stats_json(const RenderResult& result);
void add_unit_stats(const nlohmann::json& unit_stats, RenderResult& total, int image_width);

}  // namespace mist::server
