// Exact properties of the padded Owen-scrambled Sobol' sampler (renderer/sampling/sobol.h,
// owen_scrambling.h, sampler.h): the bit tricks against slow references, the nested structure
// of the scramble, and the stratification the sampler promises: for 2^k samples of a pixel,
// starting at any multiple of 2^k (a progressive pass of a power-of-two renderer), every
// dimension pair is a (0, k, 2)-net after shuffling and scrambling, and every 1D dimension has
// one point in each interval of length 2^-k. Randomness (uniformity, decorrelation) is in
// sobol_stat_test.cpp.
#include "renderer/sampling/sobol.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "renderer/sampling/owen_scrambling.h"
#include "renderer/sampling/rng.h"
#include "renderer/sampling/sampler.h"
#include "tests/support/sample_nets.h"

namespace mist {
namespace {

uint32_t reverse_bits_slow(uint32_t x) {
    uint32_t r = 0;
    for (int i = 0; i < 32; ++i)
        if (x & (1u << i)) r |= 1u << (31 - i);
    return r;
}

/// Sobol' dimension 1 from its direction numbers, one index bit at a time.
uint32_t sobol_dim1_slow(uint32_t index) {
    uint32_t v = 1u << 31, x = 0;
    for (; index; index >>= 1, v ^= v >> 1)
        if (index & 1) x ^= v;
    return x;
}

TEST(Sobol, ReverseBitsMatchesBitLoop) {
    Pcg32 rng(1, 2);
    for (uint32_t x : {0u, 1u, 0x80000000u, 0xffffffffu, 0x12345678u})
        EXPECT_EQ(reverse_bits(x), reverse_bits_slow(x));
    for (int i = 0; i < 10000; ++i) {
        const uint32_t x = rng.next_u32();
        ASSERT_EQ(reverse_bits(x), reverse_bits_slow(x)) << x;
        ASSERT_EQ(reverse_bits(reverse_bits(x)), x);
    }
}

TEST(Sobol, Dim1MatchesDirectionNumbers) {
    // The first points of Sobol's second dimension in natural (not Gray code) order.
    const double first[8] = {0, 0.5, 0.75, 0.25, 0.625, 0.125, 0.375, 0.875};
    for (uint32_t i = 0; i < 8; ++i) EXPECT_EQ(double(sobol_dim1(i)) * 0x1p-32, first[i]) << i;
    Pcg32 rng(3, 4);
    for (uint32_t i = 0; i < 4096; ++i) ASSERT_EQ(sobol_dim1(i), sobol_dim1_slow(i)) << i;
    for (int i = 0; i < 10000; ++i) {
        const uint32_t x = rng.next_u32();
        ASSERT_EQ(sobol_dim1(x), sobol_dim1_slow(x)) << x;
    }
    EXPECT_EQ(sobol_dim0(1), 1u << 31);
    EXPECT_EQ(sobol_dim0(6), 0x60000000u);  // 0.011b reversed from 110b
}

// Nested: two words that agree above bit p and differ at p still agree above p and differ at
// p after the scramble. That is Owen's structure, and it makes the scramble a bijection.
TEST(Sobol, NestedUniformScrambleKeepsPrefixesAndIsInjective) {
    Pcg32 rng(5, 6);
    for (int i = 0; i < 200000; ++i) {
        const uint32_t seed = rng.next_u32(), x = rng.next_u32();
        const int p = int(rng.next_u32() % 32);  // first differing bit, from the top
        const uint32_t flip = 1u << (31 - p);
        const uint32_t below = flip - 1;
        const uint32_t y = ((x ^ flip) & ~below) | (rng.next_u32() & below);
        const uint32_t sx = nested_uniform_scramble(x, seed), sy = nested_uniform_scramble(y, seed);
        const uint32_t above = p == 0 ? 0u : ~0u << (32 - p);
        ASSERT_EQ(sx & above, sy & above) << "x " << x << " y " << y << " seed " << seed;
        ASSERT_NE(sx & flip, sy & flip) << "x " << x << " y " << y << " seed " << seed;
    }
}

TEST(Sobol, FloatsAreInUnitInterval) {
    EXPECT_EQ(binary_fraction_to_float(0), 0.0f);
    EXPECT_LT(binary_fraction_to_float(0xffffffffu), 1.0f);
    EXPECT_EQ(binary_fraction_to_float(0x80000000u), 0.5f);
}

/// The dimensions one path-tracer camera sample draws, in its order: the pixel offset, then
/// per bounce light pick (1D), light point (2D), lobe (1D), direction (2D), roulette (1D).
struct Draws {
    std::vector<Vec2f> pairs;
    std::vector<float> singles;
};
Draws draw(uint64_t seed, uint64_t pixel, uint32_t sample, int bounces) {
    Sampler s(SamplerKind::Sobol, seed, pixel, sample);
    Draws d;
    d.pairs.push_back(s.pixel_offset(SamplerKind::Sobol, sample));
    for (int b = 0; b < bounces; ++b) {
        d.singles.push_back(s.next_1d());
        d.pairs.push_back(s.next_2d());
        d.singles.push_back(s.next_1d());
        d.pairs.push_back(s.next_2d());
        d.singles.push_back(s.next_1d());
    }
    return d;
}

void check_stratified(uint64_t seed, uint64_t pixel, int k, uint32_t first) {
    const int bounces = 4;
    const uint32_t n = 1u << k;
    std::vector<std::vector<Vec2f>> pairs(1 + 2 * bounces);
    std::vector<std::vector<float>> singles(3 * bounces);
    for (uint32_t i = first; i < first + n; ++i) {
        const Draws d = draw(seed, pixel, i, bounces);
        for (size_t p = 0; p < pairs.size(); ++p) pairs[p].push_back(d.pairs[p]);
        for (size_t s = 0; s < singles.size(); ++s) singles[s].push_back(d.singles[s]);
    }
    for (size_t p = 0; p < pairs.size(); ++p)
        ASSERT_EQ(test::net_failure(pairs[p], k), "")
            << "pair " << p << ", seed " << seed << ", pixel " << pixel << ", samples [" << first
            << ", " << first + n << ")";
    for (size_t s = 0; s < singles.size(); ++s)
        ASSERT_EQ(test::strata_failure(singles[s], k), "")
            << "1D dimension " << s << ", seed " << seed << ", pixel " << pixel << ", samples ["
            << first << ", " << first + n << ")";
}

TEST(Sobol, EveryPairIsANetForPowerOfTwoCounts) {
    for (uint64_t seed : {0ull, 1ull, 9007199254740992ull})
        for (uint64_t pixel : {0ull, 1ull, 777ull, (1ull << 21) + 3})
            for (int k = 0; k <= 12; ++k)
                for (uint32_t block : {0u, 1u, 5u}) check_stratified(seed, pixel, k, block << k);
}

TEST(Sobol, LargeNetsAndProgressivePasses) {
    // 2^16 samples at once, and the pass [2^15, 2^16) of a progressive render on its own.
    check_stratified(42, 12345, 16, 0);
    check_stratified(42, 12345, 15, 1u << 15);
}

TEST(Sobol, DeterministicPerSeedPixelAndSample) {
    for (uint32_t i = 0; i < 64; ++i) {
        const Draws a = draw(7, 99, i, 3), b = draw(7, 99, i, 3);
        for (size_t p = 0; p < a.pairs.size(); ++p) {
            ASSERT_EQ(a.pairs[p].x, b.pairs[p].x);
            ASSERT_EQ(a.pairs[p].y, b.pairs[p].y);
        }
        for (size_t s = 0; s < a.singles.size(); ++s) ASSERT_EQ(a.singles[s], b.singles[s]);
    }
    // Another seed, pixel or sample index gives another point (equal floats: chance 2^-48).
    const Vec2f p = draw(7, 99, 5, 0).pairs[0];
    for (const Vec2f q :
         {draw(8, 99, 5, 0).pairs[0], draw(7, 100, 5, 0).pairs[0], draw(7, 99, 6, 0).pairs[0]})
        EXPECT_FALSE(p.x == q.x && p.y == q.y);
}

TEST(Sampler, IndependentIsUnchangedPcg32) {
    // The independent and centered samplers draw PCG32 floats in order, as before Sobol.
    for (SamplerKind kind : {SamplerKind::Independent, SamplerKind::Centered}) {
        Sampler s(kind, 3, 41, 17);
        Pcg32 rng = Pcg32::for_sample(3, 41, 17);
        const Vec2f a = s.next_2d();
        EXPECT_EQ(a.x, rng.next_float());
        EXPECT_EQ(a.y, rng.next_float());
        EXPECT_EQ(s.next_1d(), rng.next_float());
    }
    Sampler three_args(3, 41, 17);
    EXPECT_EQ(three_args.next_1d(), Pcg32::for_sample(3, 41, 17).next_float());
}

TEST(Sampler, SkippedDimensionKeepsLaterDimensionsAligned) {
    // A dimension skipped by next_1d_if(false) is consumed as if drawn: the Sobol' values that
    // follow are those of a sampler that drew it.
    Sampler drawn(SamplerKind::Sobol, 5, 77, 9), skipped(SamplerKind::Sobol, 5, 77, 9);
    const float value = drawn.next_1d();
    EXPECT_EQ(skipped.next_1d_if(false), 0.0f);
    EXPECT_EQ(skipped.dimension(), drawn.dimension());
    const Vec2f a = drawn.next_2d(), b = skipped.next_2d();
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.y, b.y);
    // Used, it is next_1d().
    Sampler again(SamplerKind::Sobol, 5, 77, 9);
    EXPECT_EQ(again.next_1d_if(true), value);
}

TEST(Sampler, CenteredOnlyMovesSampleZero) {
    Sampler c0(SamplerKind::Centered, 1, 2, 0);
    const Vec2f p = c0.pixel_offset(SamplerKind::Centered, 0);
    EXPECT_EQ(p.x, 0.5f);
    EXPECT_EQ(p.y, 0.5f);
    Sampler s0(SamplerKind::Sobol, 1, 2, 0);
    const Vec2f q = s0.pixel_offset(SamplerKind::Sobol, 0);
    EXPECT_FALSE(q.x == 0.5f && q.y == 0.5f);
    EXPECT_EQ(s0.dimension(), 2u);
}

}  // namespace
}  // namespace mist
