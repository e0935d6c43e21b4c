// The wavefront kernel's solid-angle sampling of quad lights (spherical_rectangle_lanes.h, 4
// lanes of double with its own atan, sin and cos) against mist's scalar code (QuadLight's
// solid_angle_setup and sample_spherical_rectangle): the same decision where to sample by solid
// angle, the same solid angle and the same warped point, to float precision, from points near
// and far, in front of and behind lights of many sizes and orientations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>

#include "renderer/lights/spherical_rectangle.h"
#include "renderer/wavefront/wavefront_render.h"
#include "tests/renderer/wavefront/lane_test_support.h"
#include "tests/support/render_helpers.h"

namespace mist {
namespace {

using test::exact;

/// Rectangular quad lights from 0.01 to 20 units wide, turned every way: edges ab and ac are
/// orthogonal (mist samples only rectangles by solid angle).
std::string lights_scene(std::mt19937& rng, int count) {
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f), size(-2.0f, 1.3f);
    std::string text = "size 8 8\ncamera 0 0 5 0 0 0 0 1 0 45\n";
    for (int i = 0; i < count; ++i) {
        Vec3f a{unit(rng), unit(rng), unit(rng)}, b{unit(rng), unit(rng), unit(rng)};
        a = normalize(a);
        b = normalize(b - a * dot(a, b));
        b = normalize(b - a * dot(a, b));  // twice: once leaves |cos| up to ~1e-6 in float
        a = a * std::pow(10.0f, size(rng)), b = b * std::pow(10.0f, size(rng));
        const Vec3f corner{3 * unit(rng), 3 * unit(rng), 3 * unit(rng)};
        text += "quadLight " + exact(corner.x) + " " + exact(corner.y) + " " + exact(corner.z);
        for (const Vec3f& e : {a, b})
            text += " " + exact(e.x) + " " + exact(e.y) + " " + exact(e.z);
        text += " 1 1 1\n";
    }
    return text;
}

struct Worst {
    int64_t omega_ulps = 0;
    float uv = 0;
    int compared = 0, sampled = 0;
};

/// 8 lanes at a time, each lane a random light and a point at distance 10^[-3, 1.5] from it.
Worst compare(const Scene& scene, const RenderSettings& s, QuadLightSampling mode,
              std::mt19937& rng, int rounds) {
    std::uniform_real_distribution<float> unit(0.0f, 1.0f), dir(-1.0f, 1.0f), dist(-3.0f, 1.5f);
    std::uniform_int_distribution<int32_t> pick(0, int32_t(scene.lights.size()) - 1);
    Worst w;
    for (int round = 0; round < rounds; ++round) {
        int32_t light[8];
        Vec3f p[8];
        Vec2f u[8], u_in[8];
        float omega[8];
        for (int l = 0; l < 8; ++l) {
            light[l] = pick(rng);
            const QuadLight& q = scene.lights[size_t(light[l])].quad;
            const Vec3f on = q.corner + q.edge_ab * unit(rng) + q.edge_ac * unit(rng);
            const Vec3f d = normalize(Vec3f{dir(rng), dir(rng), dir(rng)});
            p[l] = on + d * std::pow(10.0f, dist(rng));
            u[l] = u_in[l] = {unit(rng), unit(rng)};
        }
        if (!wavefront_quad_solid_angle(scene, s, light, p, u, omega)) return w;
        for (int l = 0; l < 8; ++l) {
            const QuadLight& q = scene.lights[size_t(light[l])].quad;
            const SphericalRectangle r = q.solid_angle_setup(p[l], mode);
            ++w.compared;
            EXPECT_EQ(omega[l] > 0, r.solid_angle > 0)
                << "light " << light[l] << " from " << p[l].x << " " << p[l].y << " " << p[l].z
                << ": " << omega[l] << " against mist's " << r.solid_angle;
            if (!(omega[l] > 0 && r.solid_angle > 0)) {
                EXPECT_EQ(u[l].x, u_in[l].x);
                EXPECT_EQ(u[l].y, u_in[l].y);
                continue;
            }
            ++w.sampled;
            w.omega_ulps = std::max(w.omega_ulps, test::ulps_apart(omega[l], r.solid_angle));
            const Vec2f ref = sample_spherical_rectangle(r, u_in[l]);
            const float e = std::max(std::abs(u[l].x - ref.x), std::abs(u[l].y - ref.y));
            w.uv = std::max(w.uv, e);
        }
    }
    return w;
}

TEST(WavefrontSpherical, SolidAngleAndSamplesAreMistsToFloatPrecision) {
    std::mt19937 rng(1234);
    test::LoadedScene loaded = test::load_test_text(lights_scene(rng, 48));
    const std::unique_ptr<Scene> scene = build_scene(loaded.desc);
    ASSERT_EQ(scene->lights.size(), 48u);
    int rectangles = 0;
    for (const Light& l : scene->lights) rectangles += l.quad.rectangle;
    EXPECT_EQ(rectangles, 48);
    for (QuadLightSampling mode : {QuadLightSampling::SolidAngle, QuadLightSampling::Auto}) {
        RenderSettings s = loaded.settings;
        s.quad_light_sampling = mode;
        const Worst w = compare(*scene, s, mode, rng, 4000);
        if (w.compared == 0) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
        // Both compute in double and round to float: at most one float step apart, where the
        // two doubles fall on either side of a rounding boundary (measured: the solid angles
        // equal in every lane, the points at most 1.5e-8 apart).
        EXPECT_LE(w.omega_ulps, 1);
        EXPECT_LE(w.uv, 1.2e-7f);
        // Enough lanes on the solid-angle path to say so (measured: 25859 and 10089 of 32000).
        EXPECT_GT(w.sampled, 1000);
        std::printf("mode %s: %d lanes, %d sampled by solid angle; worst %lld ulp, uv %.3g\n",
                    mode == QuadLightSampling::Auto ? "auto" : "solid_angle", w.compared, w.sampled,
                    (long long)w.omega_ulps, double(w.uv));
    }
}

}  // namespace
}  // namespace mist
