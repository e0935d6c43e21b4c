// Chi-square tests of QuadLight::sample's directions from a reference point against
// pdf_solid_angle (STYLE.md section 5), as a density over directions: pdf(wi) is
// pdf_solid_angle(p, y) at the point y the ray p + t wi hits, 0 where it misses the light.
#include "renderer/lights/quad_light.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tests/renderer/lights/quad_light_geometry.h"
#include "tests/support/chi2.h"

namespace mist {
namespace {

struct QuadCase {
    std::string name;
    QuadLight light;
    Vec3f p;
    QuadLightSampling mode = QuadLightSampling::Area;
};

std::vector<QuadCase> quad_cases() {
    const QuadLight overhead = QuadLight::make({-0.5f, -0.5f, 1}, {1, 0, 0}, {0, 1, 0}, {1, 1, 1});
    const QuadLight large = QuadLight::make({-3, -2, 0.4f}, {6, 0, 0}, {0, 4, 0}, {1, 1, 1});
    const QuadLight tilted =
        QuadLight::make({1.0f, -0.4f, 0.1f}, {0.2f, 0.1f, 0.9f}, {0.1f, 0.8f, -0.1f}, {1, 1, 1});
    // Emits towards -y; spans the reference point's horizon.
    const QuadLight wall = QuadLight::make({-1, 1, -1.5f}, {0, 0, 2.5f}, {2, 0.3f, 0}, {1, 1, 1});
    std::vector<QuadCase> area = {
        {"OverheadSquare", overhead, {0.1f, -0.2f, 0}},
        {"OverheadSquareFar", overhead, {2.0f, 1.0f, -2.0f}},  // small, oblique
        {"LargeAndClose", large, {0.3f, 0.1f, 0}},             // most of the upper hemisphere
        {"TiltedParallelogram", tilted, {2.5f, 0.1f, 0.3f}},
        {"TiltedParallelogramGrazing", tilted, {1.3f, 0.2f, 0.6f}},
        {"WallAcrossTheHorizon", wall, {0.2f, -0.3f, 0.1f}},
    };
    // The same under uniform solid-angle sampling (spherical_rectangle.h); the tilted
    // parallelogram is not a rectangle and keeps area sampling. Then a point almost on the
    // light (solid angle near 2 pi). Not here: lights of ~1e-3 sr or less, which the harness's
    // bins cannot resolve (area sampling, the checked rule, fails there too: p 1.7e-46).
    std::vector<QuadCase> all = area;
    for (QuadCase c : area) {
        c.name += "SolidAngle";
        c.mode = QuadLightSampling::SolidAngle;
        all.push_back(c);
    }
    all.push_back({"AlmostOnTheLightSolidAngle",
                   overhead,
                   {0.05f, 0.1f, 0.98f},
                   QuadLightSampling::SolidAngle});
    // QuadLightSampling::Auto: solid angle within the longest edge of the centre
    // (LargeAndClose at 0.51 of 6, WallAcrossTheHorizon at 1.50 of 2.02, and a point 0.54 from
    // the overhead square), area elsewhere (OverheadSquare at 1.02 of 1, OverheadSquareFar)
    // and on the parallelograms.
    for (QuadCase c : area) {
        c.name += "Auto";
        c.mode = QuadLightSampling::Auto;
        all.push_back(c);
    }
    all.push_back(
        {"OverheadSquareNearAuto", overhead, {0.3f, -0.2f, 0.6f}, QuadLightSampling::Auto});

    return all;
}

const std::vector<QuadCase>& cases() {
    static const std::vector<QuadCase> c = quad_cases();
    return c;
}

class QuadLightChi2 : public testing::TestWithParam<QuadCase> {};

TEST_P(QuadLightChi2, SampledDirectionsMatchSolidAnglePdf) {
    const QuadCase& c = GetParam();
    const QuadLight& l = c.light;
    ASSERT_GT(dot(c.p - l.corner, l.normal), 0) << "the reference point must face the light";
    test::Chi2Options o;
    o.name = "quad_light_" + c.name;
    o.num_tests = int(cases().size());
    const test::Chi2Result r = test::chi2_sphere_test(
        [&](Vec2f u, float) -> std::optional<Vec3f> {
            const LightSample s = l.sample(c.p, u, c.mode);
            if (!s.valid()) return std::nullopt;
            return s.wi;
        },
        [&](Vec3f wi) { return test::quad_direction_pdf(l, c.p, wi, c.mode); }, o);
    EXPECT_TRUE(r.passed) << r.message;
    EXPECT_EQ(r.failed_samples, 0);
    EXPECT_NEAR(r.pdf_integral, 1.0, 1e-3) << r.message;
}

INSTANTIATE_TEST_SUITE_P(QuadLight, QuadLightChi2, testing::ValuesIn(cases()),
                         [](const testing::TestParamInfo<QuadCase>& i) { return i.param.name; });

}  // namespace
}  // namespace mist
