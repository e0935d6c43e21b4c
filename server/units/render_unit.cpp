#include "server/units/render_unit.h"

namespace mist::server {

RenderedUnit render_unit(const Scene& scene, const RenderSettings& settings, const WorkUnit& unit,
                         double seconds_limit, RenderControl* control,
                         const std::function<void(uint64_t samples)>& on_pass) {
    RenderedUnit out;
    out.film = Film(PixelRect{unit.x0, unit.y0, unit.x1, unit.y1}, settings.technique_aovs);
    RenderBudget budget;
    budget.spp = unit.end_sample;
    budget.first_spp = unit.first_sample;
    budget.seconds = seconds_limit;
    PassCallback callback;
    if (on_pass)
        callback = [&](uint32_t, const RenderResult& so_far) { on_pass(so_far.stats.samples); };
    out.result = render_progressive(scene, settings, out.film, budget, control, callback);
    out.complete = !out.result.stats.canceled &&
                   (out.result.spp_done >= unit.end_sample || out.result.converged);
    return out;
}

nlohmann::json unit_stats_json(const RenderResult& r) {
    const InvalidSampleRecord& f = r.stats.first_invalid;
    return {
        {"samples", r.stats.samples},
        {"rays", r.stats.rays},
        {"invalid", {r.stats.invalid.nan, r.stats.invalid.inf, r.stats.invalid.negative}},
        {"first_invalid", f.empty() ? nlohmann::json(nullptr) : nlohmann::json{f.x, f.y, f.sample}},
        {"wavefront", r.stats.wavefront},
        {"spp_done", r.spp_done},
        {"active_pixels", r.active_pixels},
        {"converged", r.converged},
        {"seconds", r.seconds}};
}

void add_unit_stats(const nlohmann::json& j, RenderResult& total, int image_width) {
    PassStats s;
    s.samples = j.value("samples", uint64_t(0));
    s.rays = j.value("rays", uint64_t(0));
    const nlohmann::json inv = j.value("invalid", nlohmann::json::array({0, 0, 0}));
    s.invalid.nan = inv.at(0).get<uint64_t>();
    s.invalid.inf = inv.at(1).get<uint64_t>();
    s.invalid.negative = inv.at(2).get<uint64_t>();
    if (const auto& f = j.value("first_invalid", nlohmann::json()); f.is_array())
        s.first_invalid = {f.at(0).get<int>(), f.at(1).get<int>(), f.at(2).get<uint32_t>()};
    s.wavefront = j.value("wavefront", false);
    total.stats.add(s, image_width);
    total.active_pixels += j.value("active_pixels", size_t(0));
    total.seconds += j.value("seconds", 0.0);
}

}  // namespace mist::server
