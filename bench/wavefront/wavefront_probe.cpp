// mist_wavefront_probe: how close to Embree alone does the wavefront path tracer with 8-wide
// shading come, on the scenes it can render? It renders one scene with
// mist's specialised kernel and with the wavefront kernel (renderer/wavefront/), in
// alternated runs on the same threads; records a stretch of each one's rays and traces them
// again with Embree alone (replay_rays, every ray one by one with rtcIntersect1 /
// rtcOccluded1); checks that the two images agree within their estimated noise (Z-tests per
// 16x16 tile and over the whole image, per channel, Bonferroni-corrected); and prints rays/s
// and its ratios to the replay and to mist bench's raw figure for both. A benchmark, not a
// test: see bench/wavefront/README.md.
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <string>
#include <vector>

#include "compare/comparison.h"
#include "compare/raw_throughput.h"
#include "formats/scene_loader.h"
#include "formats/settings.h"
#include "renderer/render.h"
#include "renderer/wavefront/wavefront_render.h"

#include <nlohmann/json.hpp>

namespace {

using Clock = std::chrono::steady_clock;

struct Options {
    std::string scene;
    int spp = 64;
    int threads = 0;
    int repeats = 3;
    uint64_t seed = 0;
    bool single_rays = false;
    double min_seconds = 1.0;  ///< of each replay and of the raw figure
    double alpha = 0.01;       ///< family-wise false-alarm rate of the image comparison
    std::string json;          ///< where to write the results as JSON, if anywhere
};

struct RunResult {
    double seconds = 0;
    uint64_t rays = 0, samples = 0;
};

/// One render of samples [0, spp) with the wavefront kernel.
RunResult render_wavefront(const mist::Scene& scene, const mist::RenderSettings& s, uint32_t spp,
                           mist::Film& film, const mist::WavefrontOptions& options) {
    film = mist::Film(scene.camera.width, scene.camera.height, false);
    const auto t0 = Clock::now();
    const mist::PassStats stats =
        mist::render_pass_wavefront(scene, s, film, 0, spp, nullptr, nullptr, nullptr, options);
    return {std::chrono::duration<double>(Clock::now() - t0).count(), stats.rays, stats.samples};
}

RunResult render_mist(const mist::Scene& scene, const mist::RenderSettings& s, uint32_t spp,
                      mist::Film& film) {
    film = mist::Film(scene.camera.width, scene.camera.height, false);
    const auto t0 = Clock::now();
    const mist::PassStats stats = mist::render_pass(scene, s, film, 0, spp);
    return {std::chrono::duration<double>(Clock::now() - t0).count(), stats.rays, stats.samples};
}

/// mist's recorded rays with its camera-ray packets turned into single coherent rays, so that
/// both kernels' rays are replayed with the same calls (rtcIntersect1 / rtcOccluded1).
void unpack_camera_packets(mist::PassRayLogs& logs) {
    for (mist::RayLog& t : logs.tiles)
        for (mist::LoggedRayKind& k : t.kinds)
            if (k == mist::LoggedRayKind::PacketStart || k == mist::LoggedRayKind::PacketLane)
                k = mist::LoggedRayKind::ClosestCoherent;
}

/// The same rays in the order of `lanes` paths traced side by side: ray k of each of paths
/// 0 .. lanes-1, then ray k + 1 of each, and so on (a path starts at its camera ray), which
/// is near the order the 8-wide kernel traces them in.
mist::PassRayLogs interleave_paths(const mist::PassRayLogs& logs, size_t lanes) {
    mist::PassRayLogs out;
    out.tile_stride = logs.tile_stride;
    for (const mist::RayLog& t : logs.tiles) {
        std::vector<std::vector<size_t>> paths;
        for (size_t i = 0; i < t.rays.size(); ++i) {
            if (paths.empty() || t.kinds[i] == mist::LoggedRayKind::ClosestCoherent)
                paths.emplace_back();
            paths.back().push_back(i);
        }
        mist::RayLog& log = out.tiles.emplace_back();
        for (size_t g = 0; g < paths.size(); g += lanes) {
            const size_t end = std::min(g + lanes, paths.size());
            for (size_t step = 0;; ++step) {
                bool any = false;
                for (size_t p = g; p < end; ++p) {
                    if (step >= paths[p].size()) continue;
                    log.add(t.rays[paths[p][step]], t.kinds[paths[p][step]]);
                    any = true;
                }
                if (!any) break;
            }
        }
    }
    return out;
}

/// Largest |Z| of the difference of the two images' means, with the variance each film
/// estimates, over the tests: per 16x16 tile and channel (local errors), and over the whole
/// image per channel (small errors everywhere, which no single tile shows).
struct Agreement {
    double max_abs_z = 0;
    int tests = 0;
    double whole_z[3] = {};  ///< signed, wavefront minus mist, per channel
};
Agreement compare_images(const mist::Film& a, const mist::Film& b) {
    Agreement out;
    const int w = a.width(), h = a.height();
    auto test = [&](int x0, int y0, int x1, int y1, int c) {
        double ma = 0, mb = 0, va = 0, vb = 0;
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) {
                const mist::PixelStats& pa = a.pixel(x, y);
                const mist::PixelStats& pb = b.pixel(x, y);
                ma += pa.mean[c], va += pa.variance_of_mean()[c];
                mb += pb.mean[c], vb += pb.variance_of_mean()[c];
            }
        if (va + vb <= 0) return 0.0;  // both black: nothing to test
        const double z = (mb - ma) / std::sqrt(va + vb);
        out.max_abs_z = std::max(out.max_abs_z, std::abs(z));
        ++out.tests;
        return z;
    };
    for (int c = 0; c < 3; ++c) {
        for (int ty = 0; ty < h; ty += 16)
            for (int tx = 0; tx < w; tx += 16)
                test(tx, ty, std::min(tx + 16, w), std::min(ty + 16, h), c);
        out.whole_z[c] = test(0, 0, w, h, c);
    }
    return out;
}

