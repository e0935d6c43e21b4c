#include "server/requests/comparison_request.h"

#include <set>

#include "formats/json_reader.h"

namespace mist {
namespace {

using nlohmann::json;

/// "/strategies": preset names or {"name", "settings"} objects, applied on top of `base` to
/// check them now rather than when the job runs.
std::vector<Strategy> parse_strategy_list(const json& list, const RenderSettings& base,
                                          const JobLimits& limits,
                                          std::vector<Diagnostic>& errors) {
    JsonReader r(errors);
    std::vector<Strategy> out;
    if (!list.is_array() || list.empty()) {
        r.error("/strategies",
                "must be a non-empty array of preset names and/or {\"name\", \"settings\"}");
        return out;
    }
    std::set<std::string> names, stems;
    for (size_t i = 0; i < list.size(); ++i) {
        const std::string where = JsonReader::child("/strategies", i);
        const json& item = list[i];
        Strategy s;
        if (item.is_string()) {
            const std::string name = item.get<std::string>();
            std::optional<Strategy> preset = strategy_preset(name);
            if (!preset) {
                std::string msg = "unknown strategy '" + name + "'";
                if (auto near = closest_name(name, strategy_preset_names())) {
                    msg += "; did you mean '" + *near + "'?";
                } else {
                    msg += " (presets:";
                    for (const std::string& n : strategy_preset_names()) msg += " " + n;
                    msg += ")";
                }
                r.error(where, msg);
                continue;
            }
            s = std::move(*preset);
        } else if (item.is_object()) {
            if (!r.check_object(item, where, {"name", "settings"}, {"name", "settings"})) continue;
            // check_object has reported a missing name or settings; const operator[] on a
            // missing key is undefined behaviour in nlohmann::json (found by fuzz_job_request).
            const auto name = r.string(item, where, "name");
            const auto settings = item.find("settings");
            if (!name || settings == item.end()) continue;
            if (name->empty() || name->size() > 64) {
                r.error(where + "/name", "must be 1 to 64 characters");
                continue;
            }
            const size_t before = errors.size();
            s.name = *name;
            s.overrides = settings_from_json(*settings, where + "/settings", errors);
            if (errors.size() > before) continue;
            RenderSettings applied = base;
            try {
                apply_settings(applied, s.overrides);
            } catch (const InputError& e) {
                for (const Diagnostic& d : e.diagnostics()) errors.push_back(d);
                continue;
            }
            if (applied.max_depth > limits.max_depth)
                r.error(where + "/settings/max_depth",
                        "exceeds this server's limit of " + std::to_string(limits.max_depth));
        } else {
            r.error(where, "must be a preset name or {\"name\", \"settings\"}, got " + item.dump());
            continue;
        }
        // Outputs are named after the strategy, so two names must not share a file stem.
        if (!names.insert(s.name).second || !stems.insert(strategy_file_stem(s.name)).second) {
            r.error(where, "strategy '" + s.name +
                               "' is listed twice (or shares its file name with another)");
            continue;
        }
        out.push_back(std::move(s));
    }
    return out;
}

void parse_budget(const json& body, const JobLimits& limits, ComparisonJobRequest& req,
                  JsonReader& r) {
    if (!body.contains("budget"))
        return r.error("/budget", "required: {\"spp\": N} or {\"seconds\": T}");
    const json& b = body["budget"];
    if (!r.check_object(b, "/budget", {"spp", "seconds"})) return;
    if (b.contains("spp") == b.contains("seconds"))
        return r.error("/budget", "give exactly one of spp or seconds");
    if (auto spp = r.integer(b, "/budget", "spp", 1, limits.max_spp))
        req.budget.spp = uint32_t(*spp);
    if (auto t = r.number(b, "/budget", "seconds", 1e-3f, 86400.0f)) req.budget.seconds = *t;
}

void parse_reference(const json& body, const JobLimits& limits, ComparisonJobRequest& req,
                     JsonReader& r) {
    if (!body.contains("reference")) return;  // errors are then estimated from the variance
    const json& ref = body["reference"];
    if (!r.check_object(ref, "/reference", {"spp", "strategy", "job"})) return;
    if (ref.contains("spp") == ref.contains("job"))
        return r.error("/reference",
                       "give exactly one of spp (render one) or job (a render job's image)");
    if (ref.contains("job")) {
        if (ref.contains("strategy"))
            r.error("/reference/strategy", "only applies to a rendered reference");
        const json& j = ref["job"];
        try {
            const long long id =
                j.is_string() ? std::stoll(j.get<std::string>()) : j.get<long long>();
            if (id <= 0) throw std::invalid_argument("id");
            req.reference_job = id;
        } catch (const std::exception&) {
            r.error("/reference/job", "must be a job id, got " + j.dump());
        }
        return;
    }
    req.reference.kind = ReferenceSpec::Kind::Render;
    if (auto spp = r.integer(ref, "/reference", "spp", 1, limits.max_spp))
        req.reference.spp = uint32_t(*spp);
    if (auto s = r.string(ref, "/reference", "strategy")) {
        if (!strategy_preset(*s))
            r.error("/reference/strategy", "unknown strategy preset '" + *s + "'");
        else
            req.reference.strategy = *s;
    }
}

/// Everything but the scene, shared by a request body and a stored spec.
void parse_rest(const json& body, const JobLimits& limits, std::vector<SettingAssignment> settings,
                ComparisonJobRequest& req, std::vector<Diagnostic>& errors) {
    JsonReader r(errors);
    if (body.contains("settings")) {
        std::vector<SettingAssignment> overrides =
            settings_from_json(body["settings"], "/settings", errors);
        settings.insert(settings.end(), overrides.begin(), overrides.end());
    }
    if (auto p = r.integer(body, "", "priority", -1000, 1000)) req.priority = int(*p);
    if (auto n = r.string(body, "", "name")) {
        if (n->size() > 200) r.error("/name", "must be at most 200 characters");
        req.name = *n;
    }
    parse_budget(body, limits, req, r);
    parse_reference(body, limits, req, r);
    if (!errors.empty()) return;
    try {
        apply_settings(req.base, settings);
    } catch (const InputError& e) {
        for (const Diagnostic& d : e.diagnostics()) errors.push_back(d);
        return;
    }
    if (!body.contains("strategies"))
        return r.error("/strategies", "required: a list of strategies");
    req.strategies_json = body["strategies"];
    req.strategies = parse_strategy_list(req.strategies_json, req.base, limits, errors);
}

}  // namespace

json ComparisonJobRequest::to_spec() const {
    json budget_json =
        budget.spp > 0 ? json{{"spp", budget.spp}} : json{{"seconds", budget.seconds}};
    json ref = nullptr;
    if (reference_job > 0)
        ref = {{"job", std::to_string(reference_job)}};
    else if (reference.kind == ReferenceSpec::Kind::Render)
        ref = {{"spp", reference.spp}, {"strategy", reference.strategy}};
    json spec = {{"scene", scene},
                 {"settings", settings_to_json(base)},
                 {"strategies", strategies_json},
                 {"budget", budget_json},
                 {"priority", priority},
                 {"name", name}};
    if (!ref.is_null()) spec["reference"] = ref;
    return spec;
}

ComparisonRequest ComparisonJobRequest::to_comparison() const {
    ComparisonRequest req;
    req.scene = desc;
    req.base = base;
    req.strategies = strategies;
    req.budget = budget;
    req.reference = reference;
    if (reference_job > 0) req.reference.kind = ReferenceSpec::Kind::File;
    return req;
}

ComparisonJobRequest parse_comparison_request(const json& body, const SceneJsonOptions& options,
                                              const JobLimits& limits) {
    std::vector<Diagnostic> errors;
    JsonReader r(errors);
    if (!r.check_object(body, "",
                        {"scene", "scene_text", "scene_format", "settings", "strategies", "budget",
                         "reference", "priority", "name"}))
        throw InputError(std::move(errors));
    ComparisonJobRequest req;
    RequestScene scene = parse_request_scene(body, options, errors);
    req.scene = std::move(scene.scene);
    req.desc = std::move(scene.desc);
    parse_rest(body, limits, std::move(scene.settings), req, errors);
    if (errors.empty()) check_job_limits(req.desc, req.base, limits, errors);
    if (!errors.empty()) throw InputError(std::move(errors));
    return req;
}

ComparisonJobRequest comparison_request_from_spec(const json& spec,
                                                  const SceneJsonOptions& options) {
    ComparisonJobRequest req;
    JsonScene s = parse_scene_json(spec.at("scene"), options);
    req.desc = std::move(s.scene);
    req.scene = spec.at("scene");
    std::vector<Diagnostic> errors;
    // The stored spec was validated on submission; the limits then applied.
    JobLimits unlimited;
    unlimited.max_spp = 1 << 30;
    unlimited.max_depth = 1 << 30;
    parse_rest(spec, unlimited, {}, req, errors);
    if (!errors.empty()) throw InputError(std::move(errors));
    return req;
}

}  // namespace mist
