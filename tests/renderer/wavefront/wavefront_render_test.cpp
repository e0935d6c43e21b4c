// The wavefront kernel's pass contract (renderer/wavefront/wavefront_render.h): it runs where
// it can and says why where it cannot, honours the adaptive sampler's active pixels and a
// cancellation, counts rays and samples as the specialised kernel does, and drops invalid
// samples by kind. Its images are tested against references in consistency_image_test.cpp.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "formats/settings.h"
#include "renderer/render.h"
#include "renderer/wavefront/wavefront_render.h"
#include "tests/support/render_helpers.h"
#include "tests/support/small_scenes.h"

namespace mist {
namespace {

struct Built {
    test::LoadedScene loaded;
    std::unique_ptr<Scene> scene;
};

Built small_box(const std::string& extra = "") {
    Built b;
    b.loaded = test::load_test_text(
        test::small_box_test(20, 12, "integrator pathtracer\nmaxdepth 3\n" + extra));
    b.loaded.settings.kernel = KernelChoice::Wavefront;
    b.loaded.settings.seed = 5;
    b.scene = build_scene(b.loaded.desc);
    return b;
}

TEST(WavefrontRender, RunsWhereItCanAndSaysWhyWhereItCannot) {
    if (!wavefront_available()) {
        const Built b = small_box();
        EXPECT_NE(wavefront_fallback_reason(*b.scene, b.loaded.settings), "");
        GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    }
    Built b = small_box();
    EXPECT_EQ(wavefront_fallback_reason(*b.scene, b.loaded.settings), "");
    Film film(b.scene->camera.width, b.scene->camera.height, false);
    EXPECT_TRUE(render_pass(*b.scene, b.loaded.settings, film, 0, 2).wavefront);

    // Only another integrator: no kernel of the path tracer renders it.
    RenderSettings direct = b.loaded.settings;
    apply_settings(direct, {{"integrator", "direct", "t"}});
    EXPECT_EQ(wavefront_fallback_reason(*b.scene, direct), "the integrator is not pathtracer");
    // Technique AOVs: into the film's AOV images (their values: wavefront_nee_image_test).
    RenderSettings aovs = b.loaded.settings;
    apply_settings(aovs, {{"technique_aovs", "on", "t"}});
    EXPECT_EQ(wavefront_fallback_reason(*b.scene, aovs), "");
    Film aov_film(b.scene->camera.width, b.scene->camera.height, true);
    const PassStats aov_stats = render_pass(*b.scene, aovs, aov_film, 0, 2);
    EXPECT_TRUE(aov_stats.wavefront);
    EXPECT_EQ(aov_film.nee(3, 3).count, 2u);
    EXPECT_EQ(aov_film.bsdf(3, 3).count, 2u);
    // Rendered by the wavefront kernel (their images: wavefront_*_image_test).
    // small_box's NEE is off: the delta lights are sampled at every vertex.
    const Built delta = small_box("directional 0 1 1 0.3 0.3 0.3\npoint 0 1 1 1 1 1\n");
    EXPECT_EQ(delta.loaded.settings.nee, NeeMode::Off);
    EXPECT_EQ(wavefront_fallback_reason(*delta.scene, delta.loaded.settings), "");
    const Built emissive = small_box("emission 0.5 0.2 0.1\n");
    EXPECT_EQ(wavefront_fallback_reason(*emissive.scene, emissive.loaded.settings), "");
    const Built smooth = small_box(
        "maxvertnorms 3\nvertexnormal 0 0 0 0 1 0\n"
        "vertexnormal 1 0 0 0 1 0\nvertexnormal 0 0 1 0 1 0\n"
        "trinormal 0 1 2\n");
    ASSERT_FALSE(smooth.scene->meshes.empty());
    EXPECT_EQ(wavefront_fallback_reason(*smooth.scene, smooth.loaded.settings), "");
}

TEST(WavefrontRender, TakesSamplesOnlyInActivePixelsAndCountsThem) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    const Built b = small_box();
    const int w = b.scene->camera.width, h = b.scene->camera.height;
    std::vector<uint8_t> active(size_t(w) * size_t(h), 0);
    size_t on = 0;
    for (size_t i = 0; i < active.size(); ++i)
        if (i % 3 == 0 || i % 7 == 0) active[i] = 1, ++on;
    Film film(w, h, false);
    // Two passes, as the adaptive sampler runs them: samples [0, 3) then [3, 8).
    PassStats stats = render_pass(*b.scene, b.loaded.settings, film, 0, 3, nullptr, &active);
    stats.add(render_pass(*b.scene, b.loaded.settings, film, 3, 5, nullptr, &active), w);
    EXPECT_EQ(stats.samples, on * 8);
    EXPECT_GE(stats.rays, stats.samples);  // a camera ray per sample, at least
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            EXPECT_EQ(film.pixel(x, y).count, active[size_t(y) * size_t(w) + size_t(x)] ? 8u : 0u)
                << x << "," << y;
}

TEST(WavefrontRender, StopsAtACancellation) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    const Built b = small_box();
    Film film(b.scene->camera.width, b.scene->camera.height, false);
    RenderControl control;
    control.cancel = true;
    const PassStats stats = render_pass(*b.scene, b.loaded.settings, film, 0, 4, &control);
    EXPECT_TRUE(stats.canceled);
    EXPECT_EQ(stats.samples, 0u);
    EXPECT_EQ(control.tiles_done.load(), 0u);
}

TEST(WavefrontRender, SplitPassesTakeTheSameSamples) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    // Each sample's random numbers depend on (seed, pixel, sample index) only, so samples
    // [0, 6) in one pass or in passes of 2 and 4 give the same pixel means up to the rounding
    // of the merge.
    const Built b = small_box();
    Film one(b.scene->camera.width, b.scene->camera.height, false), split = one;
    render_pass(*b.scene, b.loaded.settings, one, 0, 6);
    render_pass(*b.scene, b.loaded.settings, split, 0, 2);
    render_pass(*b.scene, b.loaded.settings, split, 2, 4);
    for (int y = 0; y < one.height(); ++y)
        for (int x = 0; x < one.width(); ++x)
            for (int c = 0; c < 3; ++c) {
                const float a = one.pixel(x, y).mean[c], s = split.pixel(x, y).mean[c];
                EXPECT_NEAR(a, s, 1e-5f * std::max(1.0f, a)) << x << "," << y;
            }
}

}  // namespace
}  // namespace mist
