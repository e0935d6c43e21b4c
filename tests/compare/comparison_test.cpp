// Comparison jobs (compare/comparison.h): metric formulas on hand-made films, the consistency test,
// presets and strategy names, and a tiny end-to-end run with every output file checked.
#include "compare/comparison.h"
#include "renderer/adaptive.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "compare/comparison_checkpoint.h"
#include "compare/comparison_font.h"
#include "compare/comparison_reference.h"
#include "formats/diagnostics.h"
#include "renderer/film/film_file.h"
#include "renderer/film/image_io.h"
#include "tests/support/render_helpers.h"
#include "tests/support/small_scenes.h"
#include "tests/support/test_paths.h"

namespace mist {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kTinyScene = test::small_box_test(16, 12, "integrator pathtracer\nmaxdepth 3\n");

// A pixel with `n` samples, mean `m` and variance of the mean `v` in every channel.
PixelStats stats(float m, float v, uint32_t n = 16) {
    PixelStats p;
    p.count = n;
    p.mean = {m, m, m};
    const float m2 = v * float(n) * float(n - 1);
    p.m2 = {m2, m2, m2};
    return p;
}

ComparisonRequest tiny_request() {
    test::LoadedScene s = test::load_test_text(kTinyScene, "tiny.test");
    ComparisonRequest req;
    req.scene = s.desc;
    req.base = s.settings;
    req.base.seed = 7;
    req.strategies = parse_strategies("uniform,cosine,mis", "test");
    req.budget.spp = 4;
    req.reference.kind = ReferenceSpec::Kind::Render;
    req.reference.spp = 16;
    req.threads = 2;
    return req;
}

std::string read_text(const fs::path& p) {
    std::ifstream f(p);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

size_t count(const std::string& text, const std::string& what) {
    size_t n = 0;
    for (size_t i = text.find(what); i != std::string::npos; i = text.find(what, i + 1)) ++n;
    return n;
}

TEST(ComparisonMetrics, ImageAgainstItselfHasZeroErrorAndFullConsistency) {
    const test::LoadedScene s = test::load_test_text(kTinyScene);
    RenderSettings settings = s.settings;
    settings.spp = 8;
    const Film film = test::render(s.desc, settings);
    const ErrorMetrics m = error_metrics(film, &film);
    EXPECT_EQ(m.mse, 0);
    EXPECT_EQ(m.relmse, 0);
    ASSERT_TRUE(m.smape);
    EXPECT_EQ(*m.smape, 0);
    const Consistency c = consistency_check(film, film);
    EXPECT_EQ(c.share(), 1.0);
    EXPECT_FALSE(c.biased());
}

TEST(ComparisonMetrics, FormulasOnHandMadeFilms) {
    Film x(2, 1, false), r(2, 1, false);
    x.pixel(0, 0) = stats(1.0f, 0.01f);
    r.pixel(0, 0) = stats(0.5f, 0.0f);
    x.pixel(1, 0) = stats(0.0f, 0.0f);  // both black: SMAPE's 0/0 counts as 0
    r.pixel(1, 0) = stats(0.0f, 0.0f);
    const ErrorMetrics m = error_metrics(x, &r);
    EXPECT_NEAR(m.mse, 0.25 / 2, 1e-7);
    EXPECT_NEAR(m.relmse, 0.25 / (0.25 + kRelMseEps) / 2, 1e-6);
    ASSERT_TRUE(m.smape);
    EXPECT_NEAR(*m.smape, 0.5 / 0.75 / 2, 1e-6);
    EXPECT_NEAR(m.mean_variance, 0.01 / 2, 1e-7);
    EXPECT_NEAR(pixel_relmse(x, &r, 0, 0), 0.25 / (0.25 + kRelMseEps), 1e-6);

    // Without a reference: the variance-based estimate.
    const ErrorMetrics e = error_metrics(x, nullptr);
    EXPECT_FALSE(e.smape);
    EXPECT_NEAR(e.mse, 0.005, 1e-7);
    EXPECT_NEAR(e.relmse, 0.01 / (1 + kRelMseEps) / 2, 1e-6);
}

TEST(ComparisonMetrics, NormalCriticalValue) {
    EXPECT_NEAR(normal_critical_value(0.05), 1.959964, 1e-5);
    EXPECT_NEAR(normal_critical_value(0.01), 2.575829, 1e-5);
}

TEST(ComparisonMetrics, ConsistencyRulesAndBiasFlag) {
    const int w = 20, h = 20;
    Film ref(w, h, false), near(w, h, false), far(w, h, false), local(w, h, false);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            ref.pixel(x, y) = stats(1.0f, 1e-4f);
            // Alternating signs so that sums cancel: per pixel |Z| = 0.5.
            const float sign = (x + y) % 2 ? 1.0f : -1.0f;
            near.pixel(x, y) = stats(1.0f + sign * 0.5f * 0.01f * std::sqrt(2.0f), 1e-4f);
            far.pixel(x, y) = stats(1.0f + 10 * 0.01f * std::sqrt(2.0f), 1e-4f);  // |Z| = 10
            // Only the top-left 8x8 block is off, by |Z| = 1 per pixel: 8 sigmas for the block.
            local.pixel(x, y) =
                stats(x < 8 && y < 8 ? 1.0f + 0.01f * std::sqrt(2.0f) : 1.0f, 1e-4f);
        }
    const Consistency a = consistency_check(near, ref);
    EXPECT_EQ(a.tested, size_t(w * h));
    EXPECT_EQ(a.share(), 1.0);
    EXPECT_EQ(a.blocks, 9u);  // 20 px = 8 + 8 + 4 per side
    EXPECT_LT(a.image_z, 0.1);
    EXPECT_FALSE(a.biased());
    // Critical values: Šidák over 3 channels, and over 3 x 9 block channels, at kBiasAlpha / 2.
    EXPECT_NEAR(a.image_z_crit, normal_critical_value(1 - std::pow(1 - kBiasAlpha / 2, 1.0 / 3)),
                1e-9);
    EXPECT_NEAR(a.block_z_crit, normal_critical_value(1 - std::pow(1 - kBiasAlpha / 2, 1.0 / 27)),
                1e-9);
    const Consistency b = consistency_check(far, ref);
    EXPECT_EQ(b.passed, 0u);
    EXPECT_NEAR(b.image_z, 10 * 20, 0.5);  // 400 pixels: sqrt(400) times the pixel's Z
    EXPECT_TRUE(b.biased());
    const Consistency l = consistency_check(local, ref);
    EXPECT_EQ(l.share(), 1.0);          // every pixel passes on its own...
    EXPECT_NEAR(l.block_z, 8.0, 1e-3);  // ...but the block does not
    EXPECT_NEAR(l.image_z, 64 / 20.0, 1e-3);
    EXPECT_LT(l.image_z, l.image_z_crit);
    EXPECT_TRUE(l.biased());

    // A block seen through an emitter: every sample equal (variance 0, but many effective
    // samples) on both sides. Equal means are consistent, unequal ones are not.
    Film lit(8, 8, false), lit_ref(8, 8, false), lit_off(8, 8, false);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) {
            lit.pixel(x, y) = stats(5.0f, 0.0f, 64);
            lit_ref.pixel(x, y) = stats(5.0f, 0.0f, 1024);
            lit_off.pixel(x, y) = stats(5.5f, 0.0f, 64);
        }
    EXPECT_EQ(consistency_check(lit, lit_ref).verdict(), "consistent");
    EXPECT_EQ(consistency_check(lit, lit_ref).block_z, 0.0);
    EXPECT_TRUE(consistency_check(lit_off, lit_ref).biased());

