// The wavefront kernel's light sample for NEE (nee_lanes.h: sample_light_point) against mist's
// Light::sample (quad_light.h, point_light.h, directional_light.h) with the same numbers: the
// same decision whether the sample is usable, the same direction and distance, a point light's
// falloff and a quad light's solid-angle pdf, within a stated float tolerance, for quad lights
// sampled by area and by solid angle, attenuated point lights and directional lights.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>

#include "renderer/lights/light.h"
#include "renderer/scene/scene.h"
#include "renderer/wavefront/wavefront_scene.h"
#include "tests/renderer/wavefront/lane_test_support.h"
#include "tests/support/render_helpers.h"

namespace mist {
namespace {

using test::lane;
using test::rel_error;

float max_abs(Vec3f v) {
    return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
}

using test::exact;

std::string exact(Vec3f v) {
    return exact(v.x) + " " + exact(v.y) + " " + exact(v.z);
}

/// Quad lights (rectangles and parallelograms, 0.03 to 6 wide, turned every way), then
/// point lights under several attenuations, then directional lights.
std::string lights_scene(std::mt19937& rng) {
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f), size(-1.5f, 0.8f), c(0.0f, 0.5f);
    std::string text = "size 8 8\ncamera 0 0 5 0 0 0 0 1 0 45\n";
    for (int i = 0; i < 24; ++i) {
        Vec3f a = normalize(Vec3f{unit(rng), unit(rng), unit(rng)});
        Vec3f b = normalize(Vec3f{unit(rng), unit(rng), unit(rng)});
        if (i % 2 == 0) {  // a rectangle: mist may sample it by solid angle
            b = normalize(b - a * dot(a, b));
            b = normalize(b - a * dot(a, b));
        }
        a = a * std::pow(10.0f, size(rng)), b = b * std::pow(10.0f, size(rng));
        text += "quadLight " + exact(Vec3f{2 * unit(rng), 2 * unit(rng), 2 * unit(rng)}) + " " +
                exact(a) + " " + exact(b) + " 1 2 3\n";
    }
    for (int i = 0; i < 12; ++i) {
        text += "attenuation " + exact(i % 4 == 0 ? 1.0f : c(rng)) + " " + exact(c(rng)) + " " +
                exact(i % 3 == 0 ? 0.0f : c(rng)) + "\n";
        text += "point " + exact(Vec3f{2 * unit(rng), 2 * unit(rng), 2 * unit(rng)}) + " 4 5 6\n";
    }
    for (int i = 0; i < 4; ++i)
        text += "directional " + exact(Vec3f{unit(rng), unit(rng), unit(rng)}) + " 1 1 1\n";
    return text;
}

struct Worst {
    double wi = 0, dist = 0, pdf = 0, falloff = 0;
    int quads = 0, points = 0, directionals = 0, unusable = 0;
};

/// 8 lanes at a time, each a random light and a point 10^[-2, 1] from a random place near it.
Worst compare(const Scene& scene, const RenderSettings& s, std::mt19937& rng, int rounds) {
    const WavefrontScene tables(scene, s);
    const uint32_t quads = uint32_t(tables.kernel().quad_light_count);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f), dist(-2.0f, 1.0f);
    std::uniform_int_distribution<uint32_t> pick(0, uint32_t(scene.lights.size()) - 1);
    Worst w;
    for (int round = 0; round < rounds; ++round) {
        uint32_t light[8];
        float p[3][8], u[2][8], wi[3][8], d[8], falloff[8], pdf[8];
        int32_t ok[8];
        for (int l = 0; l < 8; ++l) {
            light[l] = pick(rng);
            const Light& L = scene.lights[light[l]];
            const Vec3f near =
                L.type == LightType::Quad
                    ? L.quad.corner + L.quad.edge_ab * unit(rng) + L.quad.edge_ac * unit(rng)
                    : L.point.position;
            test::set_lane(p, l, near + test::random_unit(rng) * std::pow(10.0f, dist(rng)));
            u[0][l] = unit(rng), u[1][l] = unit(rng);
        }
        EXPECT_TRUE(mist_wavefront::light_sample_probe(tables.kernel(), light, p, u, wi, d, falloff,
                                                       pdf, ok));
        for (int l = 0; l < 8; ++l) {
            const Light& L = scene.lights[light[l]];
            // The kernel's light rows are mist's light indices, quad lights first.
            EXPECT_EQ(light[l] < quads, L.type == LightType::Quad) << "light " << light[l];
            const Vec3f at = lane(p, l);
            const LightSample ref = L.sample(at, {u[0][l], u[1][l]}, s.quad_light_sampling);
            // Both round the light point to float (the kernel with FMA), so they may differ by
            // a few float steps of its coordinates, and the direction and distance by those
            // steps over the distance: errors are measured in units of
            //   step = 2^-23 (|p| + |light's corner| + |ab| + |ac|) / distance.
            float extent = max_abs(at);
            if (L.type == LightType::Quad)
                extent += max_abs(L.quad.corner) + length(L.quad.edge_ab) + length(L.quad.edge_ac);
            else if (L.type == LightType::Point)
                extent += max_abs(L.point.position);
            const double step = 0x1p-23 * double(extent) / double(d[l]);
            if (L.type == LightType::Quad) {
                // Where the light is seen almost edge on, float rounding may decide either way.
                const float cos_l = -dot(lane(wi, l), L.quad.normal);
                if (std::abs(cos_l) < 1e-4f) continue;
                ++w.quads;
                EXPECT_EQ(ok[l] == 1, ref.valid())
                    << "quad light " << light[l] << ", cos " << cos_l;
                if (!ref.valid() || ok[l] != 1) {
                    ++w.unusable;
                    continue;
                }
                // dist^2 / (cos area) or 1 / omega: the distance twice, and the cosine's error
                // (a direction error) over the cosine.
                w.pdf = std::max(w.pdf, rel_error(pdf[l], ref.pdf) / (step * (1 + 1 / cos_l)));
            } else if (L.type == LightType::Point) {
                ++w.points;
                EXPECT_EQ(ok[l] == 1, ref.valid()) << "point light " << light[l];
                // mist divides the intensity by the falloff; so does the kernel's contribution.
                w.falloff = std::max(w.falloff,
                                     rel_error(L.point.intensity.r / falloff[l], ref.radiance.r));
            } else {
                ++w.directionals;
                EXPECT_EQ(d[l], ref.distance);  // infinity
                EXPECT_EQ(falloff[l], 1.0f);
                // The kernel normalises the stored unit direction once more.
                for (int c = 0; c < 3; ++c) EXPECT_NEAR(lane(wi, l)[c], ref.wi[c], 2.4e-7);
                continue;
            }
            for (int c = 0; c < 3; ++c)
                w.wi = std::max(w.wi, std::abs(double(lane(wi, l)[c]) - ref.wi[c]) / step);
            w.dist = std::max(w.dist, rel_error(d[l], ref.distance) / step);
        }
    }
    return w;
}

