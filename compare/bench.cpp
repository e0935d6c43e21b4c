#include "compare/bench.h"

#include <embree3/rtcore_config.h>
#include <sys/resource.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <thread>

#include "compare/bench_levers.h"
#include "compare/raw_throughput.h"
#include "formats/diagnostics.h"
#include "formats/scene_loader.h"
#include "renderer/render.h"
#include "renderer/scene/scene.h"

namespace mist {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string cpu_model() {
    std::ifstream f("/proc/cpuinfo");
    std::string line;
    while (std::getline(f, line)) {
        if (line.rfind("model name", 0) != 0) continue;
        const size_t colon = line.find(':');
        if (colon == std::string::npos) continue;
        std::string v = line.substr(colon + 1);
        v.erase(0, v.find_first_not_of(' '));
        return v;
    }
    return "unknown";
}

nlohmann::json load_average() {
    double l[3] = {0, 0, 0};
    if (getloadavg(l, 3) != 3) return nullptr;
    return nlohmann::json::array({l[0], l[1], l[2]});
}

std::string utc_now() {
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return buf;
}

/// One pass of the strategy's own rays, recorded on a spread-out subset of tiles so that about
/// kReplayPaths paths are kept (a few tens of MB of rays), then traced again (ray_log.h).
RayReplayResult replay_strategy_rays(const Scene& scene, const RenderSettings& settings,
                                     double min_seconds) {
    constexpr uint64_t kReplayPaths = 1u << 16;
    const uint64_t pixels = uint64_t(scene.camera.width) * uint64_t(scene.camera.height);
    const uint32_t spp = uint32_t(std::clamp<uint64_t>(kReplayPaths / pixels, 1, 16));
    PassRayLogs logs;
    logs.tile_stride = int(std::max<uint64_t>(1, pixels * spp / kReplayPaths));
    record_pass_rays(scene, settings, 0, spp, logs);
    return replay_rays(scene, logs, min_seconds);
}

BenchScene bench_scene(const BenchRequest& req, const std::filesystem::path& file) {
    BenchScene out;
    out.name = file.stem().string();
    out.file = file.filename().string();

    auto t0 = Clock::now();
    LoadedScene loaded = load_scene_file(file);
    out.load_seconds = since(t0);

    ComparisonRequest creq;
    apply_settings(creq.base, loaded.settings);
    creq.base.seed = req.seed;
    creq.strategies = req.strategies;
    creq.budget = req.budget;
    creq.reference.kind = ReferenceSpec::Kind::Render;
    creq.reference.spp = req.reference_spp;
    creq.threads = 0;  // the caller's arena

    // The raw measurement builds the scene itself, which also times the build; the scene is
    // kept for the levers.
    std::unique_ptr<Scene> scene;
    {
        t0 = Clock::now();
        try {
            scene = build_scene(loaded.scene);
        } catch (const std::invalid_argument& e) {
            throw InputError(file.string(), e.what());
        }
        out.build_seconds = since(t0);
        out.width = scene->camera.width;
        out.height = scene->camera.height;
        out.triangles = scene->features.triangle_count;
        RawThroughputSettings rs;
        rs.min_seconds = req.raw_seconds;
        rs.seed = req.seed;
        const RawThroughputResult raw = measure_raw_throughput(*scene, rs);
        out.raw_embree_mrays_per_second = raw.mrays_per_second();
        out.raw_embree_camera_mrays_per_second = raw.camera_mrays_per_second();
        out.raw_embree_bounce_mrays_per_second = raw.bounce_mrays_per_second();
        out.raw_embree_camera_packet_mrays_per_second = raw.camera_packet_mrays_per_second();
        out.raw_embree_rays = raw.camera_rays + raw.bounce_rays;
    }

    creq.scene = std::move(loaded.scene);
    const ComparisonResult r = run_comparison(creq);
    out.reference_spp = r.reference.spp;
    out.reference_seconds = r.reference.seconds;
    for (const StrategyResult& s : r.strategies) {
        BenchStrategy b;
        b.name = s.strategy.name;
        b.spp = s.render.spp_done;
        b.seconds = s.render.seconds;
        b.samples = s.render.stats.samples;
        b.rays = s.render.stats.rays;
        const double secs = std::max(b.seconds, 1e-9);
        b.msamples_per_second = 1e-6 * double(b.samples) / secs;
        b.mrays_per_second = 1e-6 * double(b.rays) / secs;
        b.relmse = s.metrics.relmse;
        b.efficiency = s.efficiency;
        b.efficiency_ratio = s.efficiency_ratio;
        b.raw_ratio = out.raw_embree_mrays_per_second > 0
                          ? b.mrays_per_second / out.raw_embree_mrays_per_second
                          : 0;
        const RayReplayResult replay = replay_strategy_rays(*scene, s.settings, req.raw_seconds);
        b.replay_rays = replay.rays;
        b.replay_shadow_share =
            replay.rays ? double(replay.occlusion_rays) / double(replay.rays) : 0;
        b.replay_mrays_per_second = replay.mrays_per_second();
        b.replay_ratio =
            b.replay_mrays_per_second > 0 ? b.mrays_per_second / b.replay_mrays_per_second : 0;
        if (s.consistency) b.consistency_share = s.consistency->share();
        b.biased = s.consistency && s.consistency->biased();
        out.strategies.push_back(std::move(b));
    }
    if (req.levers && r.reference.present()) {
        RenderSettings mis = creq.base;
        apply_settings(mis, strategy_preset("mis")->overrides);
        out.levers =
            measure_levers(*scene, mis, r.reference.film, req.budget.spp > 0 ? req.budget.spp : 64);
    }
    out.peak_rss_mb = scene_peak_rss_mb();
    return out;
}

/// Linux: writing 5 to /proc/self/clear_refs resets the peak RSS (VmHWM) to the current RSS,
/// so that each scene's own peak can be read back from /proc/self/status.
void reset_peak_rss() {
    std::ofstream("/proc/self/clear_refs") << "5";
}

}  // namespace

