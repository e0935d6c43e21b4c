#include "formats/settings.h"

#include "formats/json_reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>

namespace mist {
namespace {

template <typename Enum>
struct EnumName {
    const char* name;
    Enum value;
};

constexpr EnumName<IntegratorKind> kIntegrators[] = {
    {"raytracer", IntegratorKind::Raytracer},
    {"analyticdirect", IntegratorKind::AnalyticDirect},
    {"direct", IntegratorKind::Direct},
    {"pathtracer", IntegratorKind::PathTracer},
};
constexpr EnumName<NeeMode> kNeeModes[] = {
    {"off", NeeMode::Off}, {"on", NeeMode::On}, {"mis", NeeMode::Mis}};
constexpr EnumName<DirectionSampling> kDirectionSamplings[] = {
    {"hemisphere", DirectionSampling::Hemisphere},
    {"cosine", DirectionSampling::Cosine},
    {"brdf", DirectionSampling::Brdf},
};
constexpr EnumName<MisHeuristic> kHeuristics[] = {{"balance", MisHeuristic::Balance},
                                                  {"power", MisHeuristic::Power}};
constexpr EnumName<SamplerKind> kSamplers[] = {{"centered", SamplerKind::Centered},
                                               {"independent", SamplerKind::Independent},
                                               {"sobol", SamplerKind::Sobol}};
constexpr EnumName<KernelChoice> kKernels[] = {{"auto", KernelChoice::Auto},
                                               {"specialized", KernelChoice::Specialized},
                                               {"general", KernelChoice::General},
                                               {"wavefront", KernelChoice::Wavefront}};
constexpr EnumName<LightSelection> kLightSelections[] = {{"uniform", LightSelection::Uniform},
                                                         {"power", LightSelection::Power}};
constexpr EnumName<QuadLightSampling> kQuadLightSamplings[] = {
    {"area", QuadLightSampling::Area},
    {"solid_angle", QuadLightSampling::SolidAngle},
    {"auto", QuadLightSampling::Auto}};

template <typename Enum, size_t N>
const char* enum_name(const EnumName<Enum> (&table)[N], Enum v) {
    for (const auto& e : table)
        if (e.value == v) return e.name;
    return "?";
}

template <typename Enum, size_t N>
std::optional<std::string> parse_enum(const EnumName<Enum> (&table)[N], std::string_view key,
                                      std::string_view value, Enum& out) {
    for (const auto& e : table)
        if (value == e.name) {
            out = e.value;
            return std::nullopt;
        }
    std::string msg = std::string(key) + ": expected one of ";
    for (size_t i = 0; i < N; ++i) msg += (i ? ", " : "") + std::string(table[i].name);
    msg += "; got '" + std::string(value) + "'";
    return msg;
}

std::optional<std::string> parse_int(std::string_view key, std::string_view value, long long lo,
                                     long long hi, long long& out) {
    long long v = 0;
    auto [ptr, ec] = std::from_chars(value.data(), value.data() + value.size(), v);
    if (ec != std::errc() || ptr != value.data() + value.size() || v < lo || v > hi) {
        return std::string(key) + ": expected an integer in [" + std::to_string(lo) + ", " +
               std::to_string(hi) + "], got '" + std::string(value) + "'";
    }
    out = v;
    return std::nullopt;
}

std::optional<std::string> parse_float(std::string_view key, std::string_view value, float lo,
                                       float hi, float& out) {
    // strtod rather than from_chars<float>: it accepts the forms users write ("2", "2.", ".5").
    std::string s(value);
    char* end = nullptr;
    const double v = s.empty() ? NAN : std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v) || v < lo || v > hi) {
        char buf[128];
        std::snprintf(buf, sizeof buf, ": expected a finite number in [%g, %g], got '", lo, hi);
        return std::string(key) + buf + s + "'";
    }
    out = float(v);
    return std::nullopt;
}

std::optional<std::string> parse_bool(std::string_view key, std::string_view value, bool& out) {
    if (value == "on" || value == "true" || value == "1") return out = true, std::nullopt;
    if (value == "off" || value == "false" || value == "0") return out = false, std::nullopt;
    return std::string(key) + ": expected on|off (or true|false), got '" + std::string(value) + "'";
}

using Setter = std::function<std::optional<std::string>(RenderSettings&, std::string_view)>;

struct KeyEntry {
    std::string name;
    Setter set;
    SettingKind kind;
};

