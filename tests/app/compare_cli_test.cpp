// The real `mist compare` binary: outputs on a small scene, bad input -> exit code 2.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "renderer/film/image_io.h"
#include "tests/app/cli_helpers.h"
#include "tests/support/small_scenes.h"

namespace mist::test {
namespace {

const std::string kBox = small_box_test(24, 16, "integrator pathtracer\nmaxdepth 3\n");

TEST(CompareCli, WritesReportAndImages) {
    const auto scene = write_file("compare_box.test", kBox);
    const auto dir = scratch("compare_out");
    std::filesystem::remove_all(dir);
    const RunResult r = run_mist("compare " + q(scene) +
                                 " --strategies cosine,mis --spp 4 --reference-spp 16 "
                                 "--seed 3 --threads 2 --set max_depth=2 -o " +
                                 q(dir));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    for (const char* f : {"report.json", "report.html", "grid.png", "convergence.svg",
                          "reference.exr", "reference.png", "cosine.exr", "cosine.png",
                          "cosine_error.png", "mis.exr", "mis.png", "mis_error.png"})
        EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
    std::ifstream f(dir / "report.json");
    const nlohmann::json j = nlohmann::json::parse(f);
    ASSERT_EQ(j["strategies"].size(), 2u);
    EXPECT_EQ(j["strategies"][0]["name"], "cosine");
    EXPECT_EQ(j["strategies"][0]["spp"], 4);
    EXPECT_EQ(j["strategies"][0]["settings"]["max_depth"], 2);
    EXPECT_EQ(j["strategies"][0]["settings"]["seed"], 3);
    EXPECT_EQ(j["reference"]["source"], "rendered");
    EXPECT_EQ(j["threads"], 2);
    EXPECT_EQ(read_image(dir / "mis.exr").width, 24);
}

TEST(CompareCli, EqualTimeWithoutReferenceUsesTheVarianceEstimate) {
    const auto scene = write_file("compare_box.test", kBox);
    const auto dir = scratch("compare_time");
    const RunResult r =
        run_mist("compare " + q(scene) + " --strategies mis --seconds 0.2 -o " + q(dir));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    std::ifstream f(dir / "report.json");
    const nlohmann::json j = nlohmann::json::parse(f);
    EXPECT_EQ(j["error_estimate"], "variance");
    EXPECT_EQ(j["budget"]["seconds"], 0.2);
    EXPECT_GT(j["strategies"][0]["spp"].get<int>(), 0);
}

TEST(CompareCli, BadInputExitsWithTwo) {
    const auto scene = write_file("compare_box.test", kBox);
    const auto dir = scratch("compare_bad");
    RunResult r =
        run_mist("compare " + q(scene) + " --strategies uniform,cosin --spp 2 -o " + q(dir));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("did you mean 'cosine'"), std::string::npos) << r.output;
    r = run_mist("compare " + q(scene) + " --spp 2 --seconds 1 -o " + q(dir));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    r = run_mist("compare " + q(scene) + " -o " + q(dir));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    r = run_mist("compare " + q(scene) + " --spp 2 --reference-spp 4 --reference x.exr -o " +
                 q(dir));
    EXPECT_EQ(r.exit_code, 2) << r.output;
}

}  // namespace
}  // namespace mist::test
