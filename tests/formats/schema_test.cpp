// formats/schema/*.schema.json against the code that reads the same documents: the shipped scenes
// and converted course scenes validate (Debian's python3-jsonschema, through
// scripts/validate-json-schema), and the settings schema lists exactly the keys and defaults of
// formats/settings.cpp.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "formats/cse168_format.h"
#include "formats/scene_json.h"
#include "formats/settings.h"
#include "renderer/scene/scene.h"
#include "tests/support/process.h"
#include "tests/support/test_paths.h"

namespace mist::test {
namespace {

RunResult validate(const std::string& kind, const std::vector<std::filesystem::path>& files) {
    std::string cmd = (source_dir() / "scripts" / "validate-json-schema").string() + " " + kind;
    for (const auto& f : files) cmd += " '" + f.string() + "'";
    return run_command(cmd);
}

std::vector<std::filesystem::path> shipped_json_scenes() {
    std::vector<std::filesystem::path> out;
    for (const auto& e : std::filesystem::directory_iterator(source_dir() / "scenes"))
        if (e.path().extension() == ".json") out.push_back(e.path());
    return out;
}

nlohmann::json read_json(const std::filesystem::path& p) {
    std::ifstream f(p);
    return nlohmann::json::parse(f);
}

TEST(Schema, ShippedScenesValidate) {
    const auto scenes = shipped_json_scenes();
    ASSERT_GE(scenes.size(), 4u) << "the Cornell box, Veach, GGX and mesh examples";
    const RunResult v = validate("scene", scenes);
    EXPECT_EQ(v.exit_code, 0) << v.output;
}

TEST(Schema, ShippedScenesParseAndBuild) {
    for (const auto& path : shipped_json_scenes()) {
        SCOPED_TRACE(path.string());
        const JsonScene s = read_scene_json_file(path);
        RenderSettings settings;
        EXPECT_NO_THROW(apply_settings(settings, s.settings));
        EXPECT_NE(build_scene(s.scene), nullptr);
        EXPECT_FALSE(s.scene.quad_lights.empty());
    }
}

TEST(Schema, ConvertedCourseScenesValidate) {
    std::vector<std::filesystem::path> written;
    for (const char* name : {"hw1/scene3.test", "hw2/sphere.test", "hw3/cornellRR.test",
                             "hw4/mis.test", "hw4/ggx.test"}) {
        const Cse168Scene s = read_cse168_file(cse168_dir() / "scenes" / name);
        RenderSettings settings;
        apply_settings(settings, s.settings);
        const auto out =
            output_dir() / "schema" / (std::filesystem::path(name).stem().string() + ".json");
        std::filesystem::create_directories(out.parent_path());
        std::ofstream(out) << scene_to_json(s.scene, &settings).dump();
        written.push_back(out);
    }
    const RunResult v = validate("scene", written);
    EXPECT_EQ(v.exit_code, 0) << v.output;
}

TEST(Schema, RejectsInvalidDocuments) {
    // The schema must not be vacuous: each of these breaks one rule that the reader enforces too.
    const char* docs[] = {
        R"({"camera": {"eye": [0,0,1], "look_at": [0,0,0], "fovy": 45, "width": 8, "height": 8}})",
        R"({"version": 1, "camera": {"eye": [0,0,1], "look_at": [0,0,0], "fovy": 45, "width": 8, "height": 8}, "extra": 1})",
        R"({"version": 1, "camera": {"eye": [0,0,1], "look_at": [0,0,0], "fovy": 45, "width": 0, "height": 8}})",
        R"({"version": 1, "camera": {"eye": [0,0,1], "look_at": [0,0,0], "fovy": 45, "width": 8, "height": 8},
            "materials": {"m": {"type": "diffuse", "ks": [0.5, 0.5, 0.5]}}})",
        R"({"version": 1, "camera": {"eye": [0,0,1], "look_at": [0,0,0], "fovy": 45, "width": 8, "height": 8},
            "objects": [{"type": "sphere", "center": [0,0,0], "radius": 0, "material": "m"}]})",
        R"({"version": 1, "camera": {"eye": [0,0,1], "look_at": [0,0,0], "fovy": 45, "width": 8, "height": 8},
            "lights": [{"type": "quad", "corner": [0,0,0], "edge_ab": [1,0,0], "edge_ac": [0,1,0], "radiance": [-1,0,0]}]})",
        R"({"version": 1, "camera": {"eye": [0,0,1], "look_at": [0,0,0], "fovy": 45, "width": 8, "height": 8},
            "settings": {"nee": "sometimes"}})",
    };
    int index = 0;
    for (const char* d : docs) {
        const auto path =
            output_dir() / "schema" / ("invalid_" + std::to_string(index++) + ".json");
        std::filesystem::create_directories(path.parent_path());
        std::ofstream(path) << d;
        const RunResult v = validate("scene", {path});
        EXPECT_EQ(v.exit_code, 1) << d << "\n" << v.output;
        SceneJsonOptions options;
        options.base_dir = path.parent_path();
        EXPECT_THROW(parse_scene_json_text(d, options), InputError) << d;
    }
}

TEST(Schema, SettingsSchemaListsEveryKeyWithItsDefault) {
    const nlohmann::json schema =
        read_json(source_dir() / "formats" / "schema" / "settings.schema.json");
    const nlohmann::json defaults = settings_to_json(RenderSettings{});
    std::set<std::string> in_schema;
    for (const auto& [key, prop] : schema["properties"].items()) {
        in_schema.insert(key);
        ASSERT_TRUE(prop.contains("default")) << key;
        ASSERT_TRUE(defaults.contains(key)) << key << " is in the schema but not a setting";
        if (prop["default"].is_number()) {
            EXPECT_DOUBLE_EQ(prop["default"].get<double>(), defaults[key].get<double>()) << key;
        } else {
            EXPECT_EQ(prop["default"], defaults[key]) << key;
        }
        EXPECT_TRUE(prop.contains("description")) << key;
        // Every listed choice must be accepted by the code.
        if (prop.contains("enum")) {
            for (const auto& choice : prop["enum"]) {
                RenderSettings s;
                EXPECT_FALSE(apply_setting(s, key, choice.get<std::string>()))
                    << key << "=" << choice;
            }
        }
    }
    const std::set<std::string> in_code(setting_keys().begin(), setting_keys().end());
    EXPECT_EQ(in_schema, in_code);
}

TEST(Schema, SettingsFileValidates) {
    const auto path = output_dir() / "schema" / "settings.json";
    std::filesystem::create_directories(path.parent_path());
    std::ofstream(path) << settings_to_json(RenderSettings{}).dump();
    const RunResult v = validate("settings", {path});
    EXPECT_EQ(v.exit_code, 0) << v.output;
}

}  // namespace
}  // namespace mist::test
