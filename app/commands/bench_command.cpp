// `mist bench [--suite DIR] [--spp N | --seconds T] [--strategies LIST] [--reference-spp N]
//  [--threads N] [--seed S] [--raw-seconds T] [--note TEXT] -o results.json`: the benchmark of
// run time against error over a suite of scenes (compare/bench.h); prints one table.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>

#include "app/commands/commands.h"
#include "compare/bench.h"
#include "formats/diagnostics.h"

namespace mist::cli {
namespace {

inline constexpr uint32_t kDefaultBenchSpp = 64;

struct BenchOptions {
    std::string suite = "scenes/bench";
    std::string strategies = "uniform,cosine,brdf,nee,mis";
    std::optional<uint32_t> spp;
    std::optional<double> seconds;
    uint32_t reference_spp = 1024;
    int threads = 0;
    uint64_t seed = 0;
    double raw_seconds = 2.0;
    std::string note;
    bool no_levers = false;
    std::string output;
};

int run_bench_command(const BenchOptions& opt) {
    BenchRequest req;
    req.suite = opt.suite;
    req.strategies = parse_strategies(opt.strategies, "--strategies");
    if (opt.seconds)
        req.budget.seconds = *opt.seconds;
    else
        req.budget.spp = opt.spp.value_or(kDefaultBenchSpp);
    req.reference_spp = opt.reference_spp;
    req.threads = opt.threads;
    req.seed = opt.seed;
    req.raw_seconds = opt.raw_seconds;
    req.note = opt.note;
    req.levers = !opt.no_levers;
    bench_suite_files(req.suite);  // a bad --suite fails before anything else

    const bool tty = isatty(STDERR_FILENO);
    const BenchResult result = run_bench(req, [&](size_t i, size_t n, const std::string& name) {
        if (tty) std::fprintf(stderr, "mist: bench [%zu/%zu] %s\n", i + 1, n, name.c_str());
    });
    {
        std::ofstream f(opt.output);
        if (!f) throw std::runtime_error("cannot write '" + opt.output + "'");
        f << bench_results_json(result).dump(2) << "\n";
        if (!f) throw std::runtime_error("cannot write '" + opt.output + "'");
    }
    std::fputs(bench_table(result).c_str(), stdout);
    std::printf("threads %d; %zu scenes in %.1f s; peak RSS %.1f MB; results in %s\n",
                result.settings["threads"].get<int>(), result.scenes.size(), result.seconds,
                result.peak_rss_mb, opt.output.c_str());
    return kOk;
}

}  // namespace

void add_bench_command(CLI::App& app, int& exit_code) {
    auto opt = std::make_shared<BenchOptions>();
    CLI::App* cmd =
        app.add_subcommand("bench", "Benchmark run time against error over a suite of scenes");
    cmd->add_option("--suite", opt->suite, "Folder of .test / .json scenes (default scenes/bench)");
    auto* spp =
        cmd->add_option("--spp", opt->spp, "Equal samples per pixel per strategy (default 64)")
            ->check(CLI::Range(1, 1 << 24));
    auto* seconds = cmd->add_option("--seconds", opt->seconds, "Equal time (seconds) per strategy")
                        ->check(CLI::Range(1e-3, 1e7));
    spp->excludes(seconds);
    cmd->add_option("--strategies", opt->strategies,
                    "Comma-separated presets (default uniform,cosine,brdf,nee,mis)");
    cmd->add_option("--reference-spp", opt->reference_spp,
                    "Reference samples per pixel, rendered with MIS (default 1024)")
        ->check(CLI::Range(1, 1 << 24));
    cmd->add_option("--threads", opt->threads, "Threads (default: all cores)")
        ->check(CLI::Range(1, 4096));
    cmd->add_option("--seed", opt->seed, "Random seed (default 0)");
    cmd->add_option("--raw-seconds", opt->raw_seconds,
                    "Minimum tracing time of the raw Embree measurement per scene (default 2)")
        ->check(CLI::Range(0.0, 600.0));
    cmd->add_option("--note", opt->note, "Free text stored in the results as machine.note");
    cmd->add_flag("--no-levers", opt->no_levers,
                  "Skip the per-scene lever ratios (kernel, threads, sampler, adaptive, late RR)");
    cmd->add_option("-o,--output", opt->output, "Results file (JSON)")->required();
    cmd->callback(
        [opt, &exit_code] { exit_code = run_guarded([&] { return run_bench_command(*opt); }); });
}

}  // namespace mist::cli
