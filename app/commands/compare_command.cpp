// `mist compare SCENE [--strategies uniform,cosine,brdf,nee,mis] (--spp N | --seconds T)
//  [--reference-spp N | --reference REF.exr] -o DIR [--seed S] [--threads N] [--settings F]
//  [--set key=value]...`: the scene under each strategy, measured (compare/comparison.h).
#include <tbb/task_arena.h>
#include <unistd.h>

#include <cstdio>
#include <memory>

#include "app/commands/commands.h"
#include "app/commands/scene_input.h"
#include "compare/comparison.h"
#include "formats/diagnostics.h"

namespace mist::cli {
namespace {

struct CompareOptions {
    SceneInput input;
    std::string strategies = "uniform,cosine,brdf,nee,mis";
    std::optional<uint32_t> spp;
    std::optional<double> seconds;
    std::optional<uint32_t> reference_spp;
    std::string reference;
    std::string output;
    int threads = 0;
};

int run_compare(const CompareOptions& opt) {
    if (!opt.spp && !opt.seconds) throw InputError("", "give a budget: --spp N or --seconds T");
    ComparisonRequest req;
    req.strategies = parse_strategies(opt.strategies, "--strategies");
    ResolvedInput resolved = resolve_input(opt.input);
    req.scene = std::move(resolved.loaded.scene);
    req.base = resolved.settings;
    if (opt.spp) req.budget.spp = *opt.spp;
    if (opt.seconds) req.budget.seconds = *opt.seconds;
    if (opt.reference_spp) {
        req.reference.kind = ReferenceSpec::Kind::Render;
        req.reference.spp = *opt.reference_spp;
    } else if (!opt.reference.empty()) {
        req.reference.kind = ReferenceSpec::Kind::File;
        req.reference.file = opt.reference;
    }
    req.threads = opt.threads > 0 ? opt.threads : tbb::this_task_arena::max_concurrency();

    const bool tty = isatty(STDERR_FILENO);
    const ComparisonResult result = run_comparison(req, [&](const ComparisonProgress& p) {
        if (!tty) return;
        std::fprintf(stderr, "\rmist: [%d/%d] %-12s %u spp  %.1f s   ", p.stage + 1, p.stage_count,
                     p.name.c_str(), p.spp_done, p.seconds);
        std::fflush(stderr);
    });
    if (tty) std::fprintf(stderr, "\n");
    write_comparison_outputs(opt.output, result);

    std::printf("%-12s %8s %9s %11s %11s %8s %12s\n", "strategy", "spp", "seconds", "relMSE",
                "efficiency", "pixels", "consistency");
    for (const StrategyResult& s : result.strategies) {
        std::printf(
            "%-12s %8u %9.3f %11.4g %11.4g %8s %12s\n", s.strategy.name.c_str(), s.render.spp_done,
            s.render.seconds, s.metrics.relmse, s.efficiency,
            s.consistency ? std::to_string(s.consistency->share()).substr(0, 5).c_str() : "-",
            s.consistency ? s.consistency->verdict().c_str() : "-");
    }
    std::printf("errors: %s; outputs in %s\n",
                result.reference.present() ? "against the reference"
                                           : "variance-based estimate (no reference)",
                opt.output.c_str());
    return kOk;
}

}  // namespace

void add_compare_command(CLI::App& app, int& exit_code) {
    auto opt = std::make_shared<CompareOptions>();
    CLI::App* cmd = app.add_subcommand(
        "compare", "Render a scene under several sampling strategies and measure them");
    cmd->add_option("scene", opt->input.scene, "Scene file (.test or .json)")->required();
    cmd->add_option("--strategies", opt->strategies,
                    "Comma-separated presets: uniform, cosine, brdf, nee, "
                    "mis-balance, mis, mis-wavefront");
    auto* spp = cmd->add_option("--spp", opt->spp, "Equal samples per pixel for every strategy")
                    ->check(CLI::Range(1, 1 << 24));
    auto* seconds =
        cmd->add_option("--seconds", opt->seconds, "Equal time (seconds) for every strategy")
            ->check(CLI::Range(1e-3, 1e7));
    spp->excludes(seconds);
    auto* ref_spp = cmd->add_option("--reference-spp", opt->reference_spp,
                                    "Render a reference with MIS at this many samples per pixel")
                        ->check(CLI::Range(1, 1 << 24));
    auto* ref =
        cmd->add_option("--reference", opt->reference, "Reference EXR (mean, optional variance)");
    ref_spp->excludes(ref);
    cmd->add_option("-o,--output", opt->output, "Output folder")->required();
    cmd->add_option("--seed", opt->input.seed, "Random seed (the same for every strategy)");
    cmd->add_option("--threads", opt->threads, "Render threads (default: all cores)")
        ->check(CLI::Range(1, 4096));
    cmd->add_option("--settings", opt->input.settings_file, "JSON settings file (base settings)");
    cmd->add_option("--set", opt->input.assignments,
                    "Override a base setting: key=value (repeatable)");
    cmd->callback(
        [opt, &exit_code] { exit_code = run_guarded([&] { return run_compare(*opt); }); });
}

}  // namespace mist::cli