    // Zero variance: both sides -> equal means pass, unequal fail; estimate only -> untested.
    Film z1(3, 1, false), z2(3, 1, false);
    z1.pixel(0, 0) = stats(0, 0), z2.pixel(0, 0) = stats(0, 0);
    z1.pixel(1, 0) = stats(0.5f, 0), z2.pixel(1, 0) = stats(0.4f, 0);
    z1.pixel(2, 0) = stats(0, 0), z2.pixel(2, 0) = stats(0.4f, 1e-4f);
    const Consistency z = consistency_check(z1, z2);
    EXPECT_EQ(z.tested, 2u);
    EXPECT_EQ(z.passed, 1u);
    EXPECT_EQ(z.untested, 1u);
}

TEST(ComparisonStrategies, PresetsOverrideTheSamplingSettings) {
    const RenderSettings base;
    auto settings = [&](const char* name) {
        RenderSettings s = base;
        apply_settings(s, strategy_preset(name)->overrides);
        return s;
    };
    EXPECT_EQ(settings("uniform").importance_sampling, DirectionSampling::Hemisphere);
    EXPECT_EQ(settings("uniform").nee, NeeMode::Off);
    EXPECT_EQ(settings("cosine").importance_sampling, DirectionSampling::Cosine);
    EXPECT_EQ(settings("cosine").nee, NeeMode::Off);
    EXPECT_EQ(settings("brdf").importance_sampling, DirectionSampling::Brdf);
    EXPECT_EQ(settings("brdf").nee, NeeMode::Off);
    EXPECT_EQ(settings("nee").nee, NeeMode::On);
    EXPECT_EQ(settings("mis-balance").nee, NeeMode::Mis);
    EXPECT_EQ(settings("mis-balance").mis_heuristic, MisHeuristic::Balance);
    EXPECT_EQ(settings("mis").nee, NeeMode::Mis);
    EXPECT_EQ(settings("mis").mis_heuristic, MisHeuristic::Power);
    EXPECT_EQ(settings("mis").mis_power, 2.0f);
    EXPECT_EQ(settings("mis-wavefront").nee, NeeMode::Mis);
    EXPECT_EQ(settings("mis-wavefront").mis_power, 2.0f);
    EXPECT_EQ(settings("mis-wavefront").kernel, KernelChoice::Wavefront);
    EXPECT_EQ(settings("mis").kernel, KernelChoice::Auto);  // the base settings' (default)
    EXPECT_EQ(strategy_preset_names().size(), 7u);
    EXPECT_FALSE(strategy_preset("bogus"));
}

