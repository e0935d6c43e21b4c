// The wavefront kernel's sampler=sobol numbers (lane_random.h's SampleNumbers, drawn
// through wavefront_sample_numbers exactly as render_tile draws them): for 2^k samples of a
// pixel, from sample 0 or from a later aligned block (a progressive pass), every 2D draw is a
// (0, k, 2)-net and every 1D draw has one value per interval of length 2^-k; they depend only
// on (seed, pixel, sample, dimension); and the independent numbers are not stratified (the
// check can fail). Unbiasedness of its images: sobol_image_test.cpp.
#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "renderer/wavefront/wavefront_render.h"
#include "tests/support/render_helpers.h"
#include "tests/support/sample_nets.h"
#include "tests/support/small_scenes.h"

namespace mist {
namespace {

struct Numbers {
    std::vector<Vec2f> pairs;
    std::vector<float> singles;
};

/// Samples [first, first + 2^k) of `pixel` at dimension `dim`, as pairs and as 1D draws.
Numbers draw(const Scene& scene, const RenderSettings& s, uint32_t pixel, uint32_t first, int k,
             uint32_t dim) {
    Numbers out;
    const uint32_t n = 1u << k;
    for (uint32_t i = 0; i < n; i += 8) {
        uint32_t sample[8];
        for (uint32_t l = 0; l < 8; ++l) sample[l] = first + i + l;
        float x[8], y[8], v[8], unused[8];
        EXPECT_TRUE(wavefront_sample_numbers(scene, s, pixel, sample, dim, true, x, y));
        EXPECT_TRUE(wavefront_sample_numbers(scene, s, pixel, sample, dim, false, v, unused));
        for (uint32_t l = 0; l < 8 && i + l < n; ++l) {
            out.pairs.push_back({x[l], y[l]});
            out.singles.push_back(v[l]);
        }
    }
    return out;
}

struct Fixture {
    test::LoadedScene loaded = test::load_test_text(test::small_box_test(8, 8, ""));
    std::unique_ptr<Scene> scene = build_scene(loaded.desc);
    RenderSettings settings(SamplerKind kind, uint64_t seed) const {
        RenderSettings s = loaded.settings;
        s.sampler = kind;
        s.seed = seed;
        return s;
    }
};

TEST(WavefrontSobol, EveryDrawIsStratifiedForPowerOfTwoCounts) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    const Fixture f;
    for (uint64_t seed : {0ull, 1ull, 0x123456789abcull}) {
        const RenderSettings s = f.settings(SamplerKind::Sobol, seed);
        for (uint32_t pixel : {0u, 1u, 777u, (1u << 21) + 3})
            for (int k = 0; k <= 10; ++k)
                for (uint32_t block : {0u, 1u, 5u})
                    // The camera pair (0), a first and a fifth bounce's draws.
                    for (uint32_t dim : {0u, 2u, 4u, 6u, 7u, 26u, 29u}) {
                        const Numbers d = draw(*f.scene, s, pixel, block << k, k, dim);
                        ASSERT_EQ(test::net_failure(d.pairs, k), "")
                            << "seed " << seed << " pixel " << pixel << " dim " << dim << " k " << k
                            << " block " << block;
                        ASSERT_EQ(test::strata_failure(d.singles, k), "")
                            << "seed " << seed << " pixel " << pixel << " dim " << dim << " k " << k
                            << " block " << block;
                    }
    }
}

TEST(WavefrontSobol, NumbersDependOnSeedPixelSampleAndDimension) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    const Fixture f;
    const RenderSettings s = f.settings(SamplerKind::Sobol, 7);
    const Vec2f p = draw(*f.scene, s, 99, 0, 3, 2).pairs[5];
    EXPECT_EQ(draw(*f.scene, s, 99, 0, 3, 2).pairs[5].x, p.x);
    // Another seed, pixel, sample or dimension: another point (equal floats: chance 2^-48).
    for (const Vec2f q :
         {draw(*f.scene, f.settings(SamplerKind::Sobol, 8), 99, 0, 3, 2).pairs[5],
          draw(*f.scene, s, 100, 0, 3, 2).pairs[5], draw(*f.scene, s, 99, 0, 3, 2).pairs[6],
          draw(*f.scene, s, 99, 0, 3, 4).pairs[5]})
        EXPECT_FALSE(p.x == q.x && p.y == q.y);
}

TEST(WavefrontSobol, IndependentNumbersAreNotNets) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    // 256 independent points form a (0, 8, 2)-net with probability far below 1e-100: the
    // check above can fail.
    const Fixture f;
    const Numbers d = draw(*f.scene, f.settings(SamplerKind::Independent, 0), 5, 0, 8, 2);
    EXPECT_NE(test::net_failure(d.pairs, 8), "");
    EXPECT_NE(test::strata_failure(d.singles, 8), "");
}

}  // namespace
}  // namespace mist
