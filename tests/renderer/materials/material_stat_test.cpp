// Chi-square tests of Material::sample against Material::pdf (STYLE.md section 5) for every
// material type, built the way scene_build.cpp builds them, at several incident directions.
#include "renderer/materials/material.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "tests/support/chi2.h"

namespace mist {
namespace {

struct MaterialCase {
    std::string name;
    Material material;
    float theta_o_deg = 0;
};

Material lambert(Rgb kd) {
    return Material::make_lambert(kd);
}
Material phong(Rgb kd, Rgb ks, float shininess) {
    return Material::make_phong(kd, ks, shininess);
}
Material ggx(Rgb kd, Rgb ks, float alpha) {
    return Material::make_ggx(kd, ks, alpha);
}
Rgb grey(float v) {
    return {v, v, v};
}

/// 0.05 -> "0p05", for test names.
std::string number_name(float x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", x);
    std::string s = buf;
    for (char& c : s)
        if (c == '.') c = 'p';
    return s;
}

std::vector<MaterialCase> material_cases() {
    struct Base {
        std::string name;
        Material m;
    };
    std::vector<Base> bases;
    bases.push_back({"Lambert", lambert({0.5f, 0.6f, 0.7f})});
    // Phong through the Phong code path even where scene_build would pick Lambert (ks = 0).
    bases.push_back({"PhongDiffuseOnly", phong(grey(0.8f), grey(0), 10)});
    bases.push_back({"PhongSpecularS10", phong(grey(0), grey(0.8f), 10)});
    bases.push_back({"PhongSpecularS100", phong(grey(0), {0.9f, 0.7f, 0.5f}, 100)});
    bases.push_back({"PhongMixKd0p5Ks0p3S20", phong(grey(0.5f), grey(0.3f), 20)});
    bases.push_back({"PhongMixKd0p2Ks0p7S100", phong({0.1f, 0.2f, 0.3f}, grey(0.7f), 100)});
    for (float a : {0.05f, 0.2f, 0.5f, 1.0f}) {
        // Specular probability avg(ks) / (avg(kd) + avg(ks)) = 2/7 and 1.
        bases.push_back({"GgxMixAlpha" + number_name(a), ggx(grey(0.5f), grey(0.2f), a)});
        bases.push_back({"GgxSpecularAlpha" + number_name(a), ggx(grey(0), grey(0.9f), a)});
    }
    // Small ks: the specular probability sits at its floor of 0.25.
    bases.push_back({"GgxFloorAlpha0p2", ggx(grey(0.8f), grey(0.04f), 0.2f)});

    std::vector<MaterialCase> cases;
    for (const Base& b : bases)
        for (float theta : {0.0f, 30.0f, 60.0f, 85.0f})
            cases.push_back({b.name + "_Theta" + number_name(theta), b.m, theta});
    return cases;
}

const std::vector<MaterialCase>& cases() {
    static const std::vector<MaterialCase> c = material_cases();
    return c;
}

class MaterialChi2 : public testing::TestWithParam<MaterialCase> {};

TEST_P(MaterialChi2, SamplingMatchesPdf) {
    const MaterialCase& c = GetParam();
    // phi_o off the grid's symmetry axes.
    const float theta = c.theta_o_deg * kPi / 180, phi = 0.7f;
    const Vec3f wo{std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                   std::cos(theta)};
    const Material& m = c.material;

    test::Chi2Options o;
    o.name = "material_" + c.name;
    o.num_tests = int(cases().size());  // Šidák over every test in this file
    const test::Chi2Result r = test::chi2_sphere_test(
        [&](Vec2f u, float u_lobe) -> std::optional<Vec3f> {
            const BsdfSample s = m.sample(wo, u_lobe, u);
            if (!s.valid()) return std::nullopt;
            return s.wi;
        },
        [&](Vec3f wi) { return m.pdf(wo, wi); }, o);
    EXPECT_TRUE(r.passed) << r.message;
    EXPECT_LE(r.pdf_integral, 1.0 + 1e-4) << r.message;
    // Cosine-sampled lobes never fail, so their pdfs integrate to 1.
    if (m.type == MaterialType::Lambert ||
        (m.type == MaterialType::Phong && m.phong.specular_probability == 0)) {
        EXPECT_NEAR(r.pdf_integral, 1.0, 1e-4) << r.message;
    }
}

INSTANTIATE_TEST_SUITE_P(Material, MaterialChi2, testing::ValuesIn(cases()),
                         [](const testing::TestParamInfo<MaterialCase>& i) {
                             return i.param.name;
                         });

}  // namespace
}  // namespace mist