// Limits: spp and light_samples up to 2^24 keep per-pixel counts exact in float variance
// bookkeeping; max_depth up to kMaxPathBounces.
const std::vector<KeyEntry>& key_table() {
    static const std::vector<KeyEntry> table = {
        {"integrator",
         [](RenderSettings& s, std::string_view v) {
             return parse_enum(kIntegrators, "integrator", v, s.integrator);
         },
         SettingKind::Choice},
        {"spp",
         [](RenderSettings& s, std::string_view v) {
             long long n = 0;
             auto e = parse_int("spp", v, 1, 1 << 24, n);
             if (!e) s.spp = int(n);
             return e;
         },
         SettingKind::Integer},
        {"max_depth",
         [](RenderSettings& s, std::string_view v) {
             long long n = 0;
             auto e = parse_int("max_depth", v, -1, kMaxPathBounces, n);
             if (!e) s.max_depth = int(n);
             return e;
         },
         SettingKind::Integer},
        {"nee",
         [](RenderSettings& s, std::string_view v) {
             return parse_enum(kNeeModes, "nee", v, s.nee);
         },
         SettingKind::Choice},
        {"importance_sampling",
         [](RenderSettings& s, std::string_view v) {
             return parse_enum(kDirectionSamplings, "importance_sampling", v,
                               s.importance_sampling);
         },
         SettingKind::Choice},
        {"russian_roulette",
         [](RenderSettings& s, std::string_view v) {
             return parse_bool("russian_roulette", v, s.russian_roulette);
         },
         SettingKind::Bool},
        {"rr_depth",
         [](RenderSettings& s, std::string_view v) {
             long long n = 0;
             auto e = parse_int("rr_depth", v, 0, kMaxPathBounces, n);
             if (!e) s.rr_depth = int(n);
             return e;
         },
         SettingKind::Integer},
        {"light_samples",
         [](RenderSettings& s, std::string_view v) {
             long long n = 0;
             auto e = parse_int("light_samples", v, 1, 1 << 24, n);
             if (!e) s.light_samples = int(n);
             return e;
         },
         SettingKind::Integer},
        {"light_stratify",
         [](RenderSettings& s, std::string_view v) {
             return parse_bool("light_stratify", v, s.light_stratify);
         },
         SettingKind::Bool},
        {"mis_heuristic",
         [](RenderSettings& s, std::string_view v) {
             return parse_enum(kHeuristics, "mis_heuristic", v, s.mis_heuristic);
         },
         SettingKind::Choice},
        {"mis_power",
         [](RenderSettings& s, std::string_view v) {
             return parse_float("mis_power", v, 0.01f, 100.0f, s.mis_power);
         },
         SettingKind::Number},
        {"light_selection",
         [](RenderSettings& s, std::string_view v) {
             return parse_enum(kLightSelections, "light_selection", v, s.light_selection);
         },
         SettingKind::Choice},
        {"quad_light_sampling",
         [](RenderSettings& s, std::string_view v) {
             return parse_enum(kQuadLightSamplings, "quad_light_sampling", v,
                               s.quad_light_sampling);
         },
         SettingKind::Choice},
        {"gamma",
         [](RenderSettings& s, std::string_view v) {
             return parse_float("gamma", v, 0.01f, 100.0f, s.gamma);
         },
         SettingKind::Number},
        {"seed",
         [](RenderSettings& s, std::string_view v) {
             long long n = 0;
             auto e = parse_int("seed", v, 0, (1ll << 53), n);
             if (!e) s.seed = uint64_t(n);
             return e;
         },
         SettingKind::Integer},
        {"sampler",
         [](RenderSettings& s, std::string_view v) {
             return parse_enum(kSamplers, "sampler", v, s.sampler);
         },
         SettingKind::Choice},
        {"technique_aovs",
         [](RenderSettings& s, std::string_view v) {
             return parse_bool("technique_aovs", v, s.technique_aovs);
         },
         SettingKind::Bool},
        {"target_error",
         [](RenderSettings& s, std::string_view v) {
             return parse_float("target_error", v, 0.0f, 100.0f, s.target_error);
         },
         SettingKind::Number},
        {"kernel",
         [](RenderSettings& s, std::string_view v) {
             return parse_enum(kKernels, "kernel", v, s.kernel);
         },
         SettingKind::Choice},
    };
    return table;
}

size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (size_t j = 1; j <= b.size(); ++j) {
            const size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
        }
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

}  // namespace

std::optional<std::string> closest_name(std::string_view name,
                                        const std::vector<std::string>& names) {
    // A typo is a few edits away; a truncated or extended name shares a prefix of 3+ letters.
    std::optional<std::string> best;
    size_t best_d = std::max<size_t>(2, name.size() / 3) + 1;
    for (const auto& n : names) {
        const size_t d = edit_distance(name, n);
        if (d < best_d) best_d = d, best = n;
    }
    if (best) return best;
    for (const auto& n : names) {
        const size_t common = std::min(n.size(), name.size());
        if (common >= 3 && n.compare(0, common, name, 0, common) == 0) return n;
    }
    return std::nullopt;
}

