// The wavefront kernel's lane math (lane_math.h: sincos_2pi, vlog2, vexp2, vpow, and the MIS
// weight built on them) against std:: in double and mist's mis.h, on random inputs over the
// ranges the kernel uses, with the bounds each function's comment states.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "renderer/sampling/mis.h"
#include "tests/renderer/wavefront/lane_test_support.h"

namespace mist {
namespace {

using mist_wavefront::LaneMathOp;
using test::rel_error;

constexpr int kRounds = 20000;  // 160,000 lanes per function

TEST(WavefrontLaneMath, SinCos2PiWithin8E7OfStd) {
    MIST_SKIP_WITHOUT_WAVEFRONT();
    std::mt19937 rng(11);
    // u as the kernel draws it: multiples of 2^-24 in [0, 1), and the quadrant edges.
    std::uniform_int_distribution<uint32_t> bits(0, (1u << 24) - 1);
    double worst = 0;
    for (int r = 0; r < kRounds; ++r) {
        float u[8], y[8] = {}, s[8], c[8];
        for (float& x : u) x = float(bits(rng)) * (1.0f / 16777216.0f);
        if (r == 0)
            for (int l = 0; l < 8; ++l) u[l] = 0.125f * float(l);  // 0, 1/8, ..., 7/8
        ASSERT_TRUE(mist_wavefront::lane_math_probe(LaneMathOp::SinCos2Pi, u, y, s, c));
        for (int l = 0; l < 8; ++l) {
            const double phi = 2.0 * 3.14159265358979323846 * double(u[l]);
            worst = std::max({worst, std::abs(double(s[l]) - std::sin(phi)),
                              std::abs(double(c[l]) - std::cos(phi))});
        }
    }
    // Taylor to degree 11 and 10 on [0, pi/2): cos's truncation is 4.7e-7 at pi/2, and float
    // rounding adds the rest (measured 6.2e-7).
    EXPECT_LE(worst, 8e-7);
    std::printf("sincos_2pi: worst absolute error %.3g\n", worst);
}

TEST(WavefrontLaneMath, Log2Exp2AndPowWithinStatedBounds) {
    MIST_SKIP_WITHOUT_WAVEFRONT();
    std::mt19937 rng(12);
    std::uniform_real_distribution<float> exponent(-40.0f, 40.0f), mantissa(1.0f, 2.0f);
    std::uniform_real_distribution<float> y_range(-126.0f, 127.0f), s_range(0.5f, 1000.0f);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    double log_worst = 0, exp_worst = 0, pow_worst = 0;
    for (int r = 0; r < kRounds; ++r) {
        float x[8], y[8], s[8], out[8], unused[8];
        for (int l = 0; l < 8; ++l) {
            x[l] = std::ldexp(mantissa(rng), int(exponent(rng)));
            y[l] = y_range(rng);
        }
        ASSERT_TRUE(mist_wavefront::lane_math_probe(LaneMathOp::Log2, x, y, out, unused));
        // Absolute in log2 (|log2 x| is 0 at x = 1, where a relative bound means nothing),
        // plus half a float step of the result: 2.5e-7 + 6e-8 |log2 x|.
        for (int l = 0; l < 8; ++l) {
            const double ref = std::log2(double(x[l]));
            log_worst = std::max(log_worst,
                                 std::abs(double(out[l]) - ref) / (2.5e-7 + 6e-8 * std::abs(ref)));
        }
        ASSERT_TRUE(mist_wavefront::lane_math_probe(LaneMathOp::Exp2, y, x, out, unused));
        for (int l = 0; l < 8; ++l)
            exp_worst = std::max(exp_worst, rel_error(out[l], std::exp2(double(y[l]))));
        // pow as the kernel uses it: cos^s for Phong lobes (x in (0, 1], s up to 1000), the
        // power-cosine warp's u^(1 / (s + 1)), the power heuristic's ratio^beta.
        for (int l = 0; l < 8; ++l) {
            if (l < 4) {
                x[l] = unit(rng);
                s[l] = l % 2 ? s_range(rng) : 1.0f / (s_range(rng) + 1.0f);
            } else {
                x[l] = std::ldexp(mantissa(rng), int(exponent(rng)) / 4);  // 2^-10 to 2^10
                s[l] = 0.5f + 3.5f * unit(rng);
            }
        }
        ASSERT_TRUE(mist_wavefront::lane_math_probe(LaneMathOp::Pow, x, s, out, unused));
        for (int l = 0; l < 8; ++l) {
            const double ref = std::pow(double(x[l]), double(s[l]));
            // Results below float's normal range flush to 0 (FTZ), and pow of 0 is 0.
            if (ref < 1.2e-38 || x[l] == 0) {
                EXPECT_LE(out[l], 1.2e-38f) << x[l] << "^" << s[l];
                continue;
            }
            // An error e in log2 x becomes s e ln 2 relative in the result: with vlog2's bound,
            // 2.5e-7 (vexp2) + 1.8e-7 s + 1.2e-7 |y|, y = s log2 x the exponent exp2 sees.
            const double y_abs = std::abs(double(s[l]) * std::log2(double(x[l])));
            const double bound = 2.5e-7 + 1.8e-7 * double(s[l]) + 1.2e-7 * y_abs;
            pow_worst = std::max(pow_worst, rel_error(out[l], ref) / bound);
        }
    }
    EXPECT_LE(log_worst, 1.0);     // log2 to t^11 (error 1e-9) plus float rounding
    EXPECT_LE(exp_worst, 2.5e-7);  // the Chebyshev interpolant's 1.1e-7 plus rounding
    EXPECT_LE(pow_worst, 1.0);     // the bound above
    std::printf("vlog2 %.3g of its bound, vexp2 rel %.3g, vpow %.3g of its bound\n", log_worst,
                exp_worst, pow_worst);
}

TEST(WavefrontLaneMath, MisWeightIsMistsHeuristic) {
    MIST_SKIP_WITHOUT_WAVEFRONT();
    std::mt19937 rng(13);
    std::uniform_real_distribution<float> log_pdf(-12.0f, 12.0f), unit(0.0f, 1.0f);
    struct Case {
        bool balance;
        float beta;
    };
    for (const Case c :
         {Case{true, 2.0f}, Case{false, 2.0f}, Case{false, 3.0f}, Case{false, 1.5f}}) {
        double worst = 0;
        for (int r = 0; r < kRounds / 4; ++r) {
            float f[8], g[8], w[8];
            for (int l = 0; l < 8; ++l) {
                f[l] = std::exp2(log_pdf(rng)), g[l] = std::exp2(log_pdf(rng));
                // Zero pdfs on either side: weight 0 where f is 0, 1 where only g is.
                const float z = unit(rng);
                if (z < 0.05f) f[l] = 0;
                if (z > 0.95f) g[l] = 0;
            }
            ASSERT_TRUE(mist_wavefront::mis_weight_probe(f, g, c.balance, c.beta, w));
            for (int l = 0; l < 8; ++l) {
                const float ref =
                    c.balance ? balance_heuristic(f[l], g[l]) : power_heuristic(f[l], g[l], c.beta);
                if (ref == 0 || ref == 1) {
                    EXPECT_EQ(w[l], ref) << f[l] << " against " << g[l];
                    continue;
                }
                worst = std::max(worst, std::abs(double(w[l]) - double(ref)));
            }
        }
        // beta 2 and balance: one division and one multiply as mis.h's (within 2 float steps
        // of 1); other beta: through vpow, whose relative error at |beta log2 ratio| <= 36 is
        // under 5e-6, and a weight w moves by at most w (1 - w) times that.
        EXPECT_LE(worst, c.balance || c.beta == 2.0f ? 2.4e-7 : 2e-6)
            << (c.balance ? "balance" : "power") << " beta " << c.beta;
    }
}

}  // namespace
}  // namespace mist
