// hw2 `direct` against the course's self-check references (references/hw2/*-fake.png).
//
// A reference PNG is ONE realisation of the course's estimator (1 camera ray through the pixel
// centre, `lightsamples` light samples per light, stratified or not), stored as
// k = trunc(255 clamp(v^(1/gamma))). So the test works in that 8-bit domain, where the course's
// truncation, clamping at 255 and gamma need no modelling at all:
//  - render the scene N times with the scene's own settings and N different seeds; each
//    render's k is an independent draw of the same 8-bit estimator as the reference pixel's, if
//    mist is right;
//  - per pixel, under that hypothesis the N draws and the reference are N + 1 i.i.d. draws, so
//    their pooled sample variance s^2 estimates the single-draw variance (pooling the
//    reference in keeps s^2 > 0 where mist's N draws happen to agree, e.g. a pixel that
//    reaches 1 LSB in 1 draw of 20; it is the internally studentised two-sample statistic);
//  - average over B x B blocks to beat the noise (pixels are independent): the block mean of
//    mist's draws minus the block mean of the reference has variance sum(s^2) (1 + 1/N) / B^4,
//    and Z = (mist - ref) / sqrt(that);
//  - two-sided Z-test at alpha = 0.01, Šidák-corrected over all blocks and channels, and pass
//    when >= 99.75 % of blocks pass (STYLE.md section 5). Blocks that are exactly equal and
//    noise-free in both (black background, a clamped light) are not counted;
//  - and the same Z-test on the whole image's mean per channel (Šidák over 3), which catches
//    a uniform bias too small for any one block (measured |Z| <= 1.8 on the five scenes).
// Measured with N = 8, 8 x 8 blocks: 100 % of blocks pass on all five scenes, with mean Z^2 over
// blocks 1.02 (direct3x3), 1.00 (direct9), 1.06 (sphere), 1.01 (cornell), 1.01 (dragon): the
// variance model is right. A handful of single pixels differ by ~180 LSB at silhouettes (the
// centre ray grazes an edge and the course's ray hits the other surface: float differences in
// ray set-up, not shading); one pixel can move an internally studentised block Z by at most
// about sqrt(N), below the critical value, so such pixels pass, while a bias spread over a
// block, or a small one over the image, fails (negative controls below).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

#include "tests/support/image_compare.h"
#include "tests/support/render_helpers.h"
#include "tests/support/test_paths.h"