const std::vector<std::string>& setting_keys() {
    static const std::vector<std::string> keys = [] {
        std::vector<std::string> k;
        for (const auto& e : key_table()) k.push_back(e.name);
        return k;
    }();
    return keys;
}

std::optional<SettingKind> setting_kind(std::string_view key) {
    for (const auto& e : key_table())
        if (e.name == key) return e.kind;
    return std::nullopt;
}

std::vector<SettingAssignment> settings_from_json(const nlohmann::json& object,
                                                  const std::string& pointer,
                                                  std::vector<Diagnostic>& errors) {
    std::vector<SettingAssignment> out;
    if (!object.is_object()) {
        errors.push_back({pointer.empty() ? "/" : pointer, "settings must be an object"});
        return out;
    }
    RenderSettings scratch;
    for (const auto& [key, value] : object.items()) {
        const std::string where = pointer + "/" + json_pointer_escape(key);
        const auto kind = setting_kind(key);
        if (!kind) {
            std::string msg = "unknown setting '" + key + "'";
            if (auto near = closest_name(key, setting_keys()))
                msg += "; did you mean '" + *near + "'?";
            errors.push_back({where, msg});
            continue;
        }
        std::string text;
        bool typed = false;
        switch (*kind) {
            case SettingKind::Choice:
                if ((typed = value.is_string())) text = value.get<std::string>();
                break;
            case SettingKind::Integer:
                if ((typed = value.is_number_integer())) text = value.dump();
                break;
            case SettingKind::Number:
                if ((typed = value.is_number())) text = value.dump();
                break;
            case SettingKind::Bool:
                if ((typed = value.is_boolean())) text = value.get<bool>() ? "on" : "off";
                break;
        }
        if (!typed) {
            static const char* expected[] = {"a string", "an integer", "a number", "true or false"};
            errors.push_back(
                {where, "must be " + std::string(expected[int(*kind)]) + ", got " + value.dump()});
            continue;
        }
        if (auto e = apply_setting(scratch, key, text)) {
            // apply_setting's message starts with the key, which the pointer already names.
            const std::string prefix = key + ": ";
            errors.push_back({where, e->rfind(prefix, 0) == 0 ? e->substr(prefix.size()) : *e});
            continue;
        }
        out.push_back({key, text, where});
    }
    return out;
}

std::string json_pointer_escape(std::string_view token) {
    std::string out;
    for (char c : token) {
        if (c == '~')
            out += "~0";
        else if (c == '/')
            out += "~1";
        else
            out += c;
    }
    return out;
}

std::optional<std::string> apply_setting(RenderSettings& settings, std::string_view key,
                                         std::string_view value) {
    for (const auto& e : key_table())
        if (e.name == key) return e.set(settings, value);
    std::string msg = "unknown setting '" + std::string(key) + "'";
    if (auto near = closest_name(key, setting_keys())) msg += "; did you mean '" + *near + "'?";
    return msg;
}

void apply_settings(RenderSettings& settings, const std::vector<SettingAssignment>& assignments) {
    std::vector<Diagnostic> errors;
    for (const auto& a : assignments)
        if (auto e = apply_setting(settings, a.key, a.value)) errors.push_back({a.location, *e});
    if (!errors.empty()) throw InputError(std::move(errors));
}

std::optional<SettingAssignment> parse_assignment(std::string_view text, std::string location) {
    const auto eq = text.find('=');
    if (eq == std::string_view::npos || eq == 0) return std::nullopt;
    return SettingAssignment{std::string(text.substr(0, eq)), std::string(text.substr(eq + 1)),
                             std::move(location)};
}

nlohmann::json settings_to_json(const RenderSettings& s) {
    return {
        {"integrator", enum_name(kIntegrators, s.integrator)},
        {"spp", s.spp},
        {"max_depth", s.max_depth},
        {"nee", enum_name(kNeeModes, s.nee)},
        {"importance_sampling", enum_name(kDirectionSamplings, s.importance_sampling)},
        {"russian_roulette", s.russian_roulette},
        {"rr_depth", s.rr_depth},
        {"light_samples", s.light_samples},
        {"light_stratify", s.light_stratify},
        {"mis_heuristic", enum_name(kHeuristics, s.mis_heuristic)},
        {"mis_power", json_float(s.mis_power)},
        {"light_selection", enum_name(kLightSelections, s.light_selection)},
        {"quad_light_sampling", enum_name(kQuadLightSamplings, s.quad_light_sampling)},
        {"gamma", json_float(s.gamma)},
        {"seed", s.seed},
        {"sampler", enum_name(kSamplers, s.sampler)},
        {"technique_aovs", s.technique_aovs},
        {"target_error", json_float(s.target_error)},
        {"kernel", enum_name(kKernels, s.kernel)},
    };
}

}  // namespace mist
