// The settings table (formats/settings.h): every key with valid and invalid values, the JSON forms,
// CLI assignments, settings files and name suggestions.
#include "formats/settings.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "formats/diagnostics.h"
#include "formats/scene_loader.h"
#include "tests/support/test_paths.h"

namespace mist {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

struct KeyCase {
    std::string key;
    SettingKind kind;
    /// value -> check on the settings it produced
    std::vector<std::pair<std::string, std::function<bool(const RenderSettings&)>>> valid;
    std::vector<std::string> invalid;
    std::string message;  ///< in every invalid value's error
};

const std::vector<KeyCase>& key_cases() {
    using S = const RenderSettings&;
    static const std::vector<KeyCase> cases = {
        {"integrator",
         SettingKind::Choice,
         {{"raytracer", [](S s) { return s.integrator == IntegratorKind::Raytracer; }},
          {"analyticdirect", [](S s) { return s.integrator == IntegratorKind::AnalyticDirect; }},
          {"direct", [](S s) { return s.integrator == IntegratorKind::Direct; }},
          {"pathtracer", [](S s) { return s.integrator == IntegratorKind::PathTracer; }}},
         {"path", "", "PathTracer", "pathtracer "},
         "integrator: expected one of raytracer, analyticdirect, direct, pathtracer; got '"},
        {"spp",
         SettingKind::Integer,
         {{"1", [](S s) { return s.spp == 1; }},
          {"64", [](S s) { return s.spp == 64; }},
          {"16777216", [](S s) { return s.spp == 16777216; }}},
         {"0", "-1", "16777217", "1.5", "x", "", " 4", "4 ", "+4", "0x10", "99999999999999999999"},
         "spp: expected an integer in [1, 16777216], got '"},
        {"max_depth",
         SettingKind::Integer,
         {{"-1", [](S s) { return s.max_depth == -1; }},
          {"0", [](S s) { return s.max_depth == 0; }},
          {"1024", [](S s) { return s.max_depth == 1024; }}},
         {"-2", "1025", "2.0", "five"},
         "max_depth: expected an integer in [-1, 1024], got '"},
        {"nee",
         SettingKind::Choice,
         {{"off", [](S s) { return s.nee == NeeMode::Off; }},
          {"on", [](S s) { return s.nee == NeeMode::On; }},
          {"mis", [](S s) { return s.nee == NeeMode::Mis; }}},
         {"yes", "MIS", ""},
         "nee: expected one of off, on, mis; got '"},
        {"importance_sampling",
         SettingKind::Choice,
         {{"hemisphere",
           [](S s) { return s.importance_sampling == DirectionSampling::Hemisphere; }},
          {"cosine", [](S s) { return s.importance_sampling == DirectionSampling::Cosine; }},
          {"brdf", [](S s) { return s.importance_sampling == DirectionSampling::Brdf; }}},
         {"uniform", "bsdf"},
         "importance_sampling: expected one of hemisphere, cosine, brdf; got '"},
        {"russian_roulette",
         SettingKind::Bool,
         {{"on", [](S s) { return s.russian_roulette; }},
          {"off", [](S s) { return !s.russian_roulette; }},
          {"true", [](S s) { return s.russian_roulette; }},
          {"false", [](S s) { return !s.russian_roulette; }},
          {"1", [](S s) { return s.russian_roulette; }},
          {"0", [](S s) { return !s.russian_roulette; }}},
         {"yes", "2", "ON", ""},
         "russian_roulette: expected on|off (or true|false), got '"},
        {"rr_depth",
         SettingKind::Integer,
         {{"0", [](S s) { return s.rr_depth == 0; }},
          {"3", [](S s) { return s.rr_depth == 3; }},
          {"1024", [](S s) { return s.rr_depth == 1024; }}},
         {"-1", "1025", "2.5", ""},
         "rr_depth: expected an integer in [0, 1024], got '"},
        {"light_samples",
         SettingKind::Integer,
         {{"1", [](S s) { return s.light_samples == 1; }},
          {"9", [](S s) { return s.light_samples == 9; }},
          {"16777216", [](S s) { return s.light_samples == 16777216; }}},
         {"0", "16777217", "3.5"},
         "light_samples: expected an integer in [1, 16777216], got '"},
        {"light_stratify",
         SettingKind::Bool,
         {{"on", [](S s) { return s.light_stratify; }},
          {"off", [](S s) { return !s.light_stratify; }}},
         {"maybe"},
         "light_stratify: expected on|off (or true|false), got '"},
        {"mis_heuristic",
         SettingKind::Choice,
         {{"balance", [](S s) { return s.mis_heuristic == MisHeuristic::Balance; }},
          {"power", [](S s) { return s.mis_heuristic == MisHeuristic::Power; }}},
         {"max"},
         "mis_heuristic: expected one of balance, power; got '"},
        {"mis_power",
         SettingKind::Number,
         {{"3", [](S s) { return s.mis_power == 3.0f; }},
          {"0.5", [](S s) { return s.mis_power == 0.5f; }},
          {".5", [](S s) { return s.mis_power == 0.5f; }},
          {"2.", [](S s) { return s.mis_power == 2.0f; }},
          {"1e1", [](S s) { return s.mis_power == 10.0f; }},
          {"0.01", [](S s) { return s.mis_power == 0.01f; }},
          {"100", [](S s) { return s.mis_power == 100.0f; }}},
         {"0", "0.001", "100.5", "-2", "nan", "inf", "1e39", "", "2x", "two"},
         "mis_power: expected a finite number in [0.01, 100], got '"},
        {"light_selection",
         SettingKind::Choice,
         {{"uniform", [](S s) { return s.light_selection == LightSelection::Uniform; }},
          {"power", [](S s) { return s.light_selection == LightSelection::Power; }}},
         {"random"},
         "light_selection: expected one of uniform, power; got '"},
        {"quad_light_sampling",
         SettingKind::Choice,
         {{"area", [](S s) { return s.quad_light_sampling == QuadLightSampling::Area; }},
          {"solid_angle",
           [](S s) { return s.quad_light_sampling == QuadLightSampling::SolidAngle; }},
          {"auto", [](S s) { return s.quad_light_sampling == QuadLightSampling::Auto; }}},
         {"solid-angle", "sphere"},
         "quad_light_sampling: expected one of area, solid_angle, auto; got '"},
        {"gamma",
         SettingKind::Number,
         {{"2.2", [](S s) { return s.gamma == 2.2f; }},
          {"1", [](S s) { return s.gamma == 1.0f; }},
          {"100", [](S s) { return s.gamma == 100.0f; }}},
         {"0", "-1", "101", "inf", "srgb"},
         "gamma: expected a finite number in [0.01, 100], got '"},
        {"seed",
         SettingKind::Integer,
         {{"0", [](S s) { return s.seed == 0; }},
          {"42", [](S s) { return s.seed == 42; }},
          {"9007199254740992", [](S s) { return s.seed == 9007199254740992ull; }}},
         {"-1", "9007199254740993", "18446744073709551615", "1e3"},
         "seed: expected an integer in [0, 9007199254740992], got '"},
        {"sampler",
         SettingKind::Choice,
         {{"centered", [](S s) { return s.sampler == SamplerKind::Centered; }},
          {"independent", [](S s) { return s.sampler == SamplerKind::Independent; }},
          {"sobol", [](S s) { return s.sampler == SamplerKind::Sobol; }}},
         {"stratified", "Sobol"},
         "sampler: expected one of centered, independent, sobol; got '"},
        {"technique_aovs",
         SettingKind::Bool,
         {{"on", [](S s) { return s.technique_aovs; }},
          {"false", [](S s) { return !s.technique_aovs; }}},
         {"aovs"},
         "technique_aovs: expected on|off (or true|false), got '"},
        {"target_error",
         SettingKind::Number,
         {{"0.05", [](S s) { return s.target_error == 0.05f; }},
          {"0", [](S s) { return s.target_error == 0.0f; }}},
         {"-0.1", "nan", "1000", "x"},
         "target_error: expected a finite number in [0, 100], got '"},
        {"kernel",
         SettingKind::Choice,
         {{"auto", [](S s) { return s.kernel == KernelChoice::Auto; }},
          {"general", [](S s) { return s.kernel == KernelChoice::General; }},
          {"specialized", [](S s) { return s.kernel == KernelChoice::Specialized; }},
          {"wavefront", [](S s) { return s.kernel == KernelChoice::Wavefront; }}},
         {"fast"},
         "kernel: expected one of auto, specialized, general, wavefront; got '"},
    };
    return cases;
}

TEST(Settings, TableCoversEveryKey) {
    std::set<std::string> table;
    for (const KeyCase& c : key_cases()) table.insert(c.key);
    const std::set<std::string> keys(setting_keys().begin(), setting_keys().end());
    EXPECT_EQ(table, keys);
    EXPECT_EQ(keys.size(), setting_keys().size()) << "duplicate keys";
}

TEST(Settings, ApplySettingEveryKey) {
    for (const KeyCase& c : key_cases()) {
        SCOPED_TRACE(c.key);
        EXPECT_EQ(setting_kind(c.key), c.kind);
        for (const auto& [value, check] : c.valid) {
            RenderSettings s;
            const auto e = apply_setting(s, c.key, value);
            EXPECT_FALSE(e.has_value()) << "'" << value << "': " << e.value_or("");
            EXPECT_TRUE(check(s)) << "'" << value << "' did not set " << c.key;
        }
        for (const std::string& value : c.invalid) {
            RenderSettings s;
            const json before = settings_to_json(s);
            const auto e = apply_setting(s, c.key, value);
            ASSERT_TRUE(e.has_value()) << "'" << value << "' accepted";
            EXPECT_EQ(*e, c.message + value + "'");
            EXPECT_EQ(settings_to_json(s), before) << "'" << value << "' changed the settings";
        }
    }
}

TEST(Settings, UnknownKeyHasSuggestion) {
    RenderSettings s;
    EXPECT_EQ(apply_setting(s, "sp", "4"), "unknown setting 'sp'; did you mean 'spp'?");
    EXPECT_EQ(apply_setting(s, "maxdepth", "4"),
              "unknown setting 'maxdepth'; did you mean 'max_depth'?");
    EXPECT_EQ(apply_setting(s, "integrater", "direct"),
              "unknown setting 'integrater'; did you mean 'integrator'?");
    EXPECT_EQ(apply_setting(s, "zzzzzz", "1"), "unknown setting 'zzzzzz'");
    EXPECT_EQ(apply_setting(s, "", "1"), "unknown setting ''");
    EXPECT_EQ(apply_setting(s, "SPP", "4").value_or("").rfind("unknown setting 'SPP'", 0),
              0u);  // case matters
    EXPECT_FALSE(setting_kind("sp").has_value());
}

TEST(Settings, ApplySettingsReportsEveryBadAssignment) {
    RenderSettings s;
    const std::vector<SettingAssignment> a = {{"spp", "8", "cli:1"},
                                              {"spp", "zero", "cli:2"},
                                              {"nee", "on", "cli:3"},
                                              {"gama", "2", "cli:4"},
                                              {"max_depth", "3", "cli:5"}};
    try {
        apply_settings(s, a);
        ADD_FAILURE() << "no InputError";
    } catch (const InputError& e) {
        ASSERT_EQ(e.diagnostics().size(), 2u) << e.what();
        EXPECT_EQ(e.diagnostics()[0].location, "cli:2");
        EXPECT_EQ(e.diagnostics()[0].message,
                  "spp: expected an integer in [1, 16777216], got 'zero'");
        EXPECT_EQ(e.diagnostics()[1].location, "cli:4");
        EXPECT_EQ(e.diagnostics()[1].message, "unknown setting 'gama'; did you mean 'gamma'?");
    }
    // The good ones are applied in order; later assignments win.
    EXPECT_EQ(s.spp, 8);
    EXPECT_EQ(s.nee, NeeMode::On);
    EXPECT_EQ(s.max_depth, 3);
    RenderSettings t;
    ASSERT_NO_THROW(apply_settings(t, {{"spp", "8", ""}, {"spp", "2", ""}}));
    EXPECT_EQ(t.spp, 2);
}

TEST(Settings, ParseAssignment) {
    const auto a = parse_assignment("spp=64", "--set");
    ASSERT_TRUE(a.has_value());
    EXPECT_EQ(a->key, "spp");
    EXPECT_EQ(a->value, "64");
    EXPECT_EQ(a->location, "--set");
    const auto empty_value = parse_assignment("nee=", "x");
    ASSERT_TRUE(empty_value.has_value());
    EXPECT_EQ(empty_value->value, "");
    const auto two = parse_assignment("a=b=c", "x");
    ASSERT_TRUE(two.has_value());
    EXPECT_EQ(two->key, "a");
    EXPECT_EQ(two->value, "b=c");
    EXPECT_FALSE(parse_assignment("spp", "x").has_value());
    EXPECT_FALSE(parse_assignment("=4", "x").has_value());
    EXPECT_FALSE(parse_assignment("", "x").has_value());
}

TEST(Settings, SettingsToJsonListsEveryKey) {
    const RenderSettings defaults;
    const json j = settings_to_json(defaults);
    ASSERT_TRUE(j.is_object());
    std::vector<std::string> keys;
    for (const auto& [k, v] : j.items()) keys.push_back(k);
    std::vector<std::string> expected = setting_keys();
    std::sort(expected.begin(), expected.end());
    std::sort(keys.begin(), keys.end());
    EXPECT_EQ(keys, expected);
    // mist's defaults, as renderer/render_settings.h gives them.
    EXPECT_EQ(j["integrator"], "pathtracer");
    EXPECT_EQ(j["spp"], 16);
    EXPECT_EQ(j["max_depth"], 5);
    EXPECT_EQ(j["nee"], "mis");
    EXPECT_EQ(j["importance_sampling"], "brdf");
    EXPECT_EQ(j["russian_roulette"], true);
    EXPECT_EQ(j["light_samples"], 1);
    EXPECT_EQ(j["light_stratify"], false);
    EXPECT_EQ(j["mis_heuristic"], "power");
    EXPECT_EQ(j["mis_power"].dump(), "2.0");
    EXPECT_EQ(j["light_selection"], "uniform");
    EXPECT_EQ(j["quad_light_sampling"], "auto");
    EXPECT_EQ(j["gamma"].dump(), "2.2");  // the shortest decimal, not 2.200000047683716
    EXPECT_EQ(j["seed"], 0);
    EXPECT_EQ(j["sampler"], "independent");
    EXPECT_EQ(j["technique_aovs"], false);
    // Each value has the JSON type of its kind.
    for (const std::string& k : setting_keys()) {
        SCOPED_TRACE(k);
        switch (*setting_kind(k)) {
            case SettingKind::Choice:
                EXPECT_TRUE(j[k].is_string());
                break;
            case SettingKind::Integer:
                EXPECT_TRUE(j[k].is_number_integer());
                break;
            case SettingKind::Number:
                EXPECT_TRUE(j[k].is_number());
                break;
            case SettingKind::Bool:
                EXPECT_TRUE(j[k].is_boolean());
                break;
        }
    }
}

TEST(Settings, JsonRoundTrip) {
    RenderSettings s;
    s.integrator = IntegratorKind::AnalyticDirect;
    s.spp = 1000;
    s.max_depth = -1;
    s.nee = NeeMode::Off;
    s.importance_sampling = DirectionSampling::Cosine;
    s.russian_roulette = false;
    s.light_samples = 9;
    s.light_stratify = true;
    s.mis_heuristic = MisHeuristic::Balance;
    s.mis_power = 1.3f;
    s.light_selection = LightSelection::Power;
    s.quad_light_sampling = QuadLightSampling::SolidAngle;
    s.gamma = 1.9f;
    s.seed = 123456789012345ull;
    s.sampler = SamplerKind::Centered;
    s.technique_aovs = true;
    std::vector<Diagnostic> errors;
    const auto assignments =
        settings_from_json(json::parse(settings_to_json(s).dump()), "/settings", errors);
    EXPECT_TRUE(errors.empty());
    EXPECT_EQ(assignments.size(), setting_keys().size());
    RenderSettings back;
    ASSERT_NO_THROW(apply_settings(back, assignments));
    EXPECT_EQ(settings_to_json(back), settings_to_json(s));
    EXPECT_EQ(back.mis_power, s.mis_power);
    EXPECT_EQ(back.gamma, s.gamma);
    EXPECT_EQ(back.seed, s.seed);
}

TEST(Settings, FromJsonTypes) {
    std::vector<Diagnostic> errors;
    const auto a = settings_from_json(
        json::parse(
            R"({"russian_roulette": true, "light_stratify": false, "spp": 3, "max_depth": -1,
                        "gamma": 2, "mis_power": 2.5, "nee": "on", "seed": 18})"),
        "/settings", errors);
    EXPECT_TRUE(errors.empty());
    ASSERT_EQ(a.size(), 8u);
    // Sorted by key (a JSON object), each located by its pointer; bools become on/off.
    for (const SettingAssignment& s : a) {
        EXPECT_EQ(s.location, "/settings/" + s.key);
        if (s.key == "russian_roulette") {
            EXPECT_EQ(s.value, "on");
        }
        if (s.key == "light_stratify") {
            EXPECT_EQ(s.value, "off");
        }
        if (s.key == "spp") {
            EXPECT_EQ(s.value, "3");
        }
        if (s.key == "max_depth") {
            EXPECT_EQ(s.value, "-1");
        }
        if (s.key == "nee") {
            EXPECT_EQ(s.value, "on");
        }
    }
    RenderSettings rs;
    ASSERT_NO_THROW(apply_settings(rs, a));
    EXPECT_EQ(rs.gamma, 2.0f);
    EXPECT_EQ(rs.mis_power, 2.5f);
    EXPECT_EQ(rs.seed, 18u);
    EXPECT_FALSE(rs.light_stratify);
}

