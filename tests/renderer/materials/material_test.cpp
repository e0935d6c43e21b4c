// Exact consistency of the materials (STYLE.md section 5): sample() against pdf() and eval(),
// the horizon, reciprocity, white furnace albedo and degenerate parameters. Whether sample()
// really draws from pdf() is the chi-square test in material_stat_test.cpp.
#include "renderer/materials/material.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "renderer/sampling/rng.h"

namespace mist {
namespace {

constexpr float kOneMinus = 0x1.fffffep-1f;  // largest float below 1, a value next_float returns

Material lambert(Rgb kd) {
    return Material::make_lambert(kd);
}
Material phong(Rgb kd, Rgb ks, float s) {
    return Material::make_phong(kd, ks, s);
}
Material ggx(Rgb kd, Rgb ks, float alpha) {
    return Material::make_ggx(kd, ks, alpha);
}
Rgb grey(float v) {
    return {v, v, v};
}

Vec3f from_angles(float theta_deg, float phi) {
    const float t = theta_deg * kPi / 180;
    return {std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), std::cos(t)};
}

/// Uniform on the upper hemisphere (z > 0), or on the lower one.
Vec3f random_direction(Pcg32& rng, bool upper = true) {
    float z = 1 - rng.next_float();  // (0, 1]
    const float phi = 2 * kPi * rng.next_float();
    const float r = std::sqrt(std::max(0.0f, 1 - z * z));
    if (!upper) z = -z;
    return {r * std::cos(phi), r * std::sin(phi), z};
}

/// Incident directions: random ones and the normal and grazing angles.
std::vector<Vec3f> incident_directions(Pcg32& rng, int random_count) {
    std::vector<Vec3f> w;
    for (float theta : {0.0f, 30.0f, 60.0f, 85.0f, 89.0f, 89.9f})
        w.push_back(from_angles(theta, 0.4f));
    for (int i = 0; i < random_count; ++i) w.push_back(random_direction(rng));
    return w;
}

std::vector<Vec2f> unit_square_points(Pcg32& rng, int random_count) {
    std::vector<Vec2f> u;
    for (float x : {0.0f, 0.5f, kOneMinus})
        for (float y : {0.0f, 0.5f, kOneMinus}) u.push_back({x, y});
    for (int i = 0; i < random_count; ++i) {
        const float x = rng.next_float();
        u.push_back({x, rng.next_float()});
    }
    return u;
}

bool close(double a, double b, double rel, double abs_floor = 0) {
    return std::abs(a - b) <= rel * std::max(std::abs(a), std::abs(b)) + abs_floor;
}

std::string str(Vec3f v) {
    std::ostringstream s;
    s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
    return s.str();
}
std::string str(Rgb c) {
    std::ostringstream s;
    s << "(" << c.r << ", " << c.g << ", " << c.b << ")";
    return s.str();
}

bool finite(Rgb c) {
    return std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b);
}

/// sample() against pdf() and eval() for many (wo, u_lobe, u).
void check_sample_consistency(const Material& m, const std::string& what) {
    Pcg32 rng(0x5eed, 17);
    int bad = 0, valid = 0;
    auto report = [&](const std::string& msg) {
        if (bad++ < 5) ADD_FAILURE() << what << ": " << msg;
    };
    const std::vector<Vec3f> wos = incident_directions(rng, 200);
    for (Vec3f wo : wos) {
        for (Vec2f u : unit_square_points(rng, 100)) {
            const float u_lobe = rng.next_float();
            const BsdfSample s = m.sample(wo, u_lobe, u);
            if (!s.valid()) {
                if (s.pdf != 0) report("failed sample with pdf " + std::to_string(s.pdf));
                continue;
            }
            ++valid;
            const std::string at = "wo " + str(wo) + " wi " + str(s.wi);
            if (!is_finite(s.wi) || std::abs(length(s.wi) - 1) > 1e-5f || !(s.wi.z > 0)) {
                report("bad direction " + at);
                continue;
            }
            const float p = m.pdf(wo, s.wi);
            if (!close(s.pdf, p, 1e-4))
                report("sample pdf " + std::to_string(s.pdf) + " != pdf() " + std::to_string(p) +
                       " at " + at);
            const Rgb e = m.eval(wo, s.wi);
            for (int c = 0; c < 3; ++c) {
                if (!close(s.weight[c], e[c] / s.pdf, 1e-4, 1e-30)) {
                    report("weight " + str(s.weight) + " != eval / pdf " + str(e / s.pdf) + " at " +
                           at);
                    break;
                }
            }
        }
    }
    EXPECT_EQ(bad, 0) << what;
    EXPECT_GT(valid, 0) << what;
}

