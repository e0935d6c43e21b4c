// `mist render SCENE [-o OUT.(exr|png)] [--spp N] [--seconds T] [--seed S] [--threads N]
//  [--settings FILE.json] [--set key=value]... [--stats FILE.json]`
// Settings precedence: mist's defaults < the scene file < --settings < --set < --spp / --seed.
#include <tbb/task_arena.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>

#include "app/commands/commands.h"
#include "app/commands/scene_input.h"
#include "formats/diagnostics.h"
#include "formats/render_stats.h"
#include "formats/scene_loader.h"
#include "formats/settings.h"
#include "renderer/film/image_io.h"
#include "renderer/progressive.h"
#include "renderer/wavefront/wavefront_render.h"

namespace mist::cli {
namespace {

struct RenderOptions {
    SceneInput input;
    std::string output;
    double seconds = 0;
    int threads = 0;
    std::string stats;
};

int run_render(const RenderOptions& opt) {
    using Clock = std::chrono::steady_clock;
    const auto t_load = Clock::now();
    ResolvedInput resolved = resolve_input(opt.input);
    LoadedScene& loaded = resolved.loaded;
    const RenderSettings& settings = resolved.settings;

    std::string output = opt.output;
    if (output.empty()) output = loaded.scene.output;
    if (output.empty()) output = std::filesystem::path(opt.input.scene).stem().string() + ".png";
    {
        const std::string ext = std::filesystem::path(output).extension().string();
        if (ext != ".exr" && ext != ".png")
            throw InputError("-o " + output,
                             "unsupported image format '" + ext + "' (use .exr or .png)");
    }

    const int threads = opt.threads > 0 ? opt.threads : tbb::this_task_arena::max_concurrency();
    tbb::task_arena arena(threads);
    std::unique_ptr<Scene> scene;
    try {
        scene = build_scene(loaded.scene);
    } catch (const std::invalid_argument& e) {
        throw InputError("", e.what());
    }
    const double load_seconds = std::chrono::duration<double>(Clock::now() - t_load).count();

    if (settings.kernel == KernelChoice::Wavefront &&
        settings.integrator == IntegratorKind::PathTracer) {
        if (const std::string why = wavefront_fallback_reason(*scene, settings); !why.empty())
            std::fprintf(stderr, "mist: kernel=wavefront: the specialised kernel renders: %s\n",
                         why.c_str());
    }
    Film film(scene->camera.width, scene->camera.height, settings.technique_aovs);
    const bool tty = isatty(STDERR_FILENO);
    RenderBudget budget{uint32_t(settings.spp), opt.seconds};
    if (opt.seconds > 0 && !opt.input.spp) budget.spp = 0;  // time alone decides
    RenderResult result;
    arena.execute([&] {
        result = render_progressive(*scene, settings, film, budget, nullptr,
                                    [&](uint32_t done, const RenderResult& so_far) {
                                        if (!tty) return;
                                        if (budget.spp > 0)
                                            std::fprintf(stderr, "\rmist: %u/%u spp  %.1f s", done,
                                                         budget.spp, so_far.seconds);
                                        else
                                            std::fprintf(stderr, "\rmist: %u spp  %.1f/%.1f s",
                                                         done, so_far.seconds, budget.seconds);
                                        std::fflush(stderr);
                                    });
    });
    if (tty) std::fprintf(stderr, "\n");

    write_image(output, film, settings.gamma);
    const uint64_t invalid = result.stats.invalid.total();
    std::printf(
        "%s: %dx%d, %u spp in %.2f s (load %.2f s), %.2f Mrays/s%s\n", output.c_str(), film.width(),
        film.height(), result.spp_done, result.seconds, load_seconds,
        double(result.stats.rays) / std::max(result.seconds, 1e-9) * 1e-6,
        invalid ? (", " + std::to_string(invalid) + " invalid samples dropped").c_str() : "");
    if (!opt.stats.empty()) {
        std::ofstream f(opt.stats);
        nlohmann::json stats = render_stats_json(result, film, *scene, settings);
        if (stats["first_invalid_sample"].is_object())
            stats["first_invalid_sample"]["seed"] = settings.seed;
        stats["threads"] = threads;
        stats["output"] = output;
        stats["settings"] = settings_to_json(settings);
        f << stats.dump(2) << "\n";
        if (!f) throw std::runtime_error(opt.stats + ": cannot write stats file");
    }
    return kOk;
}

}  // namespace

void add_render_command(CLI::App& app, int& exit_code) {
    auto opt = std::make_shared<RenderOptions>();
    CLI::App* cmd = app.add_subcommand("render", "Render a scene file to an EXR or PNG image");
    cmd->add_option("scene", opt->input.scene, "Scene file (.test or .json)")->required();
    cmd->add_option("--settings", opt->input.settings_file,
                    "JSON settings file (overrides the scene's settings)");
    cmd->add_option("-o,--output", opt->output,
                    "Output image (.exr or .png); default: the scene's output name");
    cmd->add_option("--spp", opt->input.spp, "Samples per pixel (overrides the scene)")
        ->check(CLI::Range(1, 1 << 24));
    cmd->add_option("--seconds", opt->seconds,
                    "Render progressive passes until this much time is spent")
        ->check(CLI::Range(0.0, 1e7));
    cmd->add_option("--seed", opt->input.seed, "Random seed");
    cmd->add_option("--threads", opt->threads, "Render threads (default: all cores)")
        ->check(CLI::Range(1, 4096));
    cmd->add_option("--set", opt->input.assignments, "Override a setting: key=value (repeatable)");
    cmd->add_option("--stats", opt->stats, "Write render statistics as JSON to this file");
    cmd->callback([opt, &exit_code] { exit_code = run_guarded([&] { return run_render(*opt); }); });
}

}  // namespace mist::cli