TEST(WavefrontLightSampleLanes, LightSampleIsMists) {
    MIST_SKIP_WITHOUT_WAVEFRONT();
    std::mt19937 rng(53);
    test::LoadedScene loaded = test::load_test_text(lights_scene(rng));
    const std::unique_ptr<Scene> scene = build_scene(loaded.desc);
    ASSERT_EQ(scene->lights.size(), 40u);
    for (QuadLightSampling mode :
         {QuadLightSampling::Area, QuadLightSampling::SolidAngle, QuadLightSampling::Auto}) {
        RenderSettings s = loaded.settings;
        s.quad_light_sampling = mode;
        const Worst w = compare(*scene, s, rng, 3000);
        // Direction, distance and pdf within 4 steps of the light point (above; measured at
        // most 1.8), the falloff within 4 float steps (measured 2.4).
        EXPECT_LE(w.wi, 4.0);
        EXPECT_LE(w.dist, 4.0);
        EXPECT_LE(w.pdf, 4.0);
        EXPECT_LE(w.falloff, 4.8e-7);
        // Every kind of light drawn, and quad lights seen from behind too.
        EXPECT_GT(w.quads, 5000);
        EXPECT_GT(w.points, 2000);
        EXPECT_GT(w.directionals, 500);
        EXPECT_GT(w.unusable, 500);
        std::printf(
            "mode %d: %d quad, %d point, %d directional lanes (%d quad unusable); worst "
            "wi %.3g, dist %.3g, pdf %.3g, falloff %.3g\n",
            int(mode), w.quads, w.points, w.directionals, w.unusable, w.wi, w.dist, w.pdf,
            w.falloff);
    }
}

}  // namespace
}  // namespace mist