TEST(ComparisonStrategies, UnknownOrRepeatedNamesAreInputErrors) {
    EXPECT_EQ(parse_strategies(" uniform, mis ", "x").size(), 2u);
    try {
        parse_strategies("uniform,cosin", "--strategies");
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("did you mean 'cosine'"), std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("--strategies"), std::string::npos) << e.what();
    }
    EXPECT_THROW(parse_strategies("mis,mis", "x"), InputError);
    EXPECT_THROW(parse_strategies("", "x"), InputError);
}

TEST(Comparison, BudgetMustBeExactlyOneOfSppAndSeconds) {
    ComparisonRequest req = tiny_request();
    req.budget.seconds = 1;
    EXPECT_THROW(run_comparison(req), InputError);
    req.budget = {};
    EXPECT_THROW(run_comparison(req), InputError);
}

// A strategy with adaptive sampling may stop every pixel before the budget's spp: the run must
// end there, not start new segments forever.
TEST(Comparison, AdaptiveStrategyThatConvergesEndsTheRun) {
    ComparisonRequest req = tiny_request();
    Strategy adaptive = *strategy_preset("mis");
    adaptive.name = "mis-adaptive";
    adaptive.overrides.push_back({"target_error", "0.5", "test"});
    req.strategies = {adaptive};
    req.budget.spp = 1u << 20;
    const ComparisonResult r = run_comparison(req);
    ASSERT_EQ(r.strategies.size(), 1u);
    EXPECT_LT(r.strategies[0].render.spp_done, 1u << 20);
    EXPECT_GE(r.strategies[0].render.spp_done, kAdaptiveMinSpp);
}

TEST(Comparison, CancelStopsTheRun) {
    ComparisonRequest req = tiny_request();
    RenderControl control;
    control.cancel = true;
    const ComparisonResult r = run_comparison(req, {}, &control);
    EXPECT_TRUE(r.canceled);
    EXPECT_TRUE(r.strategies.empty());
}

