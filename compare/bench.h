#pragma once
// The benchmark of run time against error (`mist bench`): every scene of a suite
// folder rendered under each strategy by run_comparison (compare/comparison.h) at one budget and
// measured against a rendered reference, plus raw Embree throughput on each scene
// (compare/raw_throughput.h), so that the renderer's rays/s is a visible share of it.
//
// What the numbers are:
//   msamples_per_second = camera samples taken / seconds / 1e6 (seconds = the strategy's render)
//   mrays_per_second    = every ray the renderer traced (camera, bounce and shadow rays; shadow
//                         rays use rtcOccluded1) / seconds / 1e6
//   raw_embree_mrays_per_second = camera + cosine bounce rays through rtcIntersect1 alone
//   raw_ratio           = mrays_per_second / raw_embree_mrays_per_second
//   replay_mrays_per_second = the strategy's own rays (recorded from one pass of it, on a
//                         spread-out subset of its tiles; ray_log.h) traced again with
//                         rtcIntersect1 / rtcOccluded1 and nothing else
//   replay_ratio        = mrays_per_second / replay_mrays_per_second: the renderer's share of
//                         the hardware limit on exactly its ray distribution
//   relmse, efficiency, efficiency_ratio: as in compare/comparison.h (efficiency_ratio is to the
//                         best strategy on the same scene; efficiency is not comparable across
//                         scenes)
//   peak_rss_mb         = per scene: that scene's own peak RSS (VmHWM after resetting it through
//                         /proc/self/clear_refs); for the run: getrusage ru_maxrss
//   levers              = the ratios of compare/bench_levers.h (kernel, threads, sampler, adaptive)
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "compare/bench_levers.h"
#include "compare/comparison.h"

namespace mist {

struct BenchRequest {
    std::filesystem::path suite;
    std::vector<Strategy> strategies;
    ComparisonBudget budget;
    uint32_t reference_spp = 1024;
    int threads = 0;  ///< > 0: arena of this many threads; 0: all cores
    uint64_t seed = 0;
    double raw_seconds = 2.0;  ///< minimum tracing time of the raw Embree measurement per scene
    std::string note;          ///< free text stored as machine.note (e.g. "measured under load")
    bool levers = true;        ///< also measure compare/bench_levers.h's ratios on every scene
};

struct BenchStrategy {
    std::string name;
    uint32_t spp = 0;
    double seconds = 0;
    uint64_t samples = 0, rays = 0;
    double msamples_per_second = 0, mrays_per_second = 0;
    double relmse = 0, efficiency = 0, efficiency_ratio = 0, raw_ratio = 0;
    double replay_mrays_per_second = 0, replay_ratio = 0;
    uint64_t replay_rays = 0;        ///< rays recorded (one replay pass)
    double replay_shadow_share = 0;  ///< of them, rtcOccluded1 rays
    double consistency_share = 1;    ///< share of pixels passing the Z-test against the reference
    bool biased = false;             ///< failed the consistency check against the reference
};

struct BenchScene {
    std::string name;  ///< the file's stem
    std::string file;
    int width = 0, height = 0;
    size_t triangles = 0;  ///< mesh triangles (spheres and quad lights are not counted)
    double load_seconds = 0, build_seconds = 0;
    uint32_t reference_spp = 0;
    double reference_seconds = 0;
    double raw_embree_mrays_per_second = 0;
    double raw_embree_camera_mrays_per_second = 0, raw_embree_bounce_mrays_per_second = 0;
    /// The same camera rays in 8-ray packets (rtcIntersect8), as the renderer traces them.
    double raw_embree_camera_packet_mrays_per_second = 0;
    uint64_t raw_embree_rays = 0;  ///< rays per pass
    std::vector<BenchStrategy> strategies;
    double peak_rss_mb = 0;  ///< this scene's own peak (VmHWM, reset before the scene)
    std::optional<BenchLevers> levers;
};

struct BenchResult {
    nlohmann::json machine;
    nlohmann::json settings;
    std::vector<BenchScene> scenes;
    double seconds = 0;  ///< the whole run
    double peak_rss_mb = 0;
};

/// The scene files (.test, .json) directly in `suite`, sorted by name. Throws InputError
/// located "--suite" if it is not a folder or holds no scene.
std::vector<std::filesystem::path> bench_suite_files(const std::filesystem::path& suite);

/// `on_scene(index, count, name)` is called before each scene starts.
BenchResult run_bench(const BenchRequest& request,
                      const std::function<void(size_t, size_t, const std::string&)>& on_scene = {});

/// results.json: {"machine", "settings", "scenes": [...], "seconds", "peak_rss_mb"}.
nlohmann::json bench_results_json(const BenchResult& result);

/// The one table: scene, strategy, spp, seconds, Msamples/s, Mrays/s, relMSE, efficiency, and
/// the raw Embree Mrays/s and ratio.
std::string bench_table(const BenchResult& result);

/// The process's peak resident set size in MB (getrusage).
double peak_rss_mb();
/// The peak RSS since it was last reset (VmHWM of /proc/self/status), in MB.
double scene_peak_rss_mb();
/// levers as results.json holds them.
nlohmann::json levers_json(const BenchLevers& levers);

}  // namespace mist
