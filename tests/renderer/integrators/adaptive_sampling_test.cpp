// Adaptive sampling (renderer/adaptive.h): which pixels stop, that a render stops once every
// pixel meets the target, that it spends fewer samples than a uniform render, and that the
// image is the same whatever the thread count.
#include "renderer/adaptive.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <memory>

#include "renderer/progressive.h"
#include "tests/support/render_helpers.h"
#include "tests/support/small_scenes.h"

namespace mist {
namespace {

PixelStats stats(float mean, float variance_of_mean, uint32_t n) {
    PixelStats p;
    p.count = n;
    p.mean = {mean, mean, mean};
    const float m2 = variance_of_mean * float(n) * float(n - 1);
    p.m2 = {m2, m2, m2};
    return p;
}

TEST(AdaptiveSampling, PixelsStopWithTheirNeighbourhood) {
    Film film(5, 1, false);
    // Relative error sqrt(var / (mean^2 + 0.01)): 0.01 everywhere but pixel 4 (0.5).
    for (int x = 0; x < 5; ++x) film.pixel(x, 0) = stats(1.0f, 1.01e-4f, 64);
    film.pixel(4, 0) = stats(1.0f, 0.2525f, 64);
    std::vector<uint8_t> active;
    EXPECT_EQ(update_active_pixels(film, 0.05f, active), 2u);  // pixel 4 and its neighbour 3
    EXPECT_EQ(active, (std::vector<uint8_t>{0, 0, 0, 1, 1}));
    EXPECT_EQ(update_active_pixels(film, 0.6f, active), 0u);
    // Below kAdaptiveMinSpp samples every pixel goes on, whatever its variance says.
    film.pixel(0, 0) = stats(1.0f, 0.0f, kAdaptiveMinSpp - 1);
    EXPECT_EQ(update_active_pixels(film, 0.6f, active), 2u);
    // Target 0: adaptive sampling off, every pixel active.
    EXPECT_EQ(update_active_pixels(film, 0.0f, active), 5u);
}

struct AdaptiveRun {
    Film film;
    RenderResult result;
};

AdaptiveRun render_adaptive(float target, uint32_t max_spp, int threads) {
    test::LoadedScene s =
        test::load_test_text(test::small_box_test(24, 18, "integrator pathtracer\nmaxdepth 3\n"));
    s.settings.seed = 5;
    s.settings.target_error = target;
    const std::unique_ptr<Scene> scene = build_scene(s.desc);
    AdaptiveRun run{Film(24, 18, false), {}};
    tbb::task_arena arena(threads);
    arena.execute([&] {
        run.result = render_progressive(*scene, s.settings, run.film, RenderBudget{max_spp, 0});
    });
    return run;
}

TEST(AdaptiveSampling, StopsWhenEveryPixelMeetsTheTarget) {
    const AdaptiveRun r = render_adaptive(0.1f, 1u << 16, 2);
    ASSERT_TRUE(r.result.converged);
    EXPECT_EQ(r.result.active_pixels, 0u);
    EXPECT_LT(r.result.spp_done, 1u << 16);
    const uint64_t pixels = 24 * 18;
    // Some pixels needed far more samples than others: that is the point.
    uint32_t least = UINT32_MAX, most = 0;
    for (int y = 0; y < 18; ++y)
        for (int x = 0; x < 24; ++x) {
            const PixelStats& p = r.film.pixel(x, y);
            least = std::min(least, p.count);
            most = std::max(most, p.count);
            const Rgb v = p.variance_of_mean();
            double rel = 0;
            for (int c = 0; c < 3; ++c) rel += v[c] / (p.mean[c] * p.mean[c] + kAdaptiveEps);
            EXPECT_LE(std::sqrt(rel / 3), 0.1 * (1 + 1e-5)) << x << "," << y;
        }
    EXPECT_GE(least, kAdaptiveMinSpp);
    // A pixel may stop before the last pass while its neighbours go on (the 3x3 rule), so the
    // pixel with the most samples need not have taken every pass; every sample taken is in the
    // film (none of this scene's is invalid).
    EXPECT_LE(most, r.result.spp_done);
    uint64_t in_film = 0;
    for (int y = 0; y < 18; ++y)
        for (int x = 0; x < 24; ++x) in_film += r.film.pixel(x, y).count;
    EXPECT_EQ(
        r.result.stats.invalid.nan + r.result.stats.invalid.inf + r.result.stats.invalid.negative,
        0u);
    EXPECT_EQ(in_film, r.result.stats.samples);
    EXPECT_GT(most, 4 * least);
    EXPECT_LT(r.result.stats.samples, uint64_t(most) * pixels);
}

TEST(AdaptiveSampling, SameImageForAnyThreadCount) {
    const AdaptiveRun a = render_adaptive(0.1f, 4096, 1), b = render_adaptive(0.1f, 4096, 2);
    EXPECT_EQ(a.result.spp_done, b.result.spp_done);
    EXPECT_EQ(a.result.stats.samples, b.result.stats.samples);
    for (int y = 0; y < 18; ++y)
        for (int x = 0; x < 24; ++x) {
            ASSERT_EQ(a.film.pixel(x, y).count, b.film.pixel(x, y).count);
            for (int c = 0; c < 3; ++c)
                ASSERT_EQ(a.film.pixel(x, y).mean[c], b.film.pixel(x, y).mean[c]);
        }
}

}  // namespace
}  // namespace mist
