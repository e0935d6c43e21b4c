// The real `mist bench` binary on a tiny suite: the results file has the promised keys, the
// table prints, a bad --suite exits with 2. Nothing here is timed: the numbers are only
// checked to be present and of the right sign.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/app/cli_helpers.h"
#include "tests/support/small_scenes.h"

namespace mist::test {
namespace {

const std::string kTinyBox = small_box_test(12, 8, "integrator pathtracer\nmaxdepth 2\n");

std::filesystem::path tiny_suite() {
    const auto dir = scratch("bench_suite");
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "tiny_box.test") << kTinyBox;
    std::ofstream(dir / "README.txt") << "not a scene: ignored\n";
    return dir;
}

TEST(BenchCli, WritesResultsAndPrintsTheTable) {
    const auto suite = tiny_suite();
    const auto out = scratch("bench_results.json");
    std::filesystem::remove(out);
    const RunResult r = run_mist("bench --suite " + q(suite) +
                                 " --strategies cosine,mis --spp 2 --reference-spp 4 "
                                 "--threads 2 --raw-seconds 0 --note 'cli test' -o " +
                                 q(out));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    for (const char* h :
         {"scene", "strategy", "spp", "seconds", "Msamples/s", "Mrays/s", "relMSE", "efficiency"})
        EXPECT_NE(r.output.find(h), std::string::npos) << h << "\n" << r.output;
    EXPECT_NE(r.output.find("tiny_box"), std::string::npos) << r.output;

    std::ifstream f(out);
    const nlohmann::json j = nlohmann::json::parse(f);
    for (const char* k : {"nproc", "cpu_model", "date", "load_average_start"})
        EXPECT_TRUE(j["machine"].contains(k)) << k;
    EXPECT_EQ(j["machine"]["note"], "cli test");
    EXPECT_EQ(j["settings"]["spp"], 2);
    EXPECT_EQ(j["settings"]["threads"], 2);
    EXPECT_GT(j["peak_rss_mb"].get<double>(), 0);
    ASSERT_EQ(j["scenes"].size(), 1u);
    const nlohmann::json& s = j["scenes"][0];
    EXPECT_EQ(s["name"], "tiny_box");
    EXPECT_EQ(s["width"], 12);
    EXPECT_EQ(s["height"], 8);
    EXPECT_EQ(s["triangles"], 4);
    EXPECT_GE(s["build_seconds"].get<double>(), 0);
    EXPECT_GT(s["raw_embree_mrays_per_second"].get<double>(), 0);
    ASSERT_EQ(s["strategies"].size(), 2u);
    EXPECT_EQ(s["strategies"][0]["name"], "cosine");
    EXPECT_EQ(s["strategies"][1]["name"], "mis");
    for (const nlohmann::json& st : s["strategies"]) {
        for (const char* k : {"name", "spp", "seconds", "msamples_per_second", "mrays_per_second",
                              "relmse", "efficiency", "efficiency_ratio", "raw_ratio",
                              "replay_mrays_per_second", "replay_ratio", "replay_shadow_share"})
            EXPECT_TRUE(st.contains(k)) << k;
        EXPECT_EQ(st["spp"], 2);
        EXPECT_GT(st["replay_rays"].get<uint64_t>(), 0u);
        EXPECT_GT(st["replay_mrays_per_second"].get<double>(), 0);
        EXPECT_GE(st["relmse"].get<double>(), 0);
        EXPECT_GT(st["mrays_per_second"].get<double>(), 0);
    }
    // The levers: ratios of renders made in this run (their values are timings: not tested).
    const nlohmann::json& l = s["levers"];
    for (const char* k :
         {"specialized_speedup", "thread_scaling", "adaptive_gain", "independent_relmse",
          "adaptive_relmse", "adaptive_target", "rr_gain", "rr_relmse", "rr_seconds", "light_gain",
          "area_light_relmse", "area_light_seconds"})
        EXPECT_TRUE(l[k].is_number()) << k << " in " << l.dump();
    EXPECT_EQ(l["spp"], 2);
    EXPECT_EQ(l["rr_depth"], 3);
    // The wavefront lever: its ratio, or the reason it fell back, never both or neither.
    EXPECT_NE(l["wavefront_speedup"].is_number(), l["wavefront_fallback"].is_string()) << l.dump();
    EXPECT_EQ(l["wavefront_speedup"].is_number(), l["wavefront_thread_scaling"].is_number());
    if (l["wavefront_thread_scaling"].is_number()) {
        EXPECT_GT(l["wavefront_thread_scaling"].get<double>(), 0.0);
    }
    // The wavefront kernel takes sobol wherever it takes independent samples.
    EXPECT_EQ(l["wavefront_speedup"].is_number(), l["wavefront_sobol_gain"].is_number());
    if (l["wavefront_sobol_gain"].is_number()) {
        EXPECT_GT(l["wavefront_sobol_gain"].get<double>(), 0.0);
        EXPECT_GE(l["wavefront_sobol_relmse"].get<double>(), 0.0);
    }
    if (l["wavefront_fallback"].is_string()) {
        EXPECT_FALSE(l["wavefront_fallback"].get<std::string>().empty());
    }
    EXPECT_NE(r.output.find("levers (mis)"), std::string::npos) << r.output;
}

TEST(BenchCli, BadSuiteExitsWithTwo) {
    const auto out = scratch("bench_bad.json");
    RunResult r =
        run_mist("bench --suite " + q(scratch("no_such_suite")) + " --spp 1 -o " + q(out));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("--suite"), std::string::npos) << r.output;

    const auto empty = scratch("bench_empty_suite");
    std::filesystem::create_directories(empty);
    r = run_mist("bench --suite " + q(empty) + " --spp 1 -o " + q(out));
    EXPECT_EQ(r.exit_code, 2) << r.output;

    r = run_mist("bench --suite " + q(tiny_suite()) + " --strategies cosin --spp 1 -o " + q(out));
    EXPECT_EQ(r.exit_code, 2) << r.output;
}

}  // namespace
}  // namespace mist::test