double scene_peak_rss_mb() {
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind("VmHWM:", 0) == 0) return std::atof(line.c_str() + 6) / 1024.0;  // kB
    return peak_rss_mb();
}

double peak_rss_mb() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) / 1024.0;  // kilobytes on Linux
}

std::vector<std::filesystem::path> bench_suite_files(const std::filesystem::path& suite) {
    std::error_code ec;
    if (!std::filesystem::is_directory(suite, ec))
        throw InputError("--suite", "'" + suite.string() + "' is not a folder");
    std::vector<std::filesystem::path> files;
    for (const auto& e : std::filesystem::directory_iterator(suite, ec)) {
        const std::string ext = e.path().extension().string();
        if (e.is_regular_file() && (ext == ".test" || ext == ".json")) files.push_back(e.path());
    }
    if (ec) throw InputError("--suite", "cannot read '" + suite.string() + "': " + ec.message());
    if (files.empty())
        throw InputError("--suite", "no .test or .json scenes in '" + suite.string() + "'");
    std::sort(files.begin(), files.end());
    return files;
}

BenchResult run_bench(const BenchRequest& req,
                      const std::function<void(size_t, size_t, const std::string&)>& on_scene) {
    if ((req.budget.spp > 0) == (req.budget.seconds > 0))
        throw InputError("budget", "give exactly one of spp and seconds");
    if (req.strategies.empty()) throw InputError("--strategies", "no strategies given");
    if (req.reference_spp == 0) throw InputError("--reference-spp", "must be >= 1");
    const std::vector<std::filesystem::path> files = bench_suite_files(req.suite);

    BenchResult result;
    const int threads = req.threads > 0 ? req.threads : tbb::this_task_arena::max_concurrency();
    result.machine = {{"nproc", std::thread::hardware_concurrency()},
                      {"cpu_model", cpu_model()},
                      {"date", utc_now()},
                      {"load_average_start", load_average()},
                      {"embree", RTC_VERSION_STRING}};
    if (!req.note.empty()) result.machine["note"] = req.note;
    std::vector<std::string> names;
    for (const Strategy& s : req.strategies) names.push_back(s.name);
    result.settings = {
        {"suite", req.suite.string()},        {"strategies", names},         {"threads", threads},
        {"reference_spp", req.reference_spp}, {"reference_strategy", "mis"}, {"seed", req.seed},
        {"raw_seconds", req.raw_seconds}};
    if (req.budget.spp > 0)
        result.settings["spp"] = req.budget.spp;
    else
        result.settings["seconds"] = req.budget.seconds;

    const auto t0 = Clock::now();
    tbb::task_arena arena(threads);
    arena.execute([&] {
        for (size_t i = 0; i < files.size(); ++i) {
            if (on_scene) on_scene(i, files.size(), files[i].stem().string());
            reset_peak_rss();
            result.scenes.push_back(bench_scene(req, files[i]));
        }
    });
    result.seconds = since(t0);
    result.machine["load_average_end"] = load_average();
    result.peak_rss_mb = peak_rss_mb();
    return result;
}