int usage() {
    std::fprintf(
        stderr,
        "usage: mist_wavefront_probe SCENE.test [--spp N (>= 2)] [--threads N] [--repeats N] "
        "[--seed N] [--single-rays] [--min-seconds S] [--alpha A] [--json FILE]\n");
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    Options opt;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&](int& out, int min = 1) {
            if (i + 1 >= argc) return false;
            try {
                size_t used = 0;
                out = std::stoi(argv[++i], &used);
                if (argv[i][used] != '\0') return false;
            } catch (const std::exception&) {
                return false;
            }
            return out >= min;
        };
        // The next argument as a real number, whole (no trailing characters).
        auto real = [&](double& out) {
            if (i + 1 >= argc) return false;
            try {
                size_t used = 0;
                out = std::stod(argv[++i], &used);
                return argv[i][used] == '\0';
            } catch (const std::exception&) {
                return false;
            }
        };
        if (a == "--spp") {
            // At least 2: the image comparison needs each pixel's variance.
            if (!value(opt.spp, 2)) return usage();
        } else if (a == "--threads") {
            if (!value(opt.threads)) return usage();
        } else if (a == "--repeats") {
            if (!value(opt.repeats)) return usage();
        } else if (a == "--seed") {
            int seed = 0;
            if (!value(seed, 0)) return usage();
            opt.seed = uint64_t(seed);
        } else if (a == "--min-seconds") {
            if (!real(opt.min_seconds) || !(opt.min_seconds >= 0 && opt.min_seconds <= 1e4))
                return usage();
        } else if (a == "--alpha") {
            if (!real(opt.alpha) || !(opt.alpha > 0 && opt.alpha < 1)) return usage();
        } else if (a == "--json") {
            if (i + 1 >= argc) return usage();
            opt.json = argv[++i];
        } else if (a == "--single-rays") {
            opt.single_rays = true;
        } else if (opt.scene.empty() && !a.empty() && a[0] != '-') {
            opt.scene = a;
        } else {
            return usage();
        }
    }
    if (opt.scene.empty()) return usage();
    if (!mist::wavefront_available()) {
        std::fprintf(stderr, "mist_wavefront_probe: this CPU has no AVX2 and FMA\n");
        return 3;
    }

    std::unique_ptr<mist::Scene> scene;
    mist::RenderSettings settings;
    try {
        const mist::LoadedScene loaded = mist::load_scene_file(opt.scene);
        mist::apply_settings(settings, loaded.settings);
        settings.seed = opt.seed;
        scene = mist::build_scene(loaded.scene);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
    }
    if (const std::string why = mist::wavefront_fallback_reason(*scene, settings); !why.empty()) {
        std::fprintf(stderr, "%s: the 8-wide kernel cannot render it: %s\n", opt.scene.c_str(),
                     why.c_str());
        return 2;
    }
    // mist's side runs its own specialised kernel whatever the scene's settings ask for.
    settings.kernel = mist::KernelChoice::Specialized;
    mist::WavefrontOptions options;
    options.single_rays = opt.single_rays;
    const int threads = opt.threads > 0 ? opt.threads : tbb::this_task_arena::max_concurrency();
    tbb::task_arena arena(threads);

    mist::Film mist_film, wf_film;
    RunResult best_mist, best_wf;
    best_mist.seconds = best_wf.seconds = 1e300;
    arena.execute([&] {
        for (int r = 0; r < opt.repeats; ++r) {
            const RunResult m = render_mist(*scene, settings, uint32_t(opt.spp), mist_film);
            if (m.seconds < best_mist.seconds) best_mist = m;
            const RunResult w =
                render_wavefront(*scene, settings, uint32_t(opt.spp), wf_film, options);
            if (w.seconds < best_wf.seconds) best_wf = w;
        }
    });

    // Replays: about 2^16 paths of each kernel, spread over the image's tiles.
    const uint64_t pixels = uint64_t(scene->camera.width) * uint64_t(scene->camera.height);
    const uint32_t record_spp = uint32_t(std::clamp<uint64_t>((1u << 16) / pixels, 1, 16));
    const int stride = int(std::max<uint64_t>(1, pixels * record_spp / (1u << 16)));
    mist::RayReplayResult replay_mist, replay_wf, replay_interleaved;
    mist::RawThroughputResult raw;
    arena.execute([&] {
        mist::PassRayLogs logs;
        logs.tile_stride = stride;
        mist::record_pass_rays(*scene, settings, 0, record_spp, logs);
        unpack_camera_packets(logs);
        replay_mist = mist::replay_rays(*scene, logs, opt.min_seconds);
        replay_interleaved = mist::replay_rays(*scene, interleave_paths(logs, 8), opt.min_seconds);
        mist::PassRayLogs wf_logs;
        wf_logs.tile_stride = stride;
        mist::Film scratch(scene->camera.width, scene->camera.height, false);
        mist::render_pass_wavefront(*scene, settings, scratch, 0, record_spp, nullptr, nullptr,
                                    &wf_logs, options);
        replay_wf = mist::replay_rays(*scene, wf_logs, opt.min_seconds);
        mist::RawThroughputSettings raw_settings;
        raw_settings.seed = opt.seed;
        raw_settings.min_seconds = opt.min_seconds;
        raw = mist::measure_raw_throughput(*scene, raw_settings);
    });

    const Agreement agree = compare_images(mist_film, wf_film);
    const double critical = mist::normal_critical_value(opt.alpha / std::max(agree.tests, 1));
    auto mrays = [](const RunResult& r) { return 1e-6 * double(r.rays) / r.seconds; };
    std::printf("%s: %dx%d, %d spp, %d threads, fastest of %d alternated runs\n", opt.scene.c_str(),
                scene->camera.width, scene->camera.height, opt.spp, threads, opt.repeats);
    const double raw_mrays = raw.mrays_per_second();
    std::printf("%-8s %8s %9s %8s %8s %8s %8s %6s %8s\n", "kernel", "seconds", "rays/path",
                "Mrays/s", "replay", "/replay", "raw", "/raw", "speedup");
    auto row = [&](const char* name, const RunResult& r, const mist::RayReplayResult& replay) {
        std::printf("%-8s %8.3f %9.2f %8.2f %8.2f %8.2f %8.2f %6.2f %7.2fx\n", name, r.seconds,
                    double(r.rays) / double(r.samples), mrays(r), replay.mrays_per_second(),
                    mrays(r) / replay.mrays_per_second(), raw_mrays, mrays(r) / raw_mrays,
                    best_mist.seconds / r.seconds);
    };
    row("mist", best_mist, replay_mist);
    row(opt.single_rays ? "8-wide/1" : "8-wide", best_wf, replay_wf);
    std::printf(
        "Embree alone on mist's rays with 8 paths interleaved: %.2f Mrays/s (%.2fx their "
        "own order's)\n",
        replay_interleaved.mrays_per_second(),
        replay_interleaved.mrays_per_second() / replay_mist.mrays_per_second());
    std::printf(
        "images: max |Z| %.2f over %d tests (tiles and whole image, per channel; critical %.2f at "
        "alpha %g): %s\n",
        agree.max_abs_z, agree.tests, critical, opt.alpha,
        agree.max_abs_z <= critical ? "agree" : "DIFFER");
    std::printf("whole image Z (8-wide minus mist): %+.2f %+.2f %+.2f\n", agree.whole_z[0],
                agree.whole_z[1], agree.whole_z[2]);
    const bool agrees = agree.max_abs_z <= critical;
    if (!opt.json.empty()) {
        auto kernel = [&](const RunResult& r, const mist::RayReplayResult& replay) {
            return nlohmann::json{{"seconds", r.seconds},
                                  {"rays", r.rays},
                                  {"samples", r.samples},
                                  {"rays_per_path", double(r.rays) / double(r.samples)},
                                  {"mrays_per_second", mrays(r)},
                                  {"replay_mrays_per_second", replay.mrays_per_second()},
                                  {"replay_ratio", mrays(r) / replay.mrays_per_second()},
                                  {"raw_ratio", mrays(r) / raw_mrays}};
        };
        const nlohmann::json out{
            {"scene", opt.scene},
            {"width", scene->camera.width},
            {"height", scene->camera.height},
            {"spp", opt.spp},
            {"threads", threads},
            {"repeats", opt.repeats},
            {"seed", opt.seed},
            {"single_rays", opt.single_rays},
            {"mist", kernel(best_mist, replay_mist)},
            {"wavefront", kernel(best_wf, replay_wf)},
            {"speedup", best_mist.seconds / best_wf.seconds},
            {"raw_embree_mrays_per_second", raw_mrays},
            {"interleaved_replay_mrays_per_second", replay_interleaved.mrays_per_second()},
            {"images",
             {{"max_abs_z", agree.max_abs_z},
              {"tests", agree.tests},
              {"critical", critical},
              {"alpha", opt.alpha},
              {"agree", agrees}}}};
        std::ofstream f(opt.json);
        f << out.dump(2) << "\n";
        if (!f) {
            std::fprintf(stderr, "%s: cannot write\n", opt.json.c_str());
            return 2;
        }
    }
    return agrees ? 0 : 1;
}
