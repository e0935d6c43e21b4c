// Chi-square tests of the warps in renderer/sampling/warp.h against their pdfs, and the tests
// that show the chi-square harness (tests/support/chi2.h) can fail.
#include "renderer/sampling/warp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "renderer/materials/ggx.h"
#include "tests/support/chi2.h"

namespace mist {
namespace {

using test::chi2_sphere_test;
using test::Chi2Options;
using test::Chi2Result;

struct WarpCase {
    std::string name;
    test::DirectionSampler sample;
    test::DirectionPdf pdf;
};

/// 0.05 -> "0p05", for test names.
std::string number_name(float x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", x);
    std::string s = buf;
    std::replace(s.begin(), s.end(), '.', 'p');
    return s;
}

std::vector<WarpCase> warp_cases() {
    std::vector<WarpCase> cases;
    cases.push_back({"UniformHemisphere",
                     [](Vec2f u, float) { return std::optional(sample_uniform_hemisphere(u)); },
                     [](Vec3f w) { return uniform_hemisphere_pdf(w.z); }});
    cases.push_back({"CosineHemisphere",
                     [](Vec2f u, float) { return std::optional(sample_cosine_hemisphere(u)); },
                     [](Vec3f w) { return cosine_hemisphere_pdf(w.z); }});
    for (float s : {1.0f, 10.0f, 100.0f}) {
        cases.push_back({"PowerCosine" + number_name(s),
                         [s](Vec2f u, float) { return std::optional(sample_power_cosine(u, s)); },
                         [s](Vec3f w) { return power_cosine_pdf(w.z, s); }});
    }
    // Half vectors with density D(h) cos(theta_h).
    for (float a : {0.05f, 0.3f, 1.0f}) {
        cases.push_back(
            {"GgxHalfVectorAlpha" + number_name(a),
             [a](Vec2f u, float) { return std::optional(sample_ggx_half_vector(u, a)); },
             [a](Vec3f h) { return ggx_d(h, a) * std::max(0.0f, h.z); }});
    }
    // Visible normals with density D_wo(h) = G1(wo) max(0, wo.h) D(h) / wo.z (Heitz 2018).
    for (float a : {0.05f, 0.5f}) {
        for (float theta_deg : {30.0f, 80.0f}) {
            const float t = theta_deg * kPi / 180.0f;
            const Vec3f wo{std::sin(t), 0, std::cos(t)};
            const float g1 = Ggx::make({}, {1, 1, 1}, a).g1(wo.z);
            cases.push_back(
                {"GgxVisibleNormalAlpha" + number_name(a) + "Theta" + number_name(theta_deg),
                 [a, wo](Vec2f u, float) {
                     return std::optional(sample_ggx_visible_normal(wo, u, a));
                 },
                 [a, wo, g1](Vec3f h) {
                     return g1 * std::max(0.0f, dot(wo, h)) * ggx_d(h, a) / wo.z;
                 }});
        }
    }
    return cases;
}

const std::vector<WarpCase>& cases() {
    static const std::vector<WarpCase> c = warp_cases();
    return c;
}

// Šidák family: every chi-square test in this file that is expected to pass (the warp cases,
// the harness's own accepting cases and the p-value uniformity test).
constexpr int kHarnessAcceptingTests = 2;
int num_tests() {
    return int(cases().size()) + kHarnessAcceptingTests + 1;
}

Chi2Options options(const std::string& name) {
    Chi2Options o;
    o.name = "warp_" + name;
    o.num_tests = num_tests();
    return o;
}

/// For the tests that expect the harness to reject: no tables in the output folder.
Chi2Options rejecting(const std::string& name) {
    Chi2Options o = options(name);
    o.write_tables = false;
    return o;
}

class WarpChi2 : public testing::TestWithParam<WarpCase> {};

TEST_P(WarpChi2, SamplingMatchesPdf) {
    const WarpCase& c = GetParam();
    const Chi2Result r = chi2_sphere_test(c.sample, c.pdf, options(c.name));
    EXPECT_TRUE(r.passed) << r.message;
    // These warps never fail and their pdfs are normalised.
    EXPECT_EQ(r.failed_samples, 0);
    EXPECT_NEAR(r.pdf_integral, 1.0, 1e-4) << r.message;
}

INSTANTIATE_TEST_SUITE_P(Warp, WarpChi2, testing::ValuesIn(cases()),
                         [](const testing::TestParamInfo<WarpCase>& i) { return i.param.name; });

// ---- The harness must be able to fail. ----

TEST(Chi2, RejectsMismatchedPdf) {
    // Cosine-weighted samples tested against the uniform hemisphere's pdf.
    const Chi2Result r =
        chi2_sphere_test([](Vec2f u, float) { return std::optional(sample_cosine_hemisphere(u)); },
                         [](Vec3f w) { return uniform_hemisphere_pdf(w.z); },
                         rejecting("mismatch_cosine_vs_uniform"));
    EXPECT_FALSE(r.passed) << r.message;
    EXPECT_LT(r.p_value, 1e-12) << r.message;
    EXPECT_EQ(r.impossible_samples, 0);
}

TEST(Chi2, RejectsSlightlyWrongExponent) {
    // Power-cosine samples with s = 10 against the (normalised) pdf of s = 10.5: a 5% error in
    // the exponent, 2.5% in the lobe's width.
    const Chi2Result r = chi2_sphere_test(
        [](Vec2f u, float) { return std::optional(sample_power_cosine(u, 10.0f)); },
        [](Vec3f w) { return power_cosine_pdf(w.z, 10.5f); }, rejecting("mismatch_exponent"));
    EXPECT_FALSE(r.passed) << r.message;
    EXPECT_LT(r.p_value, r.threshold) << r.message;
}

TEST(Chi2, RejectsSamplesWherePdfIsZero) {
    // Uniform samples over the whole sphere against a hemisphere pdf: the lower half is
    // impossible under the pdf.
    const Chi2Result r = chi2_sphere_test(
        [](Vec2f u, float u_lobe) {
            Vec3f w = sample_uniform_hemisphere(u);
            if (u_lobe < 0.5f) w.z = -w.z;
            return std::optional(w);
        },
        [](Vec3f w) { return uniform_hemisphere_pdf(w.z); }, rejecting("impossible_samples"));
    EXPECT_FALSE(r.passed) << r.message;
    EXPECT_GT(r.impossible_samples, 400'000);
}

TEST(Chi2, RejectsPdfThatIntegratesAboveOne) {
    const Chi2Result r =
        chi2_sphere_test([](Vec2f u, float) { return std::optional(sample_cosine_hemisphere(u)); },
                         [](Vec3f w) { return 1.01f * cosine_hemisphere_pdf(w.z); },
                         rejecting("integral_above_one"));
    EXPECT_FALSE(r.passed) << r.message;
    EXPECT_NEAR(r.pdf_integral, 1.01, 1e-4);
}

TEST(Chi2, RejectsFailuresThePdfDoesNotAccountFor) {
    // 2% of the samples fail but the pdf still integrates to 1: the failure category exposes it.
    const Chi2Result r = chi2_sphere_test(
        [](Vec2f u, float u_lobe) {
            return u_lobe < 0.02f ? std::nullopt : std::optional(sample_cosine_hemisphere(u));
        },
        [](Vec3f w) { return cosine_hemisphere_pdf(w.z); }, rejecting("unaccounted_failures"));
    EXPECT_FALSE(r.passed) << r.message;
}

TEST(Chi2, AcceptsFailuresThePdfAccountsFor) {
    // 30% fail and the pdf integrates to 0.7: consistent.
    const Chi2Result r = chi2_sphere_test(
        [](Vec2f u, float u_lobe) {
            return u_lobe < 0.3f ? std::nullopt : std::optional(sample_cosine_hemisphere(u));
        },
        [](Vec3f w) { return 0.7f * cosine_hemisphere_pdf(w.z); }, options("accounted_failures"));
    EXPECT_TRUE(r.passed) << r.message;
    EXPECT_NEAR(r.pdf_integral, 0.7, 1e-4);
}

TEST(Chi2, AcceptsLobeInRotatedFrame) {
    // A power-cosine lobe around a tilted axis, with samples below the horizon rejected the way
    // a BSDF rejects them: cells cut by the lobe's edge and by the horizon.
    const Vec3f axis = normalize(Vec3f{0.6f, -0.3f, 0.5f});
    const Vec3f t = normalize(cross(axis, Vec3f{0, 0, 1}));
    const Vec3f b = cross(axis, t);
    const float s = 20.0f;
    const Chi2Result r = chi2_sphere_test(
        [&](Vec2f u, float) -> std::optional<Vec3f> {
            const Vec3f l = sample_power_cosine(u, s);
            const Vec3f w = t * l.x + b * l.y + axis * l.z;
            if (w.z <= 0) return std::nullopt;
            return w;
        },
        [&](Vec3f w) { return w.z > 0 ? power_cosine_pdf(dot(w, axis), s) : 0.0f; },
        options("rotated_lobe"));
    EXPECT_TRUE(r.passed) << r.message;
    EXPECT_GT(r.failed_samples, 0);
}

/// Kolmogorov-Smirnov p-value of `p` against the uniform distribution on [0, 1] (asymptotic
/// distribution with Stephens' small-sample correction; Numerical Recipes 14.3).
double ks_uniform_p_value(std::vector<double> p) {
    std::sort(p.begin(), p.end());
    const double n = double(p.size());
    double d = 0;
    for (size_t i = 0; i < p.size(); ++i)
        d = std::max({d, std::abs(double(i + 1) / n - p[i]), std::abs(p[i] - double(i) / n)});
    const double sn = std::sqrt(n);
    const double lambda = (sn + 0.12 + 0.11 / sn) * d;
    double q = 0;
    for (int k = 1; k <= 100; ++k)
        q += 2 * ((k % 2) ? 1 : -1) * std::exp(-2.0 * k * k * lambda * lambda);
    return std::clamp(q, 0.0, 1.0);
}

TEST(Chi2, PValuesAreUniformUnderTheNull) {
    // Twenty seeds of a correct sampler at the full sample count: if the degrees of freedom, the
    // pooling or the integration were off, the p-values would pile up at one end.
    std::vector<double> p;
    for (uint64_t seed = 1; seed <= 20; ++seed) {
        Chi2Options o = options("null_power_cosine_" + std::to_string(seed));
        o.seed = seed;
        const Chi2Result r = chi2_sphere_test(
            [](Vec2f u, float) { return std::optional(sample_power_cosine(u, 3.0f)); },
            [](Vec3f w) { return power_cosine_pdf(w.z, 3.0f); }, o);
        p.push_back(r.p_value);
    }
    std::string list;
    for (double x : p) list += std::to_string(x) + " ";
    const double ks = ks_uniform_p_value(p);
    EXPECT_GE(ks, test::sidak_significance(0.01, num_tests())) << "p-values: " << list;
}

}  // namespace
}  // namespace mist