nlohmann::json bench_results_json(const BenchResult& r) {
    nlohmann::json scenes = nlohmann::json::array();
    for (const BenchScene& s : r.scenes) {
        nlohmann::json strategies = nlohmann::json::array();
        for (const BenchStrategy& b : s.strategies)
            strategies.push_back({{"name", b.name},
                                  {"spp", b.spp},
                                  {"seconds", b.seconds},
                                  {"samples", b.samples},
                                  {"rays", b.rays},
                                  {"msamples_per_second", b.msamples_per_second},
                                  {"mrays_per_second", b.mrays_per_second},
                                  {"relmse", b.relmse},
                                  {"efficiency", b.efficiency},
                                  {"efficiency_ratio", b.efficiency_ratio},
                                  {"raw_ratio", b.raw_ratio},
                                  {"replay_rays", b.replay_rays},
                                  {"replay_shadow_share", b.replay_shadow_share},
                                  {"replay_mrays_per_second", b.replay_mrays_per_second},
                                  {"replay_ratio", b.replay_ratio},
                                  {"consistency_share", b.consistency_share},
                                  {"biased", b.biased}});
        scenes.push_back(
            {{"name", s.name},
             {"file", s.file},
             {"width", s.width},
             {"height", s.height},
             {"triangles", s.triangles},
             {"load_seconds", s.load_seconds},
             {"build_seconds", s.build_seconds},
             {"reference_spp", s.reference_spp},
             {"reference_seconds", s.reference_seconds},
             {"raw_embree_mrays_per_second", s.raw_embree_mrays_per_second},
             {"raw_embree_camera_mrays_per_second", s.raw_embree_camera_mrays_per_second},
             {"raw_embree_bounce_mrays_per_second", s.raw_embree_bounce_mrays_per_second},
             {"raw_embree_camera_packet_mrays_per_second",
              s.raw_embree_camera_packet_mrays_per_second},
             {"raw_embree_rays_per_pass", s.raw_embree_rays},
             {"peak_rss_mb", s.peak_rss_mb},
             {"strategies", strategies}});
        if (s.levers) scenes.back()["levers"] = levers_json(*s.levers);
    }
    return {{"machine", r.machine},
            {"settings", r.settings},
            {"scenes", scenes},
            {"seconds", r.seconds},
            {"peak_rss_mb", r.peak_rss_mb}};
}

nlohmann::json levers_json(const BenchLevers& l) {
    nlohmann::json j = {{"spp", l.spp},
                        {"threads", l.threads},
                        {"general_seconds", l.general_seconds},
                        {"specialized_seconds", l.specialized_seconds},
                        {"specialized_speedup", l.specialized_speedup},
                        {"one_thread_seconds", l.one_thread_seconds},
                        {"thread_scaling", l.thread_scaling},
                        {"independent_relmse", l.independent_relmse},
                        {"sobol_relmse", nullptr},
                        {"sobol_gain", nullptr},
                        {"adaptive_target", l.adaptive_target},
                        {"adaptive_relmse", l.adaptive_relmse},
                        {"adaptive_gain", l.adaptive_gain},
                        {"adaptive_mean_spp", l.adaptive_mean_spp},
                        {"rr_depth", l.rr_depth},
                        {"rr_seconds", l.rr_seconds},
                        {"rr_relmse", l.rr_relmse},
                        {"rr_gain", l.rr_gain},
                        {"area_light_seconds", l.area_light_seconds},
                        {"area_light_relmse", l.area_light_relmse},
                        {"light_gain", l.light_gain},
                        {"wavefront_seconds", nullptr},
                        {"wavefront_relmse", nullptr},
                        {"wavefront_speedup", nullptr},
                        {"wavefront_one_thread_seconds", nullptr},
                        {"wavefront_thread_scaling", nullptr},
                        {"wavefront_sobol_seconds", nullptr},
                        {"wavefront_sobol_relmse", nullptr},
                        {"wavefront_sobol_gain", nullptr},
                        {"wavefront_fallback", nullptr}};
    if (l.sobol_relmse) j["sobol_relmse"] = *l.sobol_relmse, j["sobol_gain"] = *l.sobol_gain;
    if (l.wavefront_speedup) {
        j["wavefront_seconds"] = *l.wavefront_seconds;
        j["wavefront_relmse"] = *l.wavefront_relmse;
        j["wavefront_speedup"] = *l.wavefront_speedup;
        j["wavefront_one_thread_seconds"] = *l.wavefront_one_thread_seconds;
        j["wavefront_thread_scaling"] = *l.wavefront_thread_scaling;
        if (l.wavefront_sobol_gain) {
            j["wavefront_sobol_seconds"] = *l.wavefront_sobol_seconds;
            j["wavefront_sobol_relmse"] = *l.wavefront_sobol_relmse;
            j["wavefront_sobol_gain"] = *l.wavefront_sobol_gain;
        }
    } else {
        j["wavefront_fallback"] = l.wavefront_fallback;
    }
    return j;
}