namespace mist {
namespace {

constexpr int kBlock = 8;
constexpr double kRequiredPassFraction = 0.9975;

struct Comparison {
    test::ZTestResult blocks;  ///< per 8 x 8 block
    test::ZTestResult whole;   ///< the whole image's mean, per channel
    double seconds = 0;
    bool passes() const {
        return blocks.pass_fraction() >= kRequiredPassFraction && whole.passed == whole.tested;
    }
};

/// Compares references/hw2/<name>.png with `realisations` renders of <name>.test by mist's
/// direct integrator; `modify` may change the scene first (negative controls).
Comparison compare_with_reference(const std::string& name, int realisations,
                                  const std::function<void(SceneDesc&)>& modify = {}) {
    const auto start = std::chrono::steady_clock::now();
    const std::filesystem::path dir = test::cse168_dir() / "references" / "hw2";
    const test::Image8 ref = test::read_image8(dir / (name + ".png"));
    test::LoadedScene s = test::load_test_file(dir / (name + ".test"));
    EXPECT_EQ(s.settings.integrator, IntegratorKind::Direct);
    EXPECT_EQ(s.settings.spp, 1);
    EXPECT_EQ(s.settings.sampler, SamplerKind::Centered);
    EXPECT_EQ(s.desc.camera.width, ref.width);
    EXPECT_EQ(s.desc.camera.height, ref.height);
    if (modify) modify(s.desc);
    const std::unique_ptr<Scene> scene = build_scene(s.desc);

    test::RealisationStats mist_draws(ref.width, ref.height), pooled(ref.width, ref.height);
    const std::vector<double> ref_values(ref.rgb.begin(), ref.rgb.end());
    pooled.add(ref_values);
    for (int i = 0; i < realisations; ++i) {
        RenderSettings rs = s.settings;
        rs.seed = 7000 + uint64_t(i);
        const test::Image8 img = test::to_image8(test::render(*scene, rs), rs.gamma);
        const std::vector<double> values(img.rgb.begin(), img.rgb.end());
        mist_draws.add(values);
        pooled.add(values);
    }
    // mist: mean of N draws, variance s^2 / N; reference: one draw, variance s^2.
    test::EstimateImage mist_est = pooled.single_draw(), ref_est = pooled.single_draw();
    mist_est.mean = mist_draws.estimate().mean;
    for (double& v : mist_est.var) v /= double(realisations);
    ref_est.mean = ref_values;

    const test::EstimateImage mist_blocks = test::block_average(mist_est, kBlock);
    const test::EstimateImage ref_blocks = test::block_average(ref_est, kBlock);
    Comparison c;
    c.blocks = test::z_test(mist_blocks, ref_blocks);
    c.whole = test::z_test(test::block_average(mist_est, std::max(ref.width, ref.height)),
                           test::block_average(ref_est, std::max(ref.width, ref.height)));
    c.seconds = test::seconds_since(start);
    std::printf("%s whole image: %s\n", name.c_str(), c.whole.summary().c_str());
    std::printf("%s (%d realisations, %dx%d blocks, %.1f s): %s\n", name.c_str(), realisations,
                kBlock, kBlock, c.seconds, c.blocks.summary().c_str());
    if (!c.passes() && !modify)
        std::printf(
            "images written to %s\n",
            test::write_comparison("direct_" + name, mist_blocks, ref_blocks, c.blocks).c_str());
    return c;
}

// N = 8 realisations: 8 x 64 = 512 draws per block make the block variance estimate good to
// about 6 %, and the mist mean's own noise adds 1/8 to the variance.
constexpr int kRealisations = 8;

TEST(DirectImage, Direct3x3FakeMatchesReferenceWithinNoise) {
    EXPECT_TRUE(compare_with_reference("direct3x3-fake", kRealisations).passes());
}

TEST(DirectImage, Direct9FakeMatchesReferenceWithinNoise) {
    EXPECT_TRUE(compare_with_reference("direct9-fake", kRealisations).passes());
}

TEST(DirectImage, SphereFakeMatchesReferenceWithinNoise) {
    EXPECT_TRUE(compare_with_reference("sphere-fake", kRealisations).passes());
}

TEST(DirectImage, CornellFakeMatchesReferenceWithinNoise) {
    EXPECT_TRUE(compare_with_reference("cornell-fake", kRealisations).passes());
}

TEST(DirectImage, DragonFakeMatchesReferenceWithinNoise) {
    EXPECT_TRUE(compare_with_reference("dragon-fake", kRealisations).passes());
}

// Negative controls: the same test must reject a render that is wrong by a few percent.
TEST(DirectImage, NegativeControlLightTenPercentTooBrightFails) {
    const auto c = compare_with_reference("direct3x3-fake", kRealisations, [](SceneDesc& d) {
        for (QuadLightDesc& q : d.quad_lights) q.radiance = q.radiance * 1.1f;
    });
    EXPECT_FALSE(c.passes());
    EXPECT_LT(c.blocks.pass_fraction(), kRequiredPassFraction);  // visible block by block
}

TEST(DirectImage, NegativeControlDiffuseTenPercentTooDarkFails) {
    const auto c = compare_with_reference("cornell-fake", kRealisations, [](SceneDesc& d) {
        for (MaterialDesc& m : d.materials) m.diffuse = m.diffuse * 0.9f;
    });
    EXPECT_FALSE(c.passes());
    EXPECT_LT(c.blocks.pass_fraction(), kRequiredPassFraction);  // visible block by block
}

// 2 % is below what one 8 x 8 block of the unstratified direct9 resolves (measured: 1 of 1967
// blocks fail, mean block Z +0.94), but the whole-image mean sees it (Z ~ +38).
TEST(DirectImage, NegativeControlLightTwoPercentTooBrightFails) {
    const auto c = compare_with_reference("direct9-fake", kRealisations, [](SceneDesc& d) {
        for (QuadLightDesc& q : d.quad_lights) q.radiance = q.radiance * 1.02f;
    });
    EXPECT_FALSE(c.passes());
    EXPECT_GT(c.whole.max_abs_z, c.whole.z_crit);
}

}  // namespace
}  // namespace mist
