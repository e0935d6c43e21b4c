// Adaptive sampling against a uniform reference: the stopping rule looks at the estimate it
// stops (renderer/adaptive.h), so its bias is measured here with the comparison's consistency
// check (block and whole-image Z-tests), on the course's Cornell box.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <memory>

#include "compare/comparison.h"
#include "renderer/progressive.h"
#include "tests/support/render_helpers.h"
#include "tests/support/test_paths.h"

namespace mist {
namespace {

TEST(AdaptiveImage, AdaptiveRenderIsConsistentWithAUniformReference) {
    const auto t0 = std::chrono::steady_clock::now();
    test::LoadedScene s =
        test::load_test_file(test::cse168_dir() / "scenes/hw3/cornellSimple.test");
    test::scale_resolution(s.desc.camera, 48);
    const std::unique_ptr<Scene> scene = build_scene(s.desc);
    // The reference uses MIS, not the file's hemisphere sampling without NEE: every one of its
    // paths then sees the light, so no block of it rests on a few rare hits (with the file's
    // settings at 1024 spp, 0-2 of 36 blocks were left untestable, ESS < 50, by the seed alone).
    RenderSettings ref_settings = s.settings;
    ref_settings.seed = 99;
    ref_settings.nee = NeeMode::Mis;
    ref_settings.importance_sampling = DirectionSampling::Brdf;
    Film reference(scene->camera.width, scene->camera.height, false);
    render_progressive(*scene, ref_settings, reference, RenderBudget{1024, 0});

    RenderSettings adaptive = s.settings;
    adaptive.seed = 1;
    adaptive.target_error = 0.3f;
    Film film(scene->camera.width, scene->camera.height, false);
    const RenderResult r = render_progressive(*scene, adaptive, film, RenderBudget{4096, 0});
    const Consistency c = consistency_check(film, reference);
    const double pixels = double(film.width()) * film.height();
    std::printf(
        "target 0.3: %s after %u spp max, %.0f spp average; image |Z| %.2f (< %.2f), block "
        "|Z| %.2f (< %.2f), %zu blocks, %zu inconclusive: %s (%.1f s)\n",
        r.converged ? "converged" : "not converged", r.spp_done, double(r.stats.samples) / pixels,
        c.image_z, c.image_z_crit, c.block_z, c.block_z_crit, c.blocks, c.blocks_inconclusive,
        c.verdict().c_str(), test::seconds_since(t0));
    // Not every pixel gets there (a firefly keeps its 3x3 neighbourhood going), but most stop
    // early: adaptive for real, on average well under the most any pixel took.
    EXPECT_LT(double(r.stats.samples) / pixels, 0.75 * r.spp_done);
    EXPECT_FALSE(c.biased());
    EXPECT_EQ(c.blocks_inconclusive, 0u);
}

}  // namespace
}  // namespace mist
