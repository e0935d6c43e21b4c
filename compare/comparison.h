#pragma once
// Comparison jobs: one scene, one Embree build, rendered under several sampling
// strategies at an equal budget (samples per pixel or seconds), each measured against a
// reference (rendered by the job, or read from an EXR) or, without one, by its own variance.
// A library for `mist compare`, the server's /v1/comparisons and `mist bench`.
//
// Error metrics (per pixel and channel, then averaged over both), x = estimate, r = reference:
//   MSE    = (x - r)^2
//   relMSE = (x - r)^2 / (r^2 + eps), eps = kRelMseEps = 1e-2 (keeps dark pixels from dominating)
//   SMAPE  = |x - r| / ((|x| + |r|) / 2), 0 where x = r = 0
//   mean_variance = the film's variance of the pixel mean, averaged
//   efficiency = 1 / (relMSE * seconds); efficiency_ratio = efficiency / the best strategy's
//   (zero relMSE: unbounded efficiency, written null; those strategies get the ratio 1)
// Without a reference, MSE and relMSE are estimated by the film's own variance of the mean
// (var and var / (x^2 + eps)), which is their expectation for an unbiased estimator; the report
// says "error_estimate": "variance", and SMAPE and consistency are absent.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "formats/settings.h"
#include "renderer/film/film.h"
#include "renderer/progressive.h"
#include "renderer/render.h"
#include "renderer/scene/scene_desc.h"

namespace mist {

inline constexpr double kRelMseEps = 1e-2;
/// Significance of the per-pixel Z-test (the reported pass share).
inline constexpr double kConsistencyAlpha = 0.01;
/// Family-wise false-alarm rate of the `biased` flag (whole-image and block tests together).
inline constexpr double kBiasAlpha = 1e-3;
/// Side of the square pixel blocks of the block test.
inline constexpr int kConsistencyBlock = 8;
/// A sum of samples is tested only when its effective sample size (Kish) reaches this.
inline constexpr double kMinEffectiveSamples = 50;

/// A named settings override applied on top of the comparison's base settings.
struct Strategy {
    std::string name;
    std::vector<SettingAssignment> overrides;
};

/// The presets, in the order of the issue: uniform, cosine, brdf, nee, mis-balance, mis; then
/// mis-wavefront (mis with kernel=wavefront).
const std::vector<std::string>& strategy_preset_names();
/// The preset called `name`, or nullopt.
std::optional<Strategy> strategy_preset(std::string_view name);
/// "uniform,cosine,mis" -> presets; throws InputError (with a did-you-mean) for unknown or
/// repeated names, or an empty list. `location` prefixes the errors (e.g. "--strategies").
std::vector<Strategy> parse_strategies(std::string_view list, const std::string& location);

struct ComparisonBudget {
    uint32_t spp = 0;    ///< > 0: equal samples per pixel
    double seconds = 0;  ///< > 0: equal time per strategy (exactly one of the two is set)
};

struct ReferenceSpec {
    enum class Kind : uint8_t { None, Render, File };
    Kind kind = Kind::None;
    uint32_t spp = 0;              ///< Render: samples per pixel
    std::string strategy = "mis";  ///< Render: the preset it is rendered with
    std::filesystem::path file;    ///< File: an EXR (R, G, B; variance.* and samples if present)
};

struct ComparisonRequest {
    SceneDesc scene;
    RenderSettings base;  ///< every strategy starts from these (seed included)
    std::vector<Strategy> strategies;
    ComparisonBudget budget;
    ReferenceSpec reference;
    int threads = 0;  ///< > 0: run in an arena of this many threads; 0: the caller's arena
    /// Not empty: stage checkpoints are kept there (compare/comparison_checkpoint.h), and a run on
    /// the same request and folder resumes from them. The folder must belong to this request.
    std::filesystem::path checkpoint_dir;
    double checkpoint_interval_s = 10;  ///< at most this long between a stage's checkpoints
};

struct ComparisonProgress {
    int stage = 0;  ///< 0-based: the reference (if rendered) first, then each strategy
    int stage_count = 0;
    std::string name;  ///< "reference" or the strategy's name
    uint32_t spp_done = 0;
    double seconds = 0;  ///< of this stage
};
using ComparisonProgressCallback = std::function<void(const ComparisonProgress&)>;

struct Checkpoint {
    uint32_t spp = 0;
    double seconds = 0;
    double mse = 0, relmse = 0;
};

struct ErrorMetrics {
    double mse = 0, relmse = 0;
    std::optional<double> smape;  ///< needs a reference
    double mean_variance = 0;
};

/// The consistency of an estimate with the reference (see comparison_metrics.cpp). The per-pixel
/// pass share is reported; the `biased` flag comes from tests on sums of many pixels, whose
/// normal approximation holds at spp counts where single pixels are too heavy-tailed.
struct Consistency {
    size_t tested = 0;  ///< pixels tested by the per-pixel Z-test
    size_t passed = 0;
    size_t untested = 0;  ///< pixels whose estimate has no usable variance (see below)
    double share() const { return tested ? double(passed) / double(tested) : 1.0; }

