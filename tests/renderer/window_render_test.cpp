// Rendering a window of the image into a window-sized film (render.h), as a render farm's work
// units do: the window's pixels are the full render's bit for bit with every kernel and
// sampler, a job split into windows x sample ranges merges back into the full render, and
// adaptive sampling and its active mask work in window coordinates.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "formats/settings.h"
#include "renderer/adaptive.h"
#include "renderer/progressive.h"
#include "renderer/render.h"
#include "renderer/wavefront/wavefront_render.h"
#include "tests/support/render_helpers.h"
#include "tests/support/small_scenes.h"

namespace mist {
namespace {

// Neither side a multiple of kTileSize, so the windows at the right and bottom edges are
// clipped tiles.
constexpr int kWidth = 45, kHeight = 38;

struct Built {
    test::LoadedScene loaded;
    std::unique_ptr<Scene> scene;
};

Built small_box(KernelChoice kernel, const char* sampler, bool aovs) {
    Built b;
    b.loaded = test::load_test_text(
        test::small_box_test(kWidth, kHeight, "integrator pathtracer\nmaxdepth 3\n"));
    apply_settings(b.loaded.settings, {{"nee", "mis", "test"},
                                       {"sampler", sampler, "test"},
                                       {"technique_aovs", aovs ? "on" : "off", "test"}});
    b.loaded.settings.kernel = kernel;
    b.loaded.settings.seed = 7;
    b.scene = build_scene(b.loaded.desc);
    return b;
}

bool same_bits(const PixelStats& a, const PixelStats& b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

/// Every pixel of `part` (count, mean and M2, and the AOVs) has the bits of the same pixel of
/// `full`.
void expect_same_pixels(const Film& part, const Film& full, const std::string& what) {
    ASSERT_EQ(part.has_technique_aovs(), full.has_technique_aovs());
    const PixelRect w = part.window();
    for (int y = w.y0; y < w.y1; ++y)
        for (int x = w.x0; x < w.x1; ++x) {
            ASSERT_TRUE(same_bits(part.pixel(x, y), full.pixel(x, y)))
                << what << ", pixel " << x << "," << y;
            if (part.has_technique_aovs()) {
                ASSERT_TRUE(same_bits(part.nee(x, y), full.nee(x, y))) << what << " nee";
                ASSERT_TRUE(same_bits(part.bsdf(x, y), full.bsdf(x, y))) << what << " bsdf";
            }
        }
}

const char* name(KernelChoice k) {
    return k == KernelChoice::General       ? "general"
           : k == KernelChoice::Specialized ? "specialized"
                                            : "wavefront";
}

/// One pass of samples [2, 5) over the whole image and over windows of it, each window
/// compared with the same pixels of the whole.
void expect_windows_match_full(KernelChoice kernel, const std::vector<PixelRect>& windows) {
    for (const char* sampler : {"independent", "sobol"}) {
        const Built b = small_box(kernel, sampler, true);
        const RenderSettings& s = b.loaded.settings;
        Film full(kWidth, kHeight, true);
        const PassStats full_stats = render_pass(*b.scene, s, full, 2, 3);
        EXPECT_EQ(full_stats.wavefront, kernel == KernelChoice::Wavefront);
        for (const PixelRect& w : windows) {
            const std::string what = std::string(name(kernel)) + ", " + sampler + ", window [" +
                                     std::to_string(w.x0) + ", " + std::to_string(w.x1) + ") x [" +
                                     std::to_string(w.y0) + ", " + std::to_string(w.y1) + ")";
            Film part(w, true);
            const PassStats stats = render_pass(*b.scene, s, part, 2, 3);
            EXPECT_EQ(stats.wavefront, kernel == KernelChoice::Wavefront) << what;
            EXPECT_EQ(stats.samples, w.pixel_count() * 3) << what;
            EXPECT_EQ(stats.invalid.total(), 0u) << what;
            expect_same_pixels(part, full, what);
        }
    }
}

// Aligned to the tiles (as a farm's units are): an inner one, one touching the right and
// bottom edges (13 x 22), a row of tiles, the whole image.
const std::vector<PixelRect> kAlignedWindows = {
    {16, 16, 32, 32}, {32, 16, kWidth, kHeight}, {0, 32, kWidth, kHeight}, {0, 0, kWidth, kHeight}};

TEST(WindowRender, GeneralKernelGivesTheFullRendersPixels) {
    std::vector<PixelRect> windows = kAlignedWindows;
    // The scalar kernels render each pixel alone: any window, aligned or not, gives its bits.
    windows.push_back({5, 3, 27, 20});
    expect_windows_match_full(KernelChoice::General, windows);
}

TEST(WindowRender, SpecializedKernelGivesTheFullRendersPixels) {
    std::vector<PixelRect> windows = kAlignedWindows;
    windows.push_back({5, 3, 27, 20});
    expect_windows_match_full(KernelChoice::Specialized, windows);
}

TEST(WindowRender, WavefrontKernelGivesTheFullRendersPixels) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    const Built b = small_box(KernelChoice::Wavefront, "sobol", true);
    ASSERT_EQ(wavefront_fallback_reason(*b.scene, b.loaded.settings), "");
    expect_windows_match_full(KernelChoice::Wavefront, kAlignedWindows);
}

/// A job as a farm renders it: the image in tile-aligned windows, each rendered over sample
/// ranges [0, 3) and [3, 8) into its own film, the films merged into the job's film.
void expect_split_job_matches_full(KernelChoice kernel) {
    const std::vector<PixelRect> windows = {{0, 0, 32, 16},   {32, 0, 45, 16}, {0, 16, 32, 32},
                                            {32, 16, 45, 32}, {0, 32, 32, 38}, {32, 32, 45, 38}};
    const uint32_t ranges[][2] = {{0, 3}, {3, 8}};
    for (const char* sampler : {"independent", "sobol"}) {
        SCOPED_TRACE(std::string(name(kernel)) + ", " + sampler);
        const Built b = small_box(kernel, sampler, true);
        const RenderSettings& s = b.loaded.settings;
        // units[r][w]: window w over sample range r.
        std::vector<std::vector<Film>> units(2);
        for (int r = 0; r < 2; ++r)
            for (const PixelRect& w : windows) {
                Film& unit = units[size_t(r)].emplace_back(w, true);
                render_pass(*b.scene, s, unit, ranges[r][0], ranges[r][1] - ranges[r][0]);
            }
        // The ranges of a pixel in order; the windows in one order, then the reverse.
        Film job(kWidth, kHeight, true), reversed(kWidth, kHeight, true);
        for (int r = 0; r < 2; ++r)
            for (const Film& unit : units[size_t(r)]) job.merge_window(unit);
        for (size_t w = windows.size(); w-- > 0;)
            for (int r = 0; r < 2; ++r) reversed.merge_window(units[size_t(r)][w]);
        expect_same_pixels(job, reversed, "windows merged in reverse order");

        // Rendered whole in the same two passes: the same merges of the same numbers.
        Film two_passes(kWidth, kHeight, true);
        render_pass(*b.scene, s, two_passes, 0, 3);
        render_pass(*b.scene, s, two_passes, 3, 5);
        expect_same_pixels(job, two_passes, "the whole image in the same two passes");

        // In one pass: the same samples, so the same counts, and means equal up to the float
        // rounding of the pairwise merge (a few ulps; bound relative 1e-5).
        Film one_pass(kWidth, kHeight, true);
        render_pass(*b.scene, s, one_pass, 0, 8);
        double worst = 0;
        for (int y = 0; y < kHeight; ++y)
            for (int x = 0; x < kWidth; ++x) {
                const PixelStats &a = job.pixel(x, y), &o = one_pass.pixel(x, y);
                ASSERT_EQ(a.count, o.count) << x << "," << y;
                ASSERT_EQ(a.count, 8u) << x << "," << y;
                ASSERT_EQ(job.nee(x, y).count, one_pass.nee(x, y).count);
                for (int c = 0; c < 3; ++c) {
                    const double d = std::abs(double(a.mean[c]) - double(o.mean[c]));
                    ASSERT_LE(d, 1e-5 * std::abs(double(o.mean[c]))) << x << "," << y;
                    if (o.mean[c] != 0) worst = std::max(worst, d / std::abs(double(o.mean[c])));
                }
            }
        std::printf(
            "%s, %s: one pass against the merged units, largest relative mean "
            "difference %.3g\n",
            name(kernel), sampler, worst);
    }
}

TEST(WindowRender, SplitJobMergesToTheFullRenderGeneral) {
    expect_split_job_matches_full(KernelChoice::General);
}
TEST(WindowRender, SplitJobMergesToTheFullRenderSpecialized) {
    expect_split_job_matches_full(KernelChoice::Specialized);
}
TEST(WindowRender, SplitJobMergesToTheFullRenderWavefront) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    expect_split_job_matches_full(KernelChoice::Wavefront);
}

TEST(WindowRender, ActiveMaskIsIndexedByTheWindow) {
    const PixelRect w{16, 16, kWidth, kHeight};
    std::vector<uint8_t> active(w.pixel_count(), 0);
    for (size_t i = 0; i < active.size(); ++i) active[i] = i % 3 == 0 || i % 7 == 0;
    for (KernelChoice kernel : {KernelChoice::Specialized, KernelChoice::Wavefront}) {
        if (kernel == KernelChoice::Wavefront && !wavefront_available()) continue;
        SCOPED_TRACE(name(kernel));
        const Built b = small_box(kernel, "independent", false);
        Film part(w, false), full(kWidth, kHeight, false);
        const PassStats stats =
            render_pass(*b.scene, b.loaded.settings, part, 0, 2, nullptr, &active);
        render_pass(*b.scene, b.loaded.settings, full, 0, 2);
        size_t on = 0;
        for (int y = w.y0; y < w.y1; ++y)
            for (int x = w.x0; x < w.x1; ++x) {
                const bool a = active[size_t(y - w.y0) * size_t(w.width()) + size_t(x - w.x0)];
                on += a;
                ASSERT_EQ(part.pixel(x, y).count, a ? 2u : 0u) << x << "," << y;
                // An active pixel's samples are the ones the full render gave it.
                if (a) {
                    ASSERT_TRUE(same_bits(part.pixel(x, y), full.pixel(x, y))) << x << "," << y;
                }
            }
        EXPECT_EQ(stats.samples, on * 2);
    }
}

TEST(WindowRender, RefusesWindowsOutsideTheImageAndMasksOfAnotherSize) {
    const Built b = small_box(KernelChoice::Specialized, "independent", false);
    const RenderSettings& s = b.loaded.settings;
    Film wider(PixelRect{32, 0, 48, 16}, false), lower(PixelRect{0, 32, 16, 48}, false);
    EXPECT_THROW(render_pass(*b.scene, s, wider, 0, 1), std::invalid_argument);
    EXPECT_THROW(render_pass(*b.scene, s, lower, 0, 1), std::invalid_argument);
    Film part(PixelRect{16, 16, 32, 32}, false);
    // A mask of the whole image, as a full film's would be.
    const std::vector<uint8_t> image_mask(size_t(kWidth) * kHeight, 1);
    EXPECT_THROW(render_pass(*b.scene, s, part, 0, 1, nullptr, &image_mask), std::invalid_argument);
    EXPECT_EQ(part.pixel(16, 16).count, 0u);
}

TEST(WindowRender, AdaptiveNeighbourhoodStaysInTheWindow) {
    // adaptive_sampling_test's 5 x 1 film, as a window at (10, 7) of a larger image: the same
    // decisions, the neighbourhood clamped to the window's pixels.
    Film film(PixelRect{10, 7, 15, 8}, false);
    const auto stats = [](float variance_of_mean) {
        PixelStats p;
        p.count = 64;
        p.mean = {1, 1, 1};
        const float m2 = variance_of_mean * 64.0f * 63.0f;
        p.m2 = {m2, m2, m2};
        return p;
    };
    for (int x = 10; x < 15; ++x) film.pixel(x, 7) = stats(1.01e-4f);
    film.pixel(14, 7) = stats(0.2525f);
    std::vector<uint8_t> active;
    EXPECT_EQ(update_active_pixels(film, 0.05f, active), 2u);
    EXPECT_EQ(active, (std::vector<uint8_t>{0, 0, 0, 1, 1}));
}

TEST(WindowRender, AdaptiveWindowRenderIsDeterministic) {
    const PixelRect w{16, 16, kWidth, kHeight};
    for (KernelChoice kernel : {KernelChoice::Specialized, KernelChoice::Wavefront}) {
        if (kernel == KernelChoice::Wavefront && !wavefront_available()) continue;
        SCOPED_TRACE(name(kernel));
        Built b = small_box(kernel, "independent", false);
        b.loaded.settings.target_error = 0.1f;
        const auto run = [&](Film& film) {
            return render_progressive(*b.scene, b.loaded.settings, film, RenderBudget{512, 0});
        };
        Film first(w, false), second(w, false);
        const RenderResult a = run(first), r = run(second);
        EXPECT_EQ(a.spp_done, r.spp_done);
        EXPECT_EQ(a.stats.samples, r.stats.samples);
        EXPECT_EQ(a.active_pixels, r.active_pixels);
        EXPECT_LE(a.active_pixels, w.pixel_count());
        expect_same_pixels(first, second, "a second adaptive render of the window");
        // Adaptive sampling did decide: counts differ between pixels, none below the minimum,
        // and every sample taken is in the window's film.
        uint32_t least = UINT32_MAX, most = 0;
        uint64_t in_film = 0;
        for (int y = w.y0; y < w.y1; ++y)
            for (int x = w.x0; x < w.x1; ++x) {
                least = std::min(least, first.pixel(x, y).count);
                most = std::max(most, first.pixel(x, y).count);
                in_film += first.pixel(x, y).count;
            }
        EXPECT_GE(least, kAdaptiveMinSpp);
        EXPECT_GT(most, least);
        EXPECT_LE(most, a.spp_done);
        EXPECT_EQ(in_film, a.stats.samples - a.stats.invalid.total());
    }
}

}  // namespace
}  // namespace mist
