// Fast checks of renderer/lights/{quad_light,light_sampler}.h. The distribution of
// QuadLight::sample's directions is the chi-square test in quad_light_stat_test.cpp.
#include "renderer/lights/quad_light.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <vector>

#include "renderer/lights/light_sampler.h"
#include "renderer/sampling/rng.h"
#include "tests/renderer/lights/quad_light_geometry.h"
#include "tests/support/chi2.h"

namespace mist {
namespace {

constexpr float kOneMinus = 0x1.fffffep-1f;
constexpr QuadLightSampling kAllQuadModes[] = {
    QuadLightSampling::Area, QuadLightSampling::SolidAngle, QuadLightSampling::Auto};

// Emits downwards (-normalize(ab x ac) = -z) from z = 1.
QuadLight overhead() {
    return QuadLight::make({-0.5f, -0.5f, 1}, {1, 0, 0}, {0, 1, 0}, {2, 3, 4});
}
// A skewed parallelogram, emitting towards +x roughly.
QuadLight tilted() {
    return QuadLight::make({1.0f, -0.4f, 0.1f}, {0.2f, 0.1f, 0.9f}, {0.1f, 0.8f, -0.1f}, {1, 1, 1});
}

TEST(QuadLight, MakeComputesNormalAndArea) {
    const QuadLight l = overhead();
    EXPECT_FLOAT_EQ(l.area, 1.0f);
    EXPECT_TRUE(l.normal == (Vec3f{0, 0, -1}));
    const QuadLight t = tilted();
    EXPECT_NEAR(t.area, length(cross(t.edge_ab, t.edge_ac)), 1e-6f);
    EXPECT_NEAR(length(t.normal), 1.0f, 1e-6f);
    EXPECT_NEAR(dot(t.normal, t.edge_ab), 0.0f, 1e-6f);
    EXPECT_NEAR(dot(t.normal, t.edge_ac), 0.0f, 1e-6f);
    EXPECT_NEAR(t.power(), luminance(t.radiance) * t.area * kPi, 1e-6f);
}

TEST(QuadLight, SampleIsConsistent) {
    for (const QuadLightSampling mode : kAllQuadModes)
        for (const QuadLight& l : {overhead(), tilted()}) {
            SCOPED_TRACE(int(mode));
            const Vec3f p = l.corner + 0.5f * l.edge_ab + 0.5f * l.edge_ac + 1.5f * l.normal +
                            Vec3f{0.1f, -0.2f, 0.05f};
            Pcg32 rng(1, 2);
            for (int i = 0; i < 10'000; ++i) {
                Vec2f u;
                u.x = rng.next_float();
                u.y = rng.next_float();
                const LightSample s = l.sample(p, u, mode);
                ASSERT_TRUE(s.valid());
                EXPECT_FALSE(s.is_delta);
                EXPECT_NEAR(length(s.wi), 1.0f, 1e-5f);
                EXPECT_NEAR(length(s.position - p), s.distance, 1e-5f * s.distance);
                EXPECT_NEAR(length(p + s.wi * s.distance - s.position), 0.0f, 1e-5f);
                EXPECT_NEAR(s.pdf, l.pdf_solid_angle(p, s.position, mode), 1e-5f * s.pdf);
                const std::optional<Vec3f> y = test::intersect_quad(l, p, s.wi);
                ASSERT_TRUE(y.has_value());
                EXPECT_NEAR(s.pdf, test::quad_direction_pdf(l, p, s.wi, mode), 1e-3f * s.pdf);
                EXPECT_TRUE(s.normal == l.normal);
                EXPECT_TRUE(s.radiance == l.radiance);
            }
        }
}

// The solid angle of the spherical-rectangle set-up against the closed form for an a x b
// rectangle seen from height h above its centre: 4 atan(a b / (2 h sqrt(4 h^2 + a^2 + b^2))).
TEST(QuadLight, SphericalRectangleSolidAngleMatchesTheClosedForm) {
    const QuadLight l = overhead();  // 1 x 1 at z = 1, centred on the z axis
    for (float h : {0.05f, 0.5f, 2.0f, 20.0f}) {
        const Vec3f p{0, 0, 1 - h};
        const SphericalRectangle r = spherical_rectangle(p, l.corner, l.edge_ab, l.edge_ac);
        const double exact = 4.0 * std::atan(1.0 / (2.0 * h * std::sqrt(4.0 * h * h + 2.0)));
        EXPECT_NEAR(r.solid_angle, exact, 2e-5 * exact + 1e-6) << "h " << h;
    }
    // In the light's plane: no solid angle (area sampling takes over).
    EXPECT_EQ(spherical_rectangle({3, 0, 1}, l.corner, l.edge_ab, l.edge_ac).solid_angle, 0.0f);
}

TEST(QuadLight, SolidAnglePdfIntegratesToOne) {
    // From points in front of the light, near and far, the directions to a uniform point on the
    // light have a density whose integral over the sphere is 1.
    const QuadLight l = overhead(), t = tilted();
    struct Case {
        const QuadLight* light;
        Vec3f p;
    };
    const std::vector<Case> cases = {{&l, {0.1f, -0.2f, 0}},
                                     {&l, {0.3f, 0.2f, 0.9f}},
                                     {&l, {3, 1, -1}},
                                     {&t, {2.5f, 0.1f, 0.3f}},
                                     {&t, {1.3f, 0.2f, 0.6f}}};
    for (const Case& c : cases) {
        ASSERT_GT(dot(c.p - c.light->corner, c.light->normal), 0)
            << "the point must face the light";
        test::Chi2Options coarse;  // a coarser grid than the chi-square test's, to stay fast
        coarse.theta_res = 25;
        const double integral = test::integrate_pdf_sphere(
            [&](Vec3f w) { return test::quad_direction_pdf(*c.light, c.p, w); }, coarse);
        EXPECT_NEAR(integral, 1.0, 1e-4)
            << "p = (" << c.p.x << ", " << c.p.y << ", " << c.p.z << ")";
    }
}

TEST(QuadLight, IsOneSided) {
    for (const QuadLight& l : {overhead(), tilted()})
        for (QuadLightSampling mode : kAllQuadModes) {
            const Vec3f centre = l.corner + 0.5f * l.edge_ab + 0.5f * l.edge_ac;
            const Vec3f behind = centre - 0.7f * l.normal + 0.2f * l.edge_ab;
            Pcg32 rng(3, 4);
            for (int i = 0; i < 1000; ++i) {
                Vec2f u;
                u.x = rng.next_float();
                u.y = rng.next_float();
                const LightSample s = l.sample(behind, u, mode);
                EXPECT_FALSE(s.valid());
                EXPECT_EQ(s.pdf, 0.0f);
                EXPECT_EQ(
                    l.pdf_solid_angle(behind, l.corner + u.x * l.edge_ab + u.y * l.edge_ac, mode),
                    0.0f);
            }
            // A sample point that coincides with the reference point fails.
            EXPECT_FALSE(l.sample(l.corner, {0, 0}, mode).valid());
            // Radiance leaves the front only.
            EXPECT_TRUE(l.emitted(l.normal) == l.radiance);
            EXPECT_TRUE(is_black(l.emitted(-l.normal)));
        }
}

TEST(QuadLight, PointInItsPlaneSeesNoSolidAngle) {
    const QuadLight l = overhead();  // the plane z = 1, exactly representable
    const Vec3f in_plane{1.5f, -0.25f, 1.0f};
    for (QuadLightSampling mode : kAllQuadModes) {
        for (Vec2f u : {Vec2f{0.5f, 0.5f}, Vec2f{0, 0}, Vec2f{kOneMinus, 0.3f}})
            EXPECT_FALSE(l.sample(in_plane, u, mode).valid());
        EXPECT_EQ(l.pdf_solid_angle(in_plane, {0, 0, 1}, mode), 0.0f);
    }
}

TEST(QuadLight, AutoSamplesSolidAngleWithinOneLongestEdgeOfTheCentre) {
    // A 1 x 0.5 light: the longest edge is 1.
    const QuadLight l = QuadLight::make({-0.5f, -0.25f, 1}, {1, 0, 0}, {0, 0.5f, 0}, {1, 1, 1});
    const auto solid_angle_at = [&](Vec3f p) {
        return l.solid_angle_setup(p, QuadLightSampling::Auto).solid_angle > 0;
    };
    EXPECT_TRUE(solid_angle_at({0, 0, 0.05f}));        // just below the centre
    EXPECT_TRUE(solid_angle_at({0.6f, 0.5f, 0.5f}));   // 0.93 from the centre
    EXPECT_FALSE(solid_angle_at({0, 0, -0.01f}));      // 1.01 below the centre
    EXPECT_FALSE(solid_angle_at({0.8f, 0.7f, 0.6f}));  // 1.14 from it
    EXPECT_FALSE(solid_angle_at({0, 0, 1.2f}));        // behind the light: it never lights this
    // The same points under the other two rules.
    for (const Vec3f p : {Vec3f{0, 0, 0.05f}, Vec3f{0, 0, -0.01f}}) {
        EXPECT_TRUE(l.solid_angle_setup(p, QuadLightSampling::SolidAngle).solid_angle > 0);
        EXPECT_EQ(l.solid_angle_setup(p, QuadLightSampling::Area).solid_angle, 0.0f);
    }
    // A parallelogram that is not a rectangle stays by area.
    const QuadLight t = tilted();
    EXPECT_EQ(t.solid_angle_setup(t.centre + 0.1f * t.normal, QuadLightSampling::Auto).solid_angle,
              0.0f);
}

// ---- LightSampler ----

TEST(LightSampler, UniformPmfIsOneOverN) {
    const std::vector<float> powers = {1, 0, 5, 2.5f, 0, 100};
    const LightSampler s(powers, LightSelection::Uniform);
    ASSERT_EQ(s.size(), powers.size());
    for (uint32_t i = 0; i < powers.size(); ++i) EXPECT_FLOAT_EQ(s.pmf(i), 1.0f / 6.0f);
    EXPECT_TRUE(LightSampler({}, LightSelection::Uniform).empty());
}

TEST(LightSampler, PowerPmfIsProportionalToPower) {
    const std::vector<float> powers = {1, 0, 5, 2.5f, 0, 100, -3};  // negative counts as 0
    const LightSampler s(powers, LightSelection::Power);
    const double total = 1 + 5 + 2.5 + 100;
    double sum = 0;
    for (uint32_t i = 0; i < powers.size(); ++i) {
        EXPECT_NEAR(s.pmf(i), std::max(0.0f, powers[i]) / total, 1e-7) << i;
        sum += s.pmf(i);
    }
    EXPECT_NEAR(sum, 1.0, 1e-6);
    // All zero: falls back to uniform.
    const LightSampler z({0, 0, 0}, LightSelection::Power);
    for (uint32_t i = 0; i < 3; ++i) EXPECT_FLOAT_EQ(z.pmf(i), 1.0f / 3.0f);
}

TEST(LightSampler, ZeroPowerLightsAreNeverChosen) {
    for (const std::vector<float>& powers :
         std::vector<std::vector<float>>{{0, 1, 0, 2, 0},
                                         {0, 0, 3},
                                         {4, 0, 0},
                                         {0, 1e-3f, 0, 1e3f, 0, 0},
                                         {1, 0, 1, 0, 1, 0}}) {
        const LightSampler s(powers, LightSelection::Power);
        std::vector<float> us = {0.0f, kOneMinus, 0.5f};
        // The cdf's steps and the floats either side of them.
        float acc = 0;
        for (uint32_t i = 0; i < powers.size(); ++i) {
            acc += s.pmf(i);
            for (float u : {acc, std::nextafter(acc, 0.0f), std::nextafter(acc, 1.0f)})
                if (u >= 0 && u < 1) us.push_back(u);
        }
        Pcg32 rng(5, 6);
        for (int i = 0; i < 10'000; ++i) us.push_back(rng.next_float());
        for (float u : us) {
            const uint32_t i = s.sample(u);
            ASSERT_LT(i, powers.size());
            EXPECT_GT(powers[i], 0.0f) << "u = " << u << " chose light " << i;
            EXPECT_GT(s.pmf(i), 0.0f);
        }
    }
}

TEST(LightSampler, SampleProbabilitiesEqualPmfExactly) {
    // next_float returns k 2^-24, k < 2^24, each equally likely: count them all.
    const std::vector<float> powers = {3, 0, 1, 7.5f, 0.25f, 0, 12};
    for (LightSelection sel : {LightSelection::Uniform, LightSelection::Power}) {
        const LightSampler s(powers, sel);
        std::vector<double> count(powers.size(), 0);
        for (uint32_t k = 0; k < (1u << 24); ++k) count[s.sample(float(k) * 0x1p-24f)] += 1;
        for (uint32_t i = 0; i < powers.size(); ++i)
            EXPECT_NEAR(count[i] * 0x1p-24, s.pmf(i), 1e-6) << "light " << i;
    }
}

}  // namespace
}  // namespace mist
