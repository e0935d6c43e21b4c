// `mist convert` and `mist validate`, and JSON scenes and settings files through `mist render`.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "renderer/film/image_io.h"
#include "tests/app/cli_helpers.h"

namespace mist::test {
namespace {

std::string read_text(const std::filesystem::path& p) {
    std::ifstream f(p);
    return std::string(std::istreambuf_iterator<char>(f), {});
}

TEST(ConvertCli, CourseSceneConvertsToJsonThatRendersTheSameImage) {
    const auto scene = cse168_dir() / "scenes" / "hw4" / "cornellMIS.test";
    const auto json_path = scratch("cornellMIS.json");
    RunResult r = run_mist("convert " + q(scene) + " -o " + q(json_path));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json doc = nlohmann::json::parse(read_text(json_path));
    EXPECT_EQ(doc["version"], 1);
    EXPECT_EQ(doc["settings"]["nee"], "mis");
    EXPECT_EQ(doc["settings"]["sampler"], "centered");

    const auto a = scratch("from_test.exr"), b = scratch("from_json.exr");
    const std::string common = " --spp 2 --seed 3 --set max_depth=3";
    ASSERT_EQ(run_mist("render " + q(scene) + " -o " + q(a) + common).exit_code, 0);
    r = run_mist("render " + q(json_path) + " -o " + q(b) + common);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(read_image(a).pixels == read_image(b).pixels)
        << "the converted scene renders differently";
}

TEST(ConvertCli, WritesToStandardOutputAndRefusesOtherFormats) {
    const auto scene = source_dir() / "scenes" / "cornell_box.test";
    RunResult r = run_mist("convert " + q(scene) + " --compact");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_EQ(nlohmann::json::parse(r.output)["camera"]["width"], 480);
    r = run_mist("convert " + q(scene) + " -o " + q(scratch("x.test")));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("convert writes mist JSON scenes"), std::string::npos) << r.output;
}

TEST(ValidateCli, GoodSceneSummaryAndBadSceneLocatedErrors) {
    RunResult r = run_mist("validate " + q(source_dir() / "scenes" / "meshes.json"));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("ok: 480x480"), std::string::npos) << r.output;

    const auto bad = write_file("bad_scene.json", R"({
  "version": 1,
  "camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0], "fovy": 45, "width": 8, "height": 8},
  "materials": {"glass": {"type": "ggx", "roughness": -1}},
  "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "glas"},
              {"type": "obj", "file": "bunny.obj", "material": "glass"}]
})");
    r = run_mist("validate " + q(bad));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    // Every problem is reported, each with its JSON pointer.
    EXPECT_NE(r.output.find("/materials/glass/roughness: must be >= 0"), std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("/objects/0/material: unknown material 'glas'; did you mean 'glass'?"),
              std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("/objects/1/file: file not found: bunny.obj"), std::string::npos)
        << r.output;

    const auto syntax = write_file("syntax.json", "{\n  \"version\": 1,\n  \"camera\": [,]\n}\n");
    r = run_mist("validate " + q(syntax));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("syntax.json:3:"), std::string::npos) << r.output;
}

TEST(RenderCli, SettingsFileAppliesAndIsLocatedOnError) {
    const auto scene = source_dir() / "scenes" / "cornell_box.json";
    const auto settings =
        write_file("settings.json", R"({"spp": 1, "max_depth": 2, "gamma": 1.5})");
    const auto stats = scratch("settings_stats.json");
    RunResult r = run_mist("render " + q(scene) + " --settings " + q(settings) + " -o " +
                           q(scratch("s.png")) + " --stats " + q(stats) + " --set gamma=2");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json j = nlohmann::json::parse(read_text(stats));
    EXPECT_EQ(j["spp"], 1);
    EXPECT_EQ(j["settings"]["max_depth"], 2);
    EXPECT_EQ(j["settings"]["gamma"], 2.0);  // --set wins over the settings file

    const auto bad =
        write_file("bad_settings.json", R"({"spp": "many", "nee": "sometimes", "sp": 3})");
    r = run_mist("render " + q(scene) + " --settings " + q(bad));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("bad_settings.json: /spp: must be an integer"), std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("/nee: expected one of off, on, mis"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("/sp: unknown setting 'sp'; did you mean 'spp'?"), std::string::npos)
        << r.output;
}

}  // namespace
}  // namespace mist::test
