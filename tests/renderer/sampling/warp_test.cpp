// Fast checks of renderer/sampling/{warp,sampler,mis}.h and renderer/math/frame.h. The
// distributions themselves are checked by chi-square in warp_stat_test.cpp.
#include "renderer/sampling/warp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "renderer/materials/ggx.h"
#include "renderer/math/frame.h"
#include "renderer/sampling/mis.h"
#include "renderer/sampling/rng.h"
#include "renderer/sampling/sampler.h"
#include "tests/support/chi2.h"

namespace mist {
namespace {

constexpr float kOneMinus = 0x1.fffffep-1f;  // largest float below 1, a value next_float returns

struct Warp {
    std::string name;
    std::function<Vec3f(Vec2f)> sample;
    std::function<float(Vec3f)> pdf;
};

std::vector<Warp> warps() {
    std::vector<Warp> w;
    w.push_back({"uniform", sample_uniform_hemisphere,
                 [](Vec3f v) { return uniform_hemisphere_pdf(v.z); }});
    w.push_back(
        {"cosine", sample_cosine_hemisphere, [](Vec3f v) { return cosine_hemisphere_pdf(v.z); }});
    for (float s : {0.5f, 1.0f, 10.0f, 100.0f, 1000.0f}) {
        w.push_back({"power_cosine s=" + std::to_string(s),
                     [s](Vec2f u) { return sample_power_cosine(u, s); },
                     [s](Vec3f v) { return power_cosine_pdf(v.z, s); }});
    }
    for (float a : {0.05f, 0.3f, 1.0f, 2.0f}) {
        w.push_back({"ggx half vector alpha=" + std::to_string(a),
                     [a](Vec2f u) { return sample_ggx_half_vector(u, a); },
                     [a](Vec3f h) { return ggx_d(h, a) * std::max(0.0f, h.z); }});
    }
    return w;
}

/// Random points of the unit square plus its corners and edges (0 and the largest float
/// below 1 are both values Pcg32::next_float returns).
std::vector<Vec2f> unit_square_points(int random_count) {
    std::vector<Vec2f> u;
    for (float x : {0.0f, 0.5f, kOneMinus})
        for (float y : {0.0f, 0.5f, kOneMinus}) u.push_back({x, y});
    Pcg32 rng(7, 1);
    for (int i = 0; i < random_count; ++i) {
        const float x = rng.next_float();
        u.push_back({x, rng.next_float()});
    }
    return u;
}

TEST(Warp, PdfsIntegrateToOne) {
    test::Chi2Options coarse;  // a coarser grid than the chi-square tests', to stay fast
    coarse.theta_res = 25;
    for (const Warp& w : warps()) {
        const double integral = test::integrate_pdf_sphere(w.pdf, coarse);
        EXPECT_NEAR(integral, 1.0, 2e-5) << w.name;
    }
}

TEST(Warp, SamplesAreUnitAndInUpperHemisphere) {
    const std::vector<Vec2f> us = unit_square_points(20'000);
    for (const Warp& w : warps()) {
        int bad = 0;
        for (Vec2f u : us) {
            const Vec3f d = w.sample(u);
            const bool ok = is_finite(d) && std::abs(length(d) - 1.0f) < 1e-5f && d.z >= 0;
            if (!ok && bad++ < 3) {
                ADD_FAILURE() << w.name << ": u = (" << u.x << ", " << u.y << ") gives (" << d.x
                              << ", " << d.y << ", " << d.z << ")";
            }
        }
        EXPECT_EQ(bad, 0) << w.name;
    }
}

TEST(Warp, PdfIsZeroBelowHorizonAndPositiveAbove) {
    for (const Warp& w : warps()) {
        EXPECT_EQ(w.pdf({0, 0, -1}), 0.0f) << w.name;
        EXPECT_EQ(w.pdf(normalize(Vec3f{1, 0, -0.01f})), 0.0f) << w.name;
        EXPECT_GT(w.pdf({0, 0, 1}), 0.0f) << w.name;
    }
}

TEST(Warp, GgxDistributionIsFiniteAtMinAlpha) {
    // Ggx clamps alpha at kMinAlpha "so D stays finite in float" (ggx.h); D peaks at the normal
    // at 1 / (pi alpha^2).
    const float a = Ggx::kMinAlpha;
    for (float cos_h : {1.0f, kOneMinus, 0.9999f}) {
        const Vec3f h{std::sqrt(std::max(0.0f, 1.0f - cos_h * cos_h)), 0.0f, cos_h};
        const float d = ggx_d(h, a);
        EXPECT_TRUE(std::isfinite(d)) << "ggx_d(" << cos_h << ", " << a << ") = " << d;
        EXPECT_LE(d, 1.0001f / (kPi * a * a)) << "cos_h = " << cos_h;
    }
}

TEST(Warp, GgxDistributionIsAccurateNearTheNormalAtTinyAlpha) {
    // Half vectors within a few alpha of the normal at alpha = 0.0005 (the Veach plates'
    // sharpest): D against the formula in double. With sin^2 = (1 - cos)(1 + cos) in float the
    // worst of these was 2.9x off (sin^2 resolved in steps of 1.2e-7 = 0.48 alpha^2).
    const float a = 0.0005f;
    double worst = 0;
    for (int i = 0; i <= 300; ++i) {
        const double t = 0.01 * i * a;  // tan(theta_h), 0 to 3 alpha
        const Vec3f h = normalize(Vec3f{float(t), 0.0f, 1.0f});
        const double sin2 = t * t / (1 + t * t), cos2 = 1 / (1 + t * t), a2 = double(a) * a;
        const double k = sin2 + cos2 * a2;
        const double exact = a2 / (3.14159265358979323846 * k * k);
        worst = std::max(worst, std::abs(double(ggx_d(h, a)) / exact - 1.0));
    }
    EXPECT_LT(worst, 1e-5) << "relative error of D";
}

TEST(Stratified, SampleStaysInItsCell) {
    const std::vector<Vec2f> us = unit_square_points(20);
    int bad = 0;
    for (int n = 1; n <= 100; ++n) {
        int side = 1;
        while ((side + 1) * (side + 1) <= n) ++side;
        for (int k = 0; k < n; ++k) {
            for (Vec2f u : us) {
                const Vec2f v = stratified_2d(k, n, u);
                const bool in_unit = v.x >= 0 && v.x < 1 && v.y >= 0 && v.y < 1;
                bool in_cell = true;
                if (k < side * side) {
                    // Exact in double: 24-bit mantissa times a 4-bit integer.
                    const double cx = double(v.x) * side, cy = double(v.y) * side;
                    in_cell =
                        cx >= k % side && cx < k % side + 1 && cy >= k / side && cy < k / side + 1;
                } else {
                    in_cell = v.x == u.x && v.y == u.y;  // beyond the square: left uniform
                }
                if ((!in_unit || !in_cell) && bad++ < 5) {
                    ADD_FAILURE() << "n = " << n << ", k = " << k << ", u = (" << std::hexfloat
                                  << u.x << ", " << u.y << ") -> (" << v.x << ", " << v.y << ")"
                                  << std::defaultfloat << ", expected cell (" << k % side << ", "
                                  << k / side << ") of " << side << " x " << side;
                }
            }
        }
    }
    EXPECT_EQ(bad, 0) << "samples outside their stratum or outside [0, 1)";
}

TEST(Frame, FromNormalIsOrthonormal) {
    // The poles, the equator (n.z = +0 and -0 sit on either side of the sign flip) and random.
    std::vector<Vec3f> normals = {{0, 0, 1},  {0, 0, -1}, {1, 0, 0},     {0, 1, 0},
                                  {-1, 0, 0}, {0, -1, 0}, {1, 0, -0.0f}, {0, -1, -0.0f}};
    normals.push_back(normalize(Vec3f{1e-4f, -2e-4f, -1}));
    normals.push_back(normalize(Vec3f{1e-4f, 2e-4f, 1}));
    Pcg32 rng(11, 3);
    for (int i = 0; i < 10'000; ++i) {
        // Uniform on the sphere.
        const float z = 1 - 2 * rng.next_float(), phi = 2 * kPi * rng.next_float();
        const float r = std::sqrt(std::max(0.0f, 1 - z * z));
        normals.push_back(normalize(Vec3f{r * std::cos(phi), r * std::sin(phi), z}));
    }
    int bad = 0;
    for (Vec3f n : normals) {
        const Frame f = Frame::from_normal(n);
        const Vec3f v{0.3f, -0.5f, 0.8f};
        const Vec3f back = f.to_local(f.to_world(v));
        const float err =
            std::max({std::abs(length(f.s) - 1), std::abs(length(f.t) - 1), std::abs(dot(f.s, f.t)),
                      std::abs(dot(f.s, f.n)), std::abs(dot(f.t, f.n)),
                      length(cross(f.s, f.t) - f.n), length(back - v)});
        if (!(err < 1e-5f) && bad++ < 5) {
            ADD_FAILURE() << "n = (" << n.x << ", " << n.y << ", " << n.z << "): error " << err;
        }
        EXPECT_TRUE(f.n == n);
    }
    EXPECT_EQ(bad, 0);
}

std::vector<float> pdf_values() {
    return {1e-30f, 1e-10f, 1e-3f, 0.1f, 0.5f, 1.0f, 3.0f, 1e3f, 1e10f, 1e30f};
}

TEST(Mis, BalanceWeightsSumToOne) {
    for (float f : pdf_values())
        for (float g : pdf_values()) {
            EXPECT_NEAR(balance_heuristic(f, g) + balance_heuristic(g, f), 1.0f, 1e-6f)
                << f << " " << g;
            EXPECT_NEAR(balance_heuristic(f, g), double(f) / (double(f) + double(g)), 1e-6)
                << f << " " << g;
        }
}

TEST(Mis, PowerWeightsSumToOne) {
    for (float beta : {1.0f, 2.0f, 3.0f})
        for (float f : pdf_values())
            for (float g : pdf_values()) {
                EXPECT_NEAR(power_heuristic(f, g, beta) + power_heuristic(g, f, beta), 1.0f, 1e-6f)
                    << f << " " << g << " beta " << beta;
            }
}

TEST(Mis, PowerHeuristicBeta2MatchesFormula) {
    for (float f : pdf_values())
        for (float g : pdf_values()) {
            const double fd = f, gd = g;
            EXPECT_NEAR(power_heuristic(f, g, 2.0f), fd * fd / (fd * fd + gd * gd), 1e-6)
                << f << " " << g;
        }
    EXPECT_NEAR(power_heuristic(1.0f, 2.0f, 2.0f), 0.2f, 1e-7f);
    EXPECT_NEAR(power_heuristic(3.0f, 1.0f, 2.0f), 0.9f, 1e-7f);
}

TEST(Mis, NoNanForZeroOrHugePdfs) {
    const std::vector<float> extreme = {0.0f, FLT_TRUE_MIN, FLT_MIN, 1.0f, 1e30f, FLT_MAX};
    for (float f : extreme)
        for (float g : extreme) {
            const float b = balance_heuristic(f, g);
            EXPECT_TRUE(b >= 0 && b <= 1) << "balance(" << f << ", " << g << ") = " << b;
            for (float beta : {2.0f, 3.0f}) {
                const float p = power_heuristic(f, g, beta);
                EXPECT_TRUE(p >= 0 && p <= 1)
                    << "power(" << f << ", " << g << ", " << beta << ") = " << p;
            }
        }
    // A technique that cannot generate the sample gets no weight; zero against zero is 0, not 0/0.
    EXPECT_EQ(balance_heuristic(0, 1), 0.0f);
    EXPECT_EQ(power_heuristic(0, 1, 2), 0.0f);
    EXPECT_EQ(balance_heuristic(0, 0), 0.0f);
    EXPECT_EQ(power_heuristic(0, 0, 2), 0.0f);
    EXPECT_EQ(power_heuristic(1, 0, 2), 1.0f);
}

}  // namespace
}  // namespace mist