TEST(Settings, FromJsonRejectsWrongTypes) {
    struct Case {
        const char* key;
        json value;
        std::string message;
    };
    const std::vector<Case> cases = {
        {"russian_roulette", "on", "must be true or false, got \"on\""},
        {"russian_roulette", 1, "must be true or false, got 1"},
        {"light_stratify", json(nullptr), "must be true or false, got null"},
        {"spp", 1.5, "must be an integer, got 1.5"},
        {"spp", "3", "must be an integer, got \"3\""},
        {"spp", true, "must be an integer, got true"},
        {"seed", 1e3, "must be an integer, got 1000.0"},
        {"max_depth", json::array({1}), "must be an integer, got [1]"},
        {"gamma", "2.2", "must be a number, got \"2.2\""},
        {"mis_power", false, "must be a number, got false"},
        {"nee", 1, "must be a string, got 1"},
        {"integrator", json::object(), "must be a string, got {}"},
        // Right type, bad value: apply_setting's message without the key.
        {"spp", 0, "expected an integer in [1, 16777216], got '0'"},
        {"seed", -1, "expected an integer in [0, 9007199254740992], got '-1'"},
        {"seed", json(18446744073709551615ull),
         "expected an integer in [0, 9007199254740992], got '18446744073709551615'"},
        {"gamma", 1e39, "expected a finite number in [0.01, 100], got '1e+39'"},
        {"nee", "sometimes", "expected one of off, on, mis; got 'sometimes'"},
        {"sampler", "Centered", "expected one of centered, independent, sobol; got 'Centered'"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(std::string(c.key) + " = " + c.value.dump());
        std::vector<Diagnostic> errors;
        const auto out = settings_from_json(json{{c.key, c.value}}, "/settings", errors);
        EXPECT_TRUE(out.empty());
        ASSERT_EQ(errors.size(), 1u);
        EXPECT_EQ(errors[0].location, std::string("/settings/") + c.key);
        EXPECT_EQ(errors[0].message, c.message);
    }
}

TEST(Settings, FromJsonEmptyChoiceNamesTheChoices) {
    // "" is a string; the message must say which strings are allowed, not "must be a string".
    std::vector<Diagnostic> errors;
    settings_from_json(json{{"nee", ""}}, "/settings", errors);
    ASSERT_EQ(errors.size(), 1u);
    EXPECT_EQ(errors[0].location, "/settings/nee");
    EXPECT_EQ(errors[0].message, "expected one of off, on, mis; got ''");
}

TEST(Settings, FromJsonCollectsEveryError) {
    std::vector<Diagnostic> errors;
    const auto out = settings_from_json(
        json::parse(
            R"({"sp": 4, "spp": "4", "nee": "maybe", "gamma": 2.0, "a/b~c": 1, "integrator": "direct"})"),
        "/settings", errors);
    ASSERT_EQ(out.size(), 2u);  // gamma, integrator
    ASSERT_EQ(errors.size(), 4u);
    std::set<std::string> where;
    for (const Diagnostic& d : errors) where.insert(d.location);
    EXPECT_EQ(where, (std::set<std::string>{"/settings/sp", "/settings/spp", "/settings/nee",
                                            "/settings/a~1b~0c"}));
    for (const Diagnostic& d : errors)
        if (d.location == "/settings/sp") {
            EXPECT_EQ(d.message, "unknown setting 'sp'; did you mean 'spp'?");
        }
}

TEST(Settings, FromJsonNotAnObject) {
    std::vector<Diagnostic> errors;
    EXPECT_TRUE(settings_from_json(json::array({1}), "/settings", errors).empty());
    ASSERT_EQ(errors.size(), 1u);
    EXPECT_EQ(errors[0].location, "/settings");
    EXPECT_EQ(errors[0].message, "settings must be an object");
    errors.clear();
    settings_from_json(json(3), "", errors);
    ASSERT_EQ(errors.size(), 1u);
    EXPECT_EQ(errors[0].location, "/");
    errors.clear();
    EXPECT_TRUE(settings_from_json(json::object(), "", errors).empty());
    EXPECT_TRUE(errors.empty());
    // With the document root as the object, pointers start at "/".
    const auto root = settings_from_json(json{{"spp", 2}}, "", errors);
    ASSERT_EQ(root.size(), 1u);
    EXPECT_EQ(root[0].location, "/spp");
}

TEST(Settings, JsonPointerEscape) {
    EXPECT_EQ(json_pointer_escape("plain"), "plain");
    EXPECT_EQ(json_pointer_escape("a/b"), "a~1b");
    EXPECT_EQ(json_pointer_escape("a~b"), "a~0b");
    EXPECT_EQ(json_pointer_escape("~/"), "~0~1");
    EXPECT_EQ(json_pointer_escape(""), "");
}

TEST(Settings, ClosestName) {
    const std::vector<std::string>& keys = setting_keys();
    EXPECT_EQ(closest_name("sp", keys), "spp");
    EXPECT_EQ(closest_name("sppp", keys), "spp");
    EXPECT_EQ(closest_name("integrater", keys), "integrator");
    EXPECT_EQ(closest_name("russianroulette", keys), "russian_roulette");
    EXPECT_EQ(closest_name("lightsamples", keys), "light_samples");
    EXPECT_EQ(closest_name("maxdepth", keys), "max_depth");
    EXPECT_EQ(closest_name("seeds", keys), "seed");
    EXPECT_EQ(closest_name("samplers", keys), "sampler");
    EXPECT_EQ(closest_name("integ", keys), "integrator");            // truncated: common prefix
    EXPECT_EQ(closest_name("technique", keys), "technique_aovs");    // truncated
    EXPECT_EQ(closest_name("integrator_kind", keys), "integrator");  // extended
    EXPECT_EQ(closest_name("spp", keys), "spp");                     // exact
    EXPECT_FALSE(closest_name("xyz", keys).has_value());
    EXPECT_FALSE(closest_name("resolution", keys).has_value());
    EXPECT_FALSE(closest_name("", keys).has_value());
    EXPECT_FALSE(closest_name("in", keys).has_value());  // 2 letters: no prefix rule
    EXPECT_FALSE(closest_name("spp", {}).has_value());
    // The nearest of several candidates wins.
    EXPECT_EQ(closest_name("radus", {"type", "center", "radius", "material", "transform"}),
              "radius");
    EXPECT_EQ(closest_name("colour", {"color", "colours"}), "color");
}

// ---- settings files (formats/scene_loader.h) ----

fs::path json_data(const std::string& name) {
    return test::source_dir() / "tests" / "data" / "json" / name;
}

TEST(Settings, LoadSettingsFilePlainAndWrapped) {
    const fs::path plain = json_data("settings_plain.json");
    const auto a = load_settings_file(plain);
    ASSERT_EQ(a.size(), 3u);
    for (const SettingAssignment& s : a) EXPECT_EQ(s.location, plain.string() + ": /" + s.key);
    RenderSettings rs;
    ASSERT_NO_THROW(apply_settings(rs, a));
    EXPECT_EQ(rs.spp, 32);
    EXPECT_EQ(rs.nee, NeeMode::On);
    EXPECT_FALSE(rs.russian_roulette);

    const fs::path wrapped = json_data("settings_wrapped.json");
    const auto b = load_settings_file(wrapped);
    ASSERT_EQ(b.size(), 2u);
    for (const SettingAssignment& s : b)
        EXPECT_EQ(s.location, wrapped.string() + ": /settings/" + s.key);
}

TEST(Settings, LoadSettingsFileErrors) {
    const auto errors_of = [](const fs::path& p) {
        try {
            load_settings_file(p);
        } catch (const InputError& e) {
            return e.diagnostics();
        }
        ADD_FAILURE() << "no InputError for " << p;
        return std::vector<Diagnostic>{};
    };
    const fs::path bad = json_data("settings_bad.json");
    const auto b = errors_of(bad);
    ASSERT_EQ(b.size(), 2u);
    std::set<std::string> where;
    for (const Diagnostic& d : b) where.insert(d.location);
    EXPECT_EQ(where, (std::set<std::string>{bad.string() + ": /spp", bad.string() + ": /nee"}));

    const fs::path extra = json_data("settings_extra_key.json");
    const auto e = errors_of(extra);
    ASSERT_EQ(e.size(), 1u);
    EXPECT_EQ(e[0].location, extra.string() + ": /");
    EXPECT_EQ(e[0].message, "a settings file holds only a settings object");

    const fs::path syntax = json_data("settings_syntax.json");
    const auto s = errors_of(syntax);
    ASSERT_EQ(s.size(), 1u);
    EXPECT_EQ(s[0].location, syntax.string() + ":3:1");

    const auto missing = errors_of(json_data("no_such_settings.json"));
    ASSERT_EQ(missing.size(), 1u);
    EXPECT_EQ(missing[0].message, "cannot read file");
}

}  // namespace
}  // namespace mist
