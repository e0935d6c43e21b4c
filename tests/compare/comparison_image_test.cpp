// Comparison jobs on the course scenes: the lecture's orderings of the strategies as
// statistically robust facts (fixed seeds, thresholds from the statistics, not tuned).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "compare/comparison.h"
#include "renderer/scene/scene.h"
#include "tests/support/render_helpers.h"
#include "tests/support/test_paths.h"

namespace mist {
namespace {

// One-sided level of the paired tests below: P(Z > 4) = 3e-5 under "no difference".
constexpr double kPairedZ = 4.0;

ComparisonRequest course_request(const char* file, int width, const char* strategies, uint32_t spp,
                                 uint32_t reference_spp) {
    test::LoadedScene s = test::load_test_file(test::cse168_dir() / "scenes" / file);
    test::scale_resolution(s.desc.camera, width);
    ComparisonRequest req;
    req.scene = s.desc;
    req.base = s.settings;
    req.base.seed = 1234;
    req.strategies = parse_strategies(strategies, "test");
    req.budget.spp = spp;
    req.reference.kind = ReferenceSpec::Kind::Render;
    req.reference.spp = reference_spp;
    return req;
}

// Paired test over pixels that strategy `worse` has a larger relMSE than `better`: with
// d_i = relMSE_worse(i) - relMSE_better(i), pixels are rendered independently (the random
// numbers depend on (seed, pixel, sample)), so the d_i are independent and, by the CLT for
// independent summands, mean(d) / (sd(d) / sqrt(N)) is approximately standard normal when the
// expected relMSEs are equal. The reference's own error is common to both and cancels in
// expectation (E (x - r)^2 = var x + E (r - mu)^2 for independent x, r), so a modest reference
// suffices. Squared errors are heavy-tailed at low spp (rare light hits), which costs power:
// the sizes below were chosen for power (many pixels, spp past the firefly regime), the
// threshold stays kPairedZ.
double paired_z(const ComparisonResult& r, const StrategyResult& worse,
                const StrategyResult& better) {
    double sum = 0, sum2 = 0;
    const double n = double(r.width) * r.height;
    for (int y = 0; y < r.height; ++y)
        for (int x = 0; x < r.width; ++x) {
            const double d = pixel_relmse(worse.film, &r.reference.film, x, y) -
                             pixel_relmse(better.film, &r.reference.film, x, y);
            sum += d, sum2 += d * d;
        }
    const double mean = sum / n, var = (sum2 - sum * sum / n) / (n - 1);
    return mean / std::sqrt(var / n);
}

const StrategyResult& find(const ComparisonResult& r, const std::string& name) {
    for (const StrategyResult& s : r.strategies)
        if (s.strategy.name == name) return s;
    throw std::runtime_error("no strategy " + name);
}

TEST(ComparisonImage, CosineBeatsUniformOnDiffuseCornellBox) {
    const auto t0 = std::chrono::steady_clock::now();
    const ComparisonResult r =
        run_comparison(course_request("hw3/cornellSimple.test", 64, "uniform,cosine", 256, 256));
    const StrategyResult& u = find(r, "uniform");
    const StrategyResult& c = find(r, "cosine");
    const double z = paired_z(r, u, c);
    std::printf(
        "cornellSimple 64px 256spp: relMSE uniform %.4g cosine %.4g, paired z %.2f (%.2f s)\n",
        u.metrics.relmse, c.metrics.relmse, z, test::seconds_since(t0));
    EXPECT_LT(c.metrics.relmse, u.metrics.relmse);
    EXPECT_GT(z, kPairedZ);
}

TEST(ComparisonImage, MisBeatsNeeAndBrdfOnVeachScene) {
    const auto t0 = std::chrono::steady_clock::now();
    const ComparisonResult r =
        run_comparison(course_request("hw4/mis.test", 96, "brdf,nee,mis", 64, 256));
    const StrategyResult& b = find(r, "brdf");
    const StrategyResult& n = find(r, "nee");
    const StrategyResult& m = find(r, "mis");
    const double zb = paired_z(r, b, m), zn = paired_z(r, n, m);
    std::printf(
        "mis.test 96px 64spp: relMSE brdf %.4g nee %.4g mis %.4g, paired z %.2f %.2f (%.2f s)\n",
        b.metrics.relmse, n.metrics.relmse, m.metrics.relmse, zb, zn, test::seconds_since(t0));
    EXPECT_LT(m.metrics.relmse, b.metrics.relmse);
    EXPECT_LT(m.metrics.relmse, n.metrics.relmse);
    EXPECT_GT(zb, kPairedZ);
    EXPECT_GT(zn, kPairedZ);
}

// "MIS is within noise of the better technique on every plate": the four Veach plates are
// found by casting each pixel's centre ray and reading the material it hits (the plates differ
// only in roughness). Per plate, the paired statistic of relMSE(mis) - relMSE(better of nee and
// brdf on that plate) must not show MIS worse at the kPairedZ level. Picking the better one
// from the same data can only make MIS look worse, so the test is conservative.
TEST(ComparisonImage, MisIsWithinNoiseOfTheBetterTechniqueOnEveryVeachPlate) {
    const ComparisonRequest req = course_request("hw4/mis.test", 96, "brdf,nee,mis", 64, 256);
    const ComparisonResult r = run_comparison(req);
    const auto scene = build_scene(req.scene);
    const float roughness[4] = {0.0005f, 0.008f, 0.07f, 0.15f};
    std::vector<int> plate(size_t(r.width) * r.height, -1);
    TraceCounters counters;
    for (int y = 0; y < r.height; ++y)
        for (int x = 0; x < r.width; ++x) {
            SurfaceHit hit;
            if (!scene->intersect(scene->camera.generate_ray(float(x) + 0.5f, float(y) + 0.5f), hit,
                                  counters))
                continue;
            if (hit.light >= 0 || hit.material >= req.scene.materials.size()) continue;
            const MaterialDesc& m = req.scene.materials[hit.material];
            for (int k = 0; k < 4; ++k)
                if (m.brdf == BrdfKind::Ggx && m.roughness == roughness[k] && m.specular.r == 0.8f)
                    plate[size_t(y) * r.width + x] = k;
        }
    const StrategyResult& b = find(r, "brdf");
    const StrategyResult& n = find(r, "nee");
    const StrategyResult& m = find(r, "mis");
    for (int k = 0; k < 4; ++k) {
        // Mean relMSE per strategy on this plate, then the paired statistic against the better.
        double sum_b = 0, sum_n = 0, count = 0;
        for (int y = 0; y < r.height; ++y)
            for (int x = 0; x < r.width; ++x)
                if (plate[size_t(y) * r.width + x] == k) {
                    sum_b += pixel_relmse(b.film, &r.reference.film, x, y);
                    sum_n += pixel_relmse(n.film, &r.reference.film, x, y);
                    ++count;
                }
        ASSERT_GT(count, 50) << "plate " << k << " not found in the image";
        const StrategyResult& better = sum_b < sum_n ? b : n;
        double sum = 0, sum2 = 0;
        for (int y = 0; y < r.height; ++y)
            for (int x = 0; x < r.width; ++x)
                if (plate[size_t(y) * r.width + x] == k) {
                    const double d = pixel_relmse(m.film, &r.reference.film, x, y) -
                                     pixel_relmse(better.film, &r.reference.film, x, y);
                    sum += d, sum2 += d * d;
                }
        const double mean = sum / count, var = (sum2 - sum * sum / count) / (count - 1);
        const double z = var > 0 ? mean / std::sqrt(var / count) : 0.0;
        std::printf("plate %d (alpha %g, %d px): relMSE brdf %.4g nee %.4g mis-vs-%s z %.2f\n", k,
                    roughness[k], int(count), sum_b / count, sum_n / count,
                    better.strategy.name.c_str(), z);
        EXPECT_LT(z, kPairedZ) << "MIS is significantly worse than " << better.strategy.name
                               << " on plate " << k;
    }
}

// Every preset is unbiased, so none may be flagged. The Z-test assumes a normal pixel mean;
// uniform hemisphere sampling without NEE finds the light with probability about 1% per
// bounce from the floor (the light's solid angle, ~0.06 sr, over 2 pi), so 4096 spp give
// ~40 hits per pixel: enough for the CLT, where at 256 spp a pixel would often see none.
TEST(ComparisonImage, EveryPresetIsConsistentWithTheReference) {
    const auto t0 = std::chrono::steady_clock::now();
    const ComparisonResult r = run_comparison(course_request(
        "hw3/cornellSimple.test", 16, "uniform,cosine,brdf,nee,mis-balance,mis", 4096, 8192));
    for (const StrategyResult& s : r.strategies) {
        ASSERT_TRUE(s.consistency);
        std::printf(
            "%-12s pixels passing %.4f (%zu tested, %zu untested), image |Z| %.2f (< %.2f), "
            "block |Z| %.2f (< %.2f), relMSE %.3g\n",
            s.strategy.name.c_str(), s.consistency->share(), s.consistency->tested,
            s.consistency->untested, s.consistency->image_z, s.consistency->image_z_crit,
            s.consistency->block_z, s.consistency->block_z_crit, s.metrics.relmse);
        EXPECT_FALSE(s.consistency->biased()) << s.strategy.name;
        EXPECT_GT(s.consistency->tested, size_t(0.9 * r.width * r.height)) << s.strategy.name;
    }
    std::printf("(%.2f s)\n", test::seconds_since(t0));
}

// The defect this guards against: at 64 spp a per-pixel Z-test flagged MIS itself against an
// MIS reference (heavy-tailed pixel means). The block and whole-image tests of the flag must
// call it consistent on the Cornell box and the Veach scene, where its block sums are normal.
TEST(ComparisonImage, MisAtLowSppIsConsistentWithAnMisReference) {
    for (const char* file : {"hw3/cornellSimple.test", "hw4/mis.test"}) {
        const auto t0 = std::chrono::steady_clock::now();
        const ComparisonResult r = run_comparison(course_request(file, 64, "mis", 64, 512));
        const Consistency& c = *r.strategies.at(0).consistency;
        std::printf(
            "%s 64px 64 spp: pixels passing %.3f, image |Z| %.2f (< %.2f), %zu blocks (%zu "
            "inconclusive) max |Z| %.2f (< %.2f), %s (%.2f s)\n",
            file, c.share(), c.image_z, c.image_z_crit, c.blocks, c.blocks_inconclusive, c.block_z,
            c.block_z_crit, c.verdict().c_str(), test::seconds_since(t0));
        EXPECT_EQ(c.verdict(), "consistent") << file;
        EXPECT_GT(c.blocks, 3 * c.blocks_inconclusive) << file;
    }
}

// Power: a strategy that really is biased must be flagged at the same low budget. Paths cut at
// two bounces instead of the scene's five lose the light of the longer paths (a few percent
// of the image, most of it where only interreflection reaches).
TEST(ComparisonImage, ShorterPathsAreFlaggedBiased) {
    ComparisonRequest req = course_request("hw3/cornellSimple.test", 48, "mis", 64, 256);
    Strategy cut = req.strategies.at(0);
    cut.name = "mis-depth-2";
    cut.overrides.push_back({"max_depth", "2", "test"});
    req.strategies.push_back(cut);
    const ComparisonResult r = run_comparison(req);
    const Consistency& c = *find(r, "mis-depth-2").consistency;
    std::printf("max_depth 2 against 5: image |Z| %.1f, block |Z| %.1f, %s\n", c.image_z, c.block_z,
                c.verdict().c_str());
    EXPECT_TRUE(c.biased());
    EXPECT_GT(c.image_z, c.image_z_crit);
    EXPECT_FALSE(find(r, "mis").consistency->biased());
}

}  // namespace
}  // namespace mist