void check_zero_below_horizon(const Material& m, const std::string& what) {
    Pcg32 rng(3, 4);
    for (int i = 0; i < 2000; ++i) {
        const Vec3f wo = random_direction(rng), below = random_direction(rng, false);
        EXPECT_TRUE(is_black(m.eval(wo, below)))
            << what << " wo " << str(wo) << " wi " << str(below);
        EXPECT_EQ(m.pdf(wo, below), 0.0f) << what;
        // (wo below the surface is outside the contract: the integrator turns +z towards wo.)
    }
}

/// f(wo, wi) == f(wi, wo), i.e. eval(wo, wi) / cos_i == eval(wi, wo) / cos_o.
void check_reciprocity(const Material& m, const std::string& what) {
    Pcg32 rng(5, 6);
    int bad = 0;
    for (int i = 0; i < 20'000; ++i) {
        const Vec3f wo = random_direction(rng), wi = random_direction(rng);
        const Rgb a = m.eval(wo, wi) / wi.z, b = m.eval(wi, wo) / wo.z;
        for (int c = 0; c < 3; ++c) {
            if (!close(a[c], b[c], 1e-4, 1e-7) && bad++ < 5) {
                ADD_FAILURE() << what << ": f(wo, wi) " << a[c] << " != f(wi, wo) " << b[c]
                              << " for wo " << str(wo) << " wi " << str(wi);
            }
        }
    }
    EXPECT_EQ(bad, 0) << what;
}

struct Albedo {
    double mean[3] = {0, 0, 0};
    double standard_error[3] = {0, 0, 0};
};

/// Monte Carlo estimate of the directional albedo integral of eval(wo, wi) over wi, the mean
/// of sample weights (failed samples count as 0).
Albedo albedo(const Material& m, Vec3f wo, int count = 50'000, uint64_t seed = 9) {
    Pcg32 rng(seed, 10);
    double sum[3] = {0, 0, 0}, sum2[3] = {0, 0, 0};
    for (int i = 0; i < count; ++i) {
        const float u_lobe = rng.next_float();
        Vec2f u;
        u.x = rng.next_float();
        u.y = rng.next_float();
        const BsdfSample s = m.sample(wo, u_lobe, u);
        if (!s.valid()) continue;
        for (int c = 0; c < 3; ++c) {
            sum[c] += s.weight[c];
            sum2[c] += double(s.weight[c]) * s.weight[c];
        }
    }
    Albedo a;
    for (int c = 0; c < 3; ++c) {
        a.mean[c] = sum[c] / count;
        a.standard_error[c] =
            std::sqrt(std::max(0.0, sum2[c] / count - a.mean[c] * a.mean[c]) / count);
    }
    return a;
}

void expect_albedo_at_most_one(const Material& m, Vec3f wo, const std::string& what) {
    const Albedo a = albedo(m, wo);
    for (int c = 0; c < 3; ++c) {
        EXPECT_LE(a.mean[c], 1.0 + 4 * a.standard_error[c] + 1e-6)
            << what << " channel " << c << " wo " << str(wo) << ": albedo " << a.mean[c] << " +- "
            << a.standard_error[c];
    }
}

const std::vector<float>& furnace_angles() {
    static const std::vector<float> a = {0.0f, 30.0f, 60.0f, 85.0f, 89.0f};
    return a;
}

// ---- Lambert ----

TEST(Lambert, SampleMatchesPdfAndEval) {
    check_sample_consistency(lambert({0.2f, 0.5f, 0.9f}), "lambert");
}

TEST(Lambert, EvalIsZeroBelowHorizon) {
    check_zero_below_horizon(lambert(grey(0.7f)), "lambert");
}

TEST(Lambert, EvalIsReciprocal) {
    check_reciprocity(lambert({0.2f, 0.5f, 0.9f}), "lambert");
}