TEST(Comparison, ReportAndOutputs) {
    const ComparisonRequest req = tiny_request();
    int calls = 0;
    const ComparisonResult r = run_comparison(req, [&](const ComparisonProgress& p) {
        ++calls;
        EXPECT_EQ(p.stage_count, 4);
    });
    EXPECT_GT(calls, 0);
    ASSERT_EQ(r.strategies.size(), 3u);
    const json j = comparison_report_json(r);
    EXPECT_EQ(j["error_estimate"], "reference");
    EXPECT_EQ(j["reference"]["source"], "rendered");
    EXPECT_EQ(j["reference"]["spp"], 16);
    EXPECT_EQ(j["budget"]["spp"], 4);
    ASSERT_EQ(j["strategies"].size(), 3u);
    for (const json& s : j["strategies"]) {
        for (const char* k :
             {"name", "settings", "spp", "seconds", "rays", "mse", "relmse", "smape",
              "mean_variance", "efficiency", "consistency", "convergence", "images"})
            EXPECT_TRUE(s.contains(k)) << k;
        EXPECT_EQ(s["spp"], 4);
        EXPECT_TRUE(s["relmse"].is_number());
        EXPECT_TRUE(s["consistency"].is_number());
        // Checkpoints at 1, 2, 4 spp.
        ASSERT_EQ(s["convergence"].size(), 3u);
        EXPECT_EQ(s["convergence"][2]["spp"], 4);
        EXPECT_LE(s["efficiency_ratio"].get<double>(), 1.0);
    }
    EXPECT_EQ(j["strategies"][0]["settings"]["importance_sampling"], "hemisphere");

    const fs::path dir = test::output_dir() / "comparison_outputs";
    fs::remove_all(dir);
    write_comparison_outputs(dir, r);
    for (const char* f : {"report.json", "report.html", "grid.png", "convergence.svg",
                          "reference.exr", "reference.png", "uniform.exr", "uniform.png",
                          "uniform_error.png", "mis.exr", "mis_error.png", "cosine.png"})
        EXPECT_TRUE(fs::exists(dir / f)) << f;
    const json parsed = json::parse(read_text(dir / "report.json"));
    EXPECT_EQ(parsed["strategies"].size(), 3u);
    const ImageData exr = read_image(dir / "mis.exr");
    EXPECT_EQ(exr.width, 16);
    EXPECT_EQ(exr.height, 12);
    EXPECT_GE(exr.channel_index("variance.R"), 0);
    const ImageData png = read_image(dir / "uniform_error.png");
    EXPECT_EQ(png.width, 16);
    const ImageData grid = read_image(dir / "grid.png");
    EXPECT_GE(grid.width, 4 * 16);  // reference + 3 strategies side by side
    EXPECT_GT(grid.height, 12 + 2 * 3 + kGlyphHeight);
    const std::string svg = read_text(dir / "convergence.svg");
    EXPECT_EQ(svg.rfind("<svg", 0), 0u);
    EXPECT_NE(svg.find("</svg>"), std::string::npos);
    EXPECT_EQ(count(svg, "<polyline"), 3u);
    EXPECT_GT(count(svg, "class=\"xtick\""), 1u);
    EXPECT_GT(count(svg, "class=\"ytick\""), 1u);
    EXPECT_NE(svg.find(">mis<"), std::string::npos);
    const std::string html = read_text(dir / "report.html");
    EXPECT_NE(html.find("<svg"), std::string::npos);
    EXPECT_NE(html.find("src=\"grid.png\""), std::string::npos);
    EXPECT_NE(html.find("src=\"mis_error.png\""), std::string::npos);

    // The reference read back as an uploaded EXR gives the same numbers.
    ComparisonRequest again = req;
    again.reference.kind = ReferenceSpec::Kind::File;
    again.reference.file = dir / "reference.exr";
    again.strategies = parse_strategies("mis", "test");
    const ComparisonResult r2 = run_comparison(again);
    EXPECT_NEAR(r2.strategies[0].metrics.relmse, r.strategies[2].metrics.relmse,
                1e-5 * r.strategies[2].metrics.relmse);
    EXPECT_EQ(comparison_report_json(r2)["reference"]["source"], "file");

    // A strategy measured against its own image (same seed, its EXR as the reference) has zero
    // error: unbounded efficiency, written as null, and the best ratio.
    again.reference.file = dir / "mis.exr";
    again.strategies = parse_strategies("cosine,mis", "test");
    const ComparisonResult self = run_comparison(again);
    EXPECT_EQ(self.strategies[1].metrics.relmse, 0);
    EXPECT_TRUE(std::isinf(self.strategies[1].efficiency));
    EXPECT_EQ(self.strategies[1].efficiency_ratio, 1);
    EXPECT_EQ(self.strategies[0].efficiency_ratio, 0);
    const json sj = comparison_report_json(self);
    EXPECT_TRUE(sj["strategies"][1]["efficiency"].is_null());
    EXPECT_EQ(sj["strategies"][1]["efficiency_ratio"], 1);
    EXPECT_EQ(sj["strategies"][1]["biased"], false);
}

