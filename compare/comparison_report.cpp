// report.json: the numbers of a comparison, with the file names write_comparison_outputs uses.
#include <cmath>

#include "compare/comparison.h"

namespace mist {
namespace {

using nlohmann::json;

// JSON has no infinities or NaNs; such a number is written as null.
json number(double v) {
    return std::isfinite(v) ? json(v) : json(nullptr);
}

json images_json(const std::string& stem, bool error_map) {
    json j = {{"exr", stem + ".exr"}, {"png", stem + ".png"}};
    if (error_map) j["error"] = stem + "_error.png";
    return j;
}

}  // namespace

std::string strategy_file_stem(const std::string& name) {
    std::string s = name.empty() ? "strategy" : name;
    for (char& c : s) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                        (c >= '0' && c <= '9') || c == '-' || c == '_';
        if (!ok) c = '_';
    }
    // "reference" and the fixed outputs are taken.
    if (s == "reference" || s == "grid" || s == "report" || s == "convergence") s += "_strategy";
    return s;
}

json comparison_report_json(const ComparisonResult& r) {
    json out;
    out["error_estimate"] = r.error_estimate();
    out["relmse_eps"] = kRelMseEps;
    out["consistency_alpha"] = kConsistencyAlpha;
    out["bias_alpha"] = kBiasAlpha;
    out["consistency_block"] = kConsistencyBlock;
    out["consistency_min_effective_samples"] = kMinEffectiveSamples;
    out["width"] = r.width;
    out["height"] = r.height;
    out["threads"] = r.threads;
    out["canceled"] = r.canceled;
    out["budget"] =
        r.budget.spp > 0 ? json{{"spp", r.budget.spp}} : json{{"seconds", r.budget.seconds}};

    json ref = json::object();
    switch (r.reference.kind) {
        case ReferenceSpec::Kind::None:
            ref["source"] = "none";
            break;
        case ReferenceSpec::Kind::Render:
            ref["source"] = "rendered";
            ref["strategy"] = r.reference.strategy;
            ref["spp"] = r.reference.spp;
            ref["seconds"] = r.reference.seconds;
            ref["settings"] = settings_to_json(r.reference.settings);
            break;
        case ReferenceSpec::Kind::File:
            ref["source"] = "file";
            ref["file"] = r.reference.file;
            break;
    }
    if (r.reference.present()) ref["images"] = images_json("reference", false);
    out["reference"] = ref;

    json list = json::array();
    for (const StrategyResult& s : r.strategies) {
        json j;
        const std::string stem = strategy_file_stem(s.strategy.name);
        j["name"] = s.strategy.name;
        j["settings"] = settings_to_json(s.settings);
        j["spp"] = s.render.spp_done;
        j["seconds"] = s.render.seconds;
        j["rays"] = s.render.stats.rays;
        j["rays_per_second"] =
            number(double(s.render.stats.rays) / std::max(s.render.seconds, 1e-9));
        j["error_estimate"] = r.error_estimate();
        j["mse"] = number(s.metrics.mse);
        j["relmse"] = number(s.metrics.relmse);
        j["smape"] = s.metrics.smape ? number(*s.metrics.smape) : json(nullptr);
        j["mean_variance"] = number(s.metrics.mean_variance);
        j["efficiency"] = number(s.efficiency);
        j["efficiency_ratio"] = number(s.efficiency_ratio);
        if (s.consistency) {
            j["consistency"] = s.consistency->share();
            j["consistency_tested"] = s.consistency->tested;
            j["consistency_untested"] = s.consistency->untested;
            j["consistency_image_tested"] = s.consistency->image_tested;
            j["consistency_image_z"] = number(s.consistency->image_z);
            j["consistency_image_z_critical"] = s.consistency->image_z_crit;
            j["consistency_blocks"] = s.consistency->blocks;
            j["consistency_blocks_inconclusive"] = s.consistency->blocks_inconclusive;
            j["consistency_block_z"] = number(s.consistency->block_z);
            j["consistency_block_z_critical"] = s.consistency->block_z_crit;
            j["biased"] = s.consistency->biased();
            j["consistency_verdict"] = s.consistency->verdict();
        } else {
            j["consistency"] = nullptr;
            j["biased"] = nullptr;
        }
        json conv = json::array();
        for (const Checkpoint& c : s.convergence)
            conv.push_back({{"spp", c.spp},
                            {"seconds", c.seconds},
                            {"mse", number(c.mse)},
                            {"relmse", number(c.relmse)}});
        j["convergence"] = conv;
        j["images"] = images_json(stem, true);
        list.push_back(j);
    }
    out["strategies"] = list;
    out["files"] = {
        {"grid", "grid.png"}, {"convergence", "convergence.svg"}, {"html", "report.html"}};
    return out;
}

}  // namespace mist