TEST(Lambert, CosineSamplingIsZeroVariance) {
    const Rgb kd{0.25f, 0.5f, 0.75f};
    const Material m = lambert(kd);
    Pcg32 rng(12, 13);
    int valid = 0;
    for (Vec3f wo : incident_directions(rng, 50)) {
        for (Vec2f u : unit_square_points(rng, 200)) {
            const BsdfSample s = m.sample(wo, rng.next_float(), u);
            if (!s.valid()) continue;
            ++valid;
            ASSERT_TRUE(s.weight == kd) << "weight " << str(s.weight) << " at wi " << str(s.wi);
        }
    }
    EXPECT_GT(valid, 10'000);
}

TEST(Lambert, WhiteFurnace) {
    const Material m = lambert(grey(1.0f));
    for (float theta : furnace_angles()) {
        const Albedo a = albedo(m, from_angles(theta, 0.3f), 10'000);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(a.mean[c], 1.0, 1e-3) << theta;
    }
}

// ---- Phong ----

struct PhongParams {
    Rgb kd, ks;
    float s;
};

std::vector<PhongParams> phong_params() {
    return {{grey(0.5f), grey(0.3f), 1}, {grey(0.5f), grey(0.5f), 10},
            {grey(0), grey(0.8f), 100},  {{0.1f, 0.2f, 0.3f}, grey(0.7f), 1000},
            {grey(0.8f), grey(0), 20},   {grey(0), grey(1), 3}};
}

std::string name(const PhongParams& p) {
    return "phong kd " + str(p.kd) + " ks " + str(p.ks) + " s " + std::to_string(p.s);
}

TEST(Phong, MakeChoosesSpecularProbability) {
    EXPECT_FLOAT_EQ(Phong::make(grey(0.5f), grey(0.3f), 10).specular_probability, 0.375f);
    EXPECT_EQ(Phong::make(grey(0), grey(0.3f), 10).specular_probability, 1.0f);
    EXPECT_EQ(Phong::make(grey(0.3f), grey(0), 10).specular_probability, 0.0f);
    EXPECT_EQ(Phong::make(grey(0), grey(0), 10).specular_probability, 0.0f);
}

TEST(Phong, SampleMatchesPdfAndEval) {
    for (const PhongParams& p : phong_params())
        check_sample_consistency(phong(p.kd, p.ks, p.s), name(p));
}

TEST(Phong, EvalIsZeroBelowHorizon) {
    for (const PhongParams& p : phong_params())
        check_zero_below_horizon(phong(p.kd, p.ks, p.s), name(p));
}

TEST(Phong, EvalIsReciprocal) {
    // The modified Phong lobe depends on r(wo) . wi, which is symmetric in wo and wi.
    for (const PhongParams& p : phong_params()) check_reciprocity(phong(p.kd, p.ks, p.s), name(p));
}

TEST(Phong, WhiteFurnace) {
    // kd + ks <= 1 reflects at most what arrives, and at normal incidence the whole specular lobe
    // is above the horizon, so the albedo is exactly kd + ks.
    for (const PhongParams& p : phong_params()) {
        const Material m = phong(p.kd, p.ks, p.s);
        for (float theta : furnace_angles())
            expect_albedo_at_most_one(m, from_angles(theta, 1.1f), name(p));
        const Albedo a = albedo(m, {0, 0, 1});
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(a.mean[c], p.kd[c] + p.ks[c], 4 * a.standard_error[c] + 1e-5)
                << name(p) << " channel " << c;
        }
    }
}

TEST(Phong, BlackSamplesAgreeWithPdf) {
    // kd = ks = 0: the specular probability is 0, so sample() draws the cosine lobe and pdf()
    // must say so; everything it returns has zero weight.
    const Material m = phong(grey(0), grey(0), 10);
    Pcg32 rng(21, 22);
    for (Vec3f wo : incident_directions(rng, 50)) {
        for (Vec2f u : unit_square_points(rng, 100)) {
            const BsdfSample s = m.sample(wo, rng.next_float(), u);
            if (!s.valid()) continue;
            EXPECT_EQ(s.pdf, m.pdf(wo, s.wi));
            EXPECT_FLOAT_EQ(s.pdf, cosine_hemisphere_pdf(s.wi.z));
            EXPECT_TRUE(is_black(s.weight)) << str(s.weight);
            EXPECT_TRUE(is_black(m.eval(wo, s.wi)));
        }
    }
    check_sample_consistency(m, "black phong");
}

TEST(Phong, HugeShininessIsFinite) {
    for (Rgb kd : {grey(0), grey(0.3f)}) {
        const Material m = phong(kd, grey(0.6f), 1e6f);
        Pcg32 rng(31, 32);
        int valid = 0;
        for (Vec3f wo : incident_directions(rng, 50)) {
            const Vec3f mirror = Phong::mirror(wo);
            EXPECT_TRUE(finite(m.eval(wo, mirror)) && std::isfinite(m.pdf(wo, mirror))) << str(wo);
            for (Vec2f u : unit_square_points(rng, 100)) {
                const BsdfSample s = m.sample(wo, rng.next_float(), u);
                if (!s.valid()) continue;
                ++valid;
                EXPECT_TRUE(std::isfinite(s.pdf) && finite(s.weight) && is_finite(s.wi))
                    << "wo " << str(wo) << " wi " << str(s.wi) << " pdf " << s.pdf << " weight "
                    << str(s.weight);
                EXPECT_TRUE(finite(m.eval(wo, s.wi)));
            }
        }
        EXPECT_GT(valid, 0);
    }
}

// ---- GGX ----

struct GgxParams {
    Rgb kd, ks;
    float alpha;
};

std::vector<GgxParams> ggx_params() {
    return {{grey(0.5f), grey(0.2f), 0.05f},
            {grey(0), grey(0.9f), 0.2f},
            {grey(0.8f), grey(0.04f), 0.5f},
            {grey(0.3f), grey(0.5f), 1.0f},
            {{0.1f, 0.5f, 0.2f}, {0.9f, 0.6f, 0.1f}, 0.3f}};
}

std::string name(const GgxParams& p) {
    return "ggx kd " + str(p.kd) + " ks " + str(p.ks) + " alpha " + std::to_string(p.alpha);
}

TEST(Ggx, SampleMatchesPdfAndEval) {
    for (const GgxParams& p : ggx_params())
        check_sample_consistency(ggx(p.kd, p.ks, p.alpha), name(p));
}

TEST(Ggx, EvalIsZeroBelowHorizon) {
    for (const GgxParams& p : ggx_params())
        check_zero_below_horizon(ggx(p.kd, p.ks, p.alpha), name(p));
}

TEST(Ggx, EvalIsReciprocal) {
    for (const GgxParams& p : ggx_params()) check_reciprocity(ggx(p.kd, p.ks, p.alpha), name(p));
}

TEST(Ggx, WhiteFurnaceSpecularOnly) {
    // With kd = 0 and ks <= 1 the Fresnel factor is at most 1, and D with separable Smith G
    // reflects at most what arrives (less, as G removes masked energy).
    for (float alpha : {0.05f, 0.2f, 0.5f, 1.0f}) {
        for (float ks : {0.04f, 0.5f, 1.0f}) {
            const Material m = ggx(grey(0), grey(ks), alpha);
            for (float theta : furnace_angles())
                expect_albedo_at_most_one(m, from_angles(theta, 0.2f),
                                          name(GgxParams{grey(0), grey(ks), alpha}));
        }
    }
}

TEST(Ggx, WhiteFurnaceDiffuseBaseAddsKd) {
    // The model is additive, f = kd / pi + specular, so albedo(kd, ks) = kd + albedo(0, ks)
    // (estimated with different sampling mixtures). Note that this means kd + ks <= 1 does not
    // bound the albedo by 1: Schlick's Fresnel rises to 1 at grazing angles while the diffuse
    // term stays kd.
    for (const GgxParams& p : ggx_params()) {
        const Material with = ggx(p.kd, p.ks, p.alpha), without = ggx(grey(0), p.ks, p.alpha);
        for (float theta : furnace_angles()) {
            const Vec3f wo = from_angles(theta, 0.9f);
            const Albedo a = albedo(with, wo, 50'000, 41), b = albedo(without, wo, 50'000, 42);
            for (int c = 0; c < 3; ++c) {
                const double se = std::hypot(a.standard_error[c], b.standard_error[c]);
                EXPECT_NEAR(a.mean[c], p.kd[c] + b.mean[c], 4 * se + 1e-5)
                    << name(p) << " theta " << theta << " channel " << c;
            }
        }
    }
}

TEST(Ggx, MinAlphaAndGrazingAreFinite) {
    // alpha at its clamp kMinAlpha, wo 89.9 degrees from the normal: eval, pdf and the sample's
    // pdf and weight must be finite (the header clamps alpha "so D stays finite in float").
    for (float alpha : {0.0f, Ggx::kMinAlpha, 1e-3f}) {
        for (Rgb kd : {grey(0), grey(0.5f)}) {
            const Material m = ggx(kd, grey(0.9f), alpha);
            EXPECT_GE(m.ggx.alpha, Ggx::kMinAlpha);
            int bad = 0;
            Pcg32 rng(51, 52);
            for (float theta : {0.0f, 45.0f, 89.9f}) {
                const Vec3f wo = from_angles(theta, 0.6f);
                std::vector<Vec3f> wis = {Phong::mirror(wo), {0, 0, 1}};
                for (Vec2f u : unit_square_points(rng, 200)) {
                    const BsdfSample s = m.sample(wo, rng.next_float(), u);
                    if (s.valid()) wis.push_back(s.wi);
                    const bool ok = std::isfinite(s.pdf) && s.pdf >= 0 && finite(s.weight);
                    if (!ok && bad++ < 3) {
                        ADD_FAILURE()
                            << "alpha " << alpha << " kd " << kd.r << " wo " << str(wo) << " u ("
                            << u.x << ", " << u.y << "): sample wi " << str(s.wi) << " pdf "
                            << s.pdf << " weight " << str(s.weight);
                    }
                }
                for (Vec3f wi : wis) {
                    const float p = m.pdf(wo, wi);
                    const Rgb e = m.eval(wo, wi);
                    const bool ok = std::isfinite(p) && p >= 0 && finite(e);
                    if (!ok && bad++ < 6) {
                        ADD_FAILURE() << "alpha " << alpha << " kd " << kd.r << " wo " << str(wo)
                                      << " wi " << str(wi) << ": pdf " << p << " eval " << str(e);
                    }
                }
            }
            EXPECT_EQ(bad, 0) << "alpha " << alpha << " kd " << kd.r;
        }
    }
}

// ---- Material dispatch ----

TEST(Material, DispatchesToItsBsdf) {
    const Vec3f wo = from_angles(40, 0.1f), wi = from_angles(20, 2.0f);
    const Material l = lambert(grey(0.5f)), p = phong(grey(0.2f), grey(0.3f), 8),
                   g = ggx(grey(0.2f), grey(0.3f), 0.4f);
    EXPECT_TRUE(l.eval(wo, wi) == l.lambert.eval(wo, wi));
    EXPECT_TRUE(p.eval(wo, wi) == p.phong.eval(wo, wi));
    EXPECT_TRUE(g.eval(wo, wi) == g.ggx.eval(wo, wi));
    EXPECT_EQ(p.pdf(wo, wi), p.phong.pdf(wo, wi));
    EXPECT_EQ(g.pdf(wo, wi), g.ggx.pdf(wo, wi));
    const Material black;  // MaterialType::Black
    EXPECT_TRUE(is_black(black.eval(wo, wi)));
    EXPECT_EQ(black.pdf(wo, wi), 0.0f);
    EXPECT_FALSE(black.sample(wo, 0.5f, {0.5f, 0.5f}).valid());
}

TEST(Material, ChoosesLobeOnlyWithTwoLobes) {
    // sample() reads u_lobe only when both lobes can be picked; the path tracer skips the
    // dimension otherwise (Sampler::next_1d_if).
    EXPECT_FALSE(Material::make_lambert({0.5f, 0.5f, 0.5f}).chooses_lobe());
    EXPECT_FALSE(Material::make_phong({0.5f, 0.5f, 0.5f}, {0, 0, 0}, 10).chooses_lobe());
    EXPECT_FALSE(Material::make_phong({0, 0, 0}, {0.5f, 0.5f, 0.5f}, 10).chooses_lobe());
    EXPECT_TRUE(Material::make_phong({0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}, 10).chooses_lobe());
    EXPECT_FALSE(Material::make_ggx({0, 0, 0}, {1, 1, 1}, 0.3f).chooses_lobe());
    // GGX keeps at least a quarter for the specular lobe, so kd-only GGX still has two.
    EXPECT_TRUE(Material::make_ggx({0.5f, 0.5f, 0.5f}, {0, 0, 0}, 0.3f).chooses_lobe());
    EXPECT_TRUE(Material::make_ggx({0.5f, 0.5f, 0.5f}, {0.5f, 0.5f, 0.5f}, 0.3f).chooses_lobe());
    // And where it does not choose, u_lobe changes nothing.
    const Material single = Material::make_ggx({0, 0, 0}, {1, 1, 1}, 0.3f);
    const Vec3f wo = normalize(Vec3f{0.3f, 0.1f, 0.9f});
    const BsdfSample a = single.sample(wo, 0.0f, {0.4f, 0.7f}),
                     b = single.sample(wo, 0.99f, {0.4f, 0.7f});
    EXPECT_EQ(a.wi.x, b.wi.x);
    EXPECT_EQ(a.pdf, b.pdf);
}

}  // namespace
}  // namespace mist