    bool image_tested = false;       ///< false: too few effective samples (inconclusive)
    double image_z = 0;              ///< largest |Z| of the three channels' whole-image mean
    double image_z_crit = 0;         ///< its critical value
    size_t blocks = 0;               ///< blocks of kConsistencyBlock^2 pixels tested
    size_t blocks_inconclusive = 0;  ///< blocks with too few effective samples
    double block_z = 0;              ///< largest |Z| over the tested blocks and their channels
    double block_z_crit = 0;         ///< its (Šidák family-wise) critical value
    bool biased() const { return image_z > image_z_crit || block_z > block_z_crit; }
    /// "biased", "consistent", or "inconclusive" (not biased, but the whole-image test or
    /// more than half of the blocks had too few effective samples).
    std::string verdict() const {
        if (biased()) return "biased";
        if (!image_tested || blocks_inconclusive > blocks) return "inconclusive";
        return "consistent";
    }
};

/// The error of `film` against `reference` (same size), or its variance-based estimate.
ErrorMetrics error_metrics(const Film& film, const Film* reference);
/// relMSE of one pixel averaged over channels (the heat map's value); estimated when no reference.
double pixel_relmse(const Film& film, const Film* reference, int x, int y);
/// The per-pixel share (|Z| = |x - r| / sqrt(var_x + var_r) passes at kConsistencyAlpha in
/// every channel) and the whole-image and block tests of the bias flag; the zero-variance rules
/// and the levels are in comparison_metrics.cpp.
Consistency consistency_check(const Film& film, const Film& reference);
/// Two-sided normal critical value: 2 (1 - Phi(z)) = alpha.
double normal_critical_value(double alpha);

struct StrategyResult {
    Strategy strategy;
    RenderSettings settings;
    Film film;
    RenderResult render;
    ErrorMetrics metrics;
    std::optional<Consistency> consistency;
    double efficiency = 0, efficiency_ratio = 0;
    std::vector<Checkpoint> convergence;
};

struct ReferenceResult {
    ReferenceSpec::Kind kind = ReferenceSpec::Kind::None;
    std::string strategy;  ///< Render
    std::string file;      ///< File
    RenderSettings settings;
    uint32_t spp = 0;
    double seconds = 0;
    Film film;  ///< empty (0x0) when kind is None
    bool present() const { return kind != ReferenceSpec::Kind::None; }
};

struct ComparisonResult {
    ComparisonBudget budget;
    ReferenceResult reference;
    std::vector<StrategyResult> strategies;
    int width = 0, height = 0, threads = 0;
    float gamma = 2.2f;
    bool canceled = false;
    int resumed_stages = 0;  ///< stages that went on from a checkpoint with samples in it
    /// Camera samples and rays traced by this run (a resumed stage's earlier ones excluded).
    uint64_t samples_rendered = 0, rays_rendered = 0;
    std::string error_estimate() const { return reference.present() ? "reference" : "variance"; }
};

/// Builds the scene once and renders the reference (if asked) then every strategy. Throws
/// InputError for a bad request (unknown override, reference of the wrong size, no budget).
/// `control->cancel` stops the current render; the result then has `canceled` set and holds
/// the strategies finished so far.
ComparisonResult run_comparison(const ComparisonRequest& request,
                                const ComparisonProgressCallback& progress = {},
                                RenderControl* control = nullptr);

/// report.json: {"error_estimate", "budget", "reference": {...}, "strategies": [...]}.
nlohmann::json comparison_report_json(const ComparisonResult& result);

/// A strategy's name made safe as a file name stem ([A-Za-z0-9_-], others become '_').
std::string strategy_file_stem(const std::string& name);

/// Writes into `dir` (created): report.json, report.html, grid.png, convergence.svg,
/// <name>.exr/.png and <name>_error.png per strategy, reference.exr/.png if there is one.
void write_comparison_outputs(const std::filesystem::path& dir, const ComparisonResult& result);

/// The log-log convergence plot (relMSE against seconds) as an SVG document.
std::string convergence_svg(const ComparisonResult& result);

}  // namespace mist