TEST(Comparison, WithoutReferenceTheErrorIsTheVarianceEstimate) {
    ComparisonRequest req = tiny_request();
    req.reference = {};
    req.strategies = parse_strategies("mis", "test");
    const ComparisonResult r = run_comparison(req);
    const json j = comparison_report_json(r);
    EXPECT_EQ(j["error_estimate"], "variance");
    EXPECT_EQ(j["reference"]["source"], "none");
    EXPECT_TRUE(j["strategies"][0]["smape"].is_null());
    EXPECT_TRUE(j["strategies"][0]["consistency"].is_null());
    EXPECT_NEAR(r.strategies[0].metrics.relmse, r.strategies[0].film.mean_relative_variance(),
                1e-12);
}

TEST(Comparison, UploadedReferenceOfTheWrongSizeIsAnInputError) {
    const fs::path p = test::output_dir() / "comparison_wrong_size.exr";
    write_image(p, Film(3, 3, false), 2.2f);
    EXPECT_THROW(read_reference_exr(p, 16, 12), InputError);
    const fs::path missing = test::output_dir() / "missing.exr";
    try {
        read_reference_exr(missing, 16, 12);
        ADD_FAILURE() << "a missing reference was read";
    } catch (const InputError& e) {
        // Located once: the location names the file, the message does not repeat it in front.
        const std::string what = e.what();
        EXPECT_EQ(what.rfind("--reference " + missing.string() + ": cannot read image: ", 0), 0u)
            << what;
    }
}

