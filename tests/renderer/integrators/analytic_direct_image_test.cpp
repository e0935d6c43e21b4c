// hw2 `analyticdirect` against the course's self-check reference (PROVENANCE.md: analytic-fake.png
// matches the closed-form polygon-irradiance formula bit for bit). The integrator is
// deterministic (1 spp through the pixel centre, no random numbers), so the 8-bit images must
// agree up to float rounding: a value may differ by 1 LSB only where the unrounded 255 v lies on
// a truncation boundary to within float error.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "tests/support/image_compare.h"
#include "tests/support/render_helpers.h"
#include "tests/support/test_paths.h"

namespace mist {
namespace {

struct Diff8 {
    size_t channels = 0, differing = 0;
    int max_diff = 0;
    /// Largest |255 v - round(255 v)| over the differing values (v = mist's unrounded value).
    double max_boundary_distance = 0;
    double identical_fraction() const { return 1.0 - double(differing) / double(channels); }
};

Diff8 diff(const Film& film, float gamma, const test::Image8& ref, bool print) {
    const test::Image8 img = test::to_image8(film, gamma);
    Diff8 d;
    d.channels = img.rgb.size();
    int printed = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x)
            for (int c = 0; c < 3; ++c) {
                const int a = img.at(x, y, c), b = ref.at(x, y, c);
                if (a == b) continue;
                ++d.differing;
                d.max_diff = std::max(d.max_diff, std::abs(a - b));
                const double v = 255.0 * std::pow(double(film.pixel(x, y).mean[c]), 1.0 / gamma);
                d.max_boundary_distance =
                    std::max(d.max_boundary_distance, std::abs(v - std::round(v)));
                if (print && printed++ < 20)
                    std::printf("  (%d, %d) channel %d: mist %d, reference %d, mist 255 v = %.6f\n",
                                x, y, c, a, b, v);
            }
    return d;
}

/// Renders analytic-fake.test with every light's radiance times `light_scale`.
Film render_analytic(float light_scale, float* gamma) {
    test::LoadedScene s =
        test::load_test_file(test::cse168_dir() / "references/hw2/analytic-fake.test");
    EXPECT_EQ(s.settings.integrator, IntegratorKind::AnalyticDirect);
    EXPECT_EQ(s.settings.spp, 1);
    EXPECT_EQ(s.settings.sampler, SamplerKind::Centered);
    for (QuadLightDesc& q : s.desc.quad_lights) q.radiance = q.radiance * light_scale;
    *gamma = s.settings.gamma;
    return test::render(s);
}

test::Image8 reference() {
    return test::read_image8(test::cse168_dir() / "references/hw2/analytic-fake.png");
}

TEST(AnalyticDirectImage, MatchesCourseReferenceUpToFloatRounding) {
    const auto start = std::chrono::steady_clock::now();
    const test::Image8 ref = reference();
    float gamma = 1;
    const Film film = render_analytic(1.0f, &gamma);
    ASSERT_EQ(film.width(), ref.width);
    ASSERT_EQ(film.height(), ref.height);
    const Diff8 d = diff(film, gamma, ref, true);
    std::printf(
        "analytic-fake: %zu of %zu channel values differ (%.5f %% identical), max |diff| %d LSB, "
        "differing values at most %.2e LSB from a truncation boundary, %.2f s\n",
        d.differing, d.channels, 100.0 * d.identical_fraction(), d.max_diff,
        d.max_boundary_distance, test::seconds_since(start));
    // Measured: 19 of 921600 values (99.998 % identical) differ, each by 1 LSB, and each has
    // 255 v within 1.7e-4 of an integer (e.g. 29.999974 truncates to 29, the course got 30):
    // float32 rounding of the polygon-irradiance sum (acos of nearly parallel edges, cancelling
    // terms in dim regions), not a formula difference; a formula difference shifts values by
    // whole LSBs (see the negative control). Thresholds: at most 1 value in 1000 differs, by at
    // most 1 LSB, and only within 1e-3 LSB of a boundary.
    EXPECT_GE(d.identical_fraction(), 0.999);
    EXPECT_LE(d.max_diff, 1);
    EXPECT_LE(d.max_boundary_distance, 1e-3);
    if (HasFailure()) {
        const test::Image8 img = test::to_image8(film, gamma);
        const auto a = test::estimate_from_values(img.width, img.height,
                                                  {img.rgb.begin(), img.rgb.end()}, 0.0);
        const auto b = test::estimate_from_values(ref.width, ref.height,
                                                  {ref.rgb.begin(), ref.rgb.end()}, 0.0);
        test::write_comparison("analytic-fake", a, b, test::z_test(a, b));
    }
}

// A 2 % brighter light (a plausible bug: a missing or extra factor near 1) must fail.
TEST(AnalyticDirectImage, NegativeControlLightTwoPercentTooBrightFails) {
    float gamma = 1;
    const Diff8 d = diff(render_analytic(1.02f, &gamma), gamma, reference(), false);
    std::printf("analytic-fake with light x1.02: %.3f %% identical, max |diff| %d LSB\n",
                100.0 * d.identical_fraction(), d.max_diff);
    EXPECT_LT(d.identical_fraction(), 0.999);
    EXPECT_GT(d.max_diff, 1);
}

}  // namespace
}  // namespace mist