std::string bench_table(const BenchResult& r) {
    std::string out;
    char line[256];
    std::snprintf(line, sizeof line, "%-16s %-12s %6s %8s %11s %8s %10s %11s %11s %6s %8s %7s\n",
                  "scene", "strategy", "spp", "seconds", "Msamples/s", "Mrays/s", "relMSE",
                  "efficiency", "raw Mrays/s", "/raw", "replay", "/replay");
    out += line;
    size_t runs = 0, biased = 0;
    for (const BenchScene& s : r.scenes)
        for (const BenchStrategy& b : s.strategies) {
            std::snprintf(
                line, sizeof line,
                "%-16s %-12s %6u %8.3f %11.3f %8.3f %10.4g %11.4g %11.2f %6.2f %8.2f %7.2f\n",
                s.name.c_str(), b.name.c_str(), b.spp, b.seconds, b.msamples_per_second,
                b.mrays_per_second, b.relmse, b.efficiency, s.raw_embree_mrays_per_second,
                b.raw_ratio, b.replay_mrays_per_second, b.replay_ratio);
            out += line;
            ++runs;
            biased += b.biased;
        }
    out +=
        "(raw: camera + one cosine bounce ray through rtcIntersect1; replay: the strategy's own "
        "rays, shadow rays included, traced again with nothing else; /: mist's Mrays/s over it)\n";
    if (biased > 0) {
        std::snprintf(line, sizeof line,
                      "note: the consistency check flags %zu of %zu runs as biased "
                      "(consistency_share and biased in "
                      "the results file)\n",
                      biased, runs);
        out += line;
    }
    bool any_levers = false;
    for (const BenchScene& s : r.scenes) any_levers = any_levers || s.levers.has_value();
    if (!any_levers) return out;
    std::snprintf(line, sizeof line,
                  "\n%-16s %6s %11s %8s %10s %10s %10s %10s %10s %12s %11s %10s %8s\n",
                  "levers (mis)", "spp", "specialized", "threads", "sobol", "adaptive", "late RR",
                  "near light", "wavefront", "threads (wf)", "sobol (wf)", "/raw (mis)", "RSS MB");
    out += line;
    for (const BenchScene& s : r.scenes) {
        if (!s.levers) continue;
        const BenchLevers& l = *s.levers;
        char sobol[32] = "-", wavefront[32] = "-", wavefront_threads[32] = "-";
        char wavefront_sobol[32] = "-";
        if (l.sobol_gain) std::snprintf(sobol, sizeof sobol, "%.2fx", *l.sobol_gain);
        if (l.wavefront_sobol_gain)
            std::snprintf(wavefront_sobol, sizeof wavefront_sobol, "%.2fx",
                          *l.wavefront_sobol_gain);
        if (l.wavefront_speedup) {
            std::snprintf(wavefront, sizeof wavefront, "%.2fx", *l.wavefront_speedup);
            std::snprintf(wavefront_threads, sizeof wavefront_threads, "%.2fx",
                          *l.wavefront_thread_scaling);
        }
        double raw = 0;
        for (const BenchStrategy& b : s.strategies)
            if (b.name == "mis") raw = b.raw_ratio;
        std::snprintf(line, sizeof line,
                      "%-16s %6u %10.2fx %7.2fx %10s %9.2fx %9.2fx %9.2fx %10s %12s %11s %10.2f "
                      "%8.0f\n",
                      s.name.c_str(), l.spp, l.specialized_speedup, l.thread_scaling, sobol,
                      l.adaptive_gain, l.rr_gain, l.light_gain, wavefront, wavefront_threads,
                      wavefront_sobol, raw, s.peak_rss_mb);
        out += line;
    }
    out +=
        "(specialized: general kernel seconds / specialised; threads: 1 thread / all, specialised "
        "kernel; sobol: "
        "relMSE independent / sobol at equal spp; adaptive: relMSE uniform / adaptive at equal "
        "time; late RR: efficiency with rr_depth 3 / rr_depth 0 at equal spp; near light: "
        "efficiency with quad_light_sampling auto / area at equal spp; wavefront: specialised "
        "kernel seconds / kernel=wavefront at equal spp, - where it falls back; threads (wf): 1 "
        "thread / all, wavefront kernel; sobol (wf): efficiency with sobol / independent at "
        "equal spp, wavefront kernel; /raw (mis): the mis row's, with the run's kernel)\n";
    return out;
}

}  // namespace mist