// A comparison interrupted twice (in the reference, then in the second strategy) and run again
// on its checkpoint folder goes on from its completed passes: the same films (to the float
// rounding of merging passes, the bound of FilmFile.ResumedRenderMatchesAnUninterruptedOne),
// the same sample counts and convergence series, and fewer samples rendered by the last run.
TEST(ComparisonCheckpoints, AnInterruptedComparisonResumesWhereItStopped) {
    ComparisonRequest req = tiny_request();
    req.budget.spp = 8;
    const ComparisonResult whole = run_comparison(req);

    req.checkpoint_dir = test::output_dir() / "comparison_checkpoints";
    fs::remove_all(req.checkpoint_dir);
    req.checkpoint_interval_s = 0;  // after every pass
    auto interrupted = [&](int stage, uint32_t spp) {
        RenderControl control;
        const ComparisonResult r = run_comparison(
            req,
            [&](const ComparisonProgress& p) {
                if (p.stage == stage && p.spp_done >= spp) control.cancel = true;
            },
            &control);
        EXPECT_TRUE(r.canceled);
        return r;
    };
    EXPECT_EQ(interrupted(0, 3).resumed_stages, 0);
    EXPECT_EQ(interrupted(2, 2).resumed_stages, 1);  // the reference, partly done
    const ComparisonResult resumed = run_comparison(req);
    ASSERT_FALSE(resumed.canceled);
    EXPECT_EQ(resumed.resumed_stages, 3);  // reference and uniform complete, cosine partly done

    EXPECT_EQ(resumed.reference.spp, whole.reference.spp);
    ASSERT_EQ(resumed.strategies.size(), whole.strategies.size());
    uint64_t whole_samples = 0;
    for (size_t i = 0; i < whole.strategies.size(); ++i) {
        const StrategyResult &a = whole.strategies[i], &b = resumed.strategies[i];
        SCOPED_TRACE(a.strategy.name);
        EXPECT_EQ(b.render.spp_done, a.render.spp_done);
        EXPECT_EQ(b.render.stats.samples, a.render.stats.samples);
        ASSERT_EQ(b.convergence.size(), a.convergence.size());
        for (size_t k = 0; k < a.convergence.size(); ++k)
            EXPECT_EQ(b.convergence[k].spp, a.convergence[k].spp);
        double max_rel = 0;
        for (int y = 0; y < a.film.height(); ++y)
            for (int x = 0; x < a.film.width(); ++x) {
                ASSERT_EQ(b.film.pixel(x, y).count, a.film.pixel(x, y).count);
                for (int c = 0; c < 3; ++c) {
                    const double u = a.film.pixel(x, y).mean[c], v = b.film.pixel(x, y).mean[c];
                    max_rel = std::max(max_rel, std::abs(u - v) / std::max(std::abs(u), 1e-6));
                }
            }
        EXPECT_LT(max_rel, 1e-5);
        EXPECT_NEAR(b.metrics.relmse, a.metrics.relmse, 1e-4 * a.metrics.relmse);
        whole_samples += a.render.stats.samples;
    }
    EXPECT_LT(resumed.samples_rendered, whole_samples);
    EXPECT_GT(resumed.samples_rendered, 0u);
}

TEST(ComparisonCheckpoints, ForeignOrTornStagesAreRenderedAgain) {
    const fs::path dir = test::output_dir() / "comparison_stage_files";
    fs::remove_all(dir);
    Film film(4, 3, false);
    film.pixel(1, 1).add(Rgb{1, 2, 3});
    StageState st;
    st.name = "mis";
    st.render.spp_done = 1;
    st.convergence = {{1, 0.5, 0.1, 0.2}};
    save_stage_checkpoint(dir, 1, st, film);
    const auto back = load_stage_checkpoint(dir, 1, "mis", 4, 3);
    ASSERT_TRUE(back);
    EXPECT_EQ(back->state.render.spp_done, 1u);
    ASSERT_EQ(back->state.convergence.size(), 1u);
    EXPECT_EQ(back->state.convergence[0].relmse, 0.2);
    EXPECT_EQ(back->film.pixel(1, 1).mean[2], 3.0f);

    EXPECT_FALSE(load_stage_checkpoint(dir, 1, "nee", 4, 3));  // another strategy's stage
    EXPECT_FALSE(load_stage_checkpoint(dir, 1, "mis", 5, 3));  // another film size
    EXPECT_FALSE(load_stage_checkpoint(dir, 0, "mis", 4, 3));  // no files
    // A crash between the film and the JSON write: they disagree on the spp.
    save_film(dir / "stage-1.film", film, 2);
    EXPECT_FALSE(load_stage_checkpoint(dir, 1, "mis", 4, 3));
    std::ofstream(dir / "stage-1.json") << "{\"name\": \"mis\", \"spp";
    EXPECT_FALSE(load_stage_checkpoint(dir, 1, "mis", 4, 3));
}

TEST(ComparisonFont, GlyphsAndUnknownCharacters) {
    EXPECT_NE(glyph_rows('A')[0], 0);
    for (int r = 0; r < kGlyphHeight; ++r) EXPECT_EQ(glyph_rows(' ')[r], 0);
    for (int r = 0; r < kGlyphHeight; ++r) EXPECT_EQ(glyph_rows('~')[r], glyph_rows('?')[r]);
    Rgb8Image img(text_width("mis", 1), kGlyphHeight);
    draw_text(img, 0, 0, "mis", 1, 255, 255, 255);
    int ink = 0;
    for (uint8_t v : img.rgb) ink += v == 255;
    EXPECT_GT(ink, 0);
}

}  // namespace
}  // namespace mist
