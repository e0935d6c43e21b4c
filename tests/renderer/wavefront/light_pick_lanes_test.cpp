// The wavefront kernel's light pick (kernel_tables.h: Tables::pick_light and pick_probability,
// uniform or by power through the alias table that wavefront_scene.cpp copies from mist's
// LightSampler) against mist's LightSampler::sample and pmf: the same light for every u, and
// the same probability, bit for bit. With 5 lights the tables sit in registers, with 37 they
// are gathered.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <random>
#include <string>

#include "renderer/lights/light_sampler.h"
#include "renderer/scene/scene.h"
#include "renderer/wavefront/wavefront_scene.h"
#include "tests/renderer/wavefront/lane_test_support.h"
#include "tests/support/render_helpers.h"

namespace mist {
namespace {

/// Quad, point and directional lights of powers over 6 decades (and one of power 0).
std::string lights_scene(int count) {
    std::mt19937 rng(41);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f), decade(-3.0f, 3.0f);
    std::string text = "size 8 8\ncamera 0 0 5 0 0 0 0 1 0 45\n";
    for (int i = 0; i < count; ++i) {
        const float e = i == 3 ? 0.0f : std::pow(10.0f, decade(rng));
        const std::string le =
            std::to_string(e) + " " + std::to_string(e * unit(rng)) + " " + std::to_string(e);
        const std::string at = std::to_string(4 * unit(rng) - 2) + " " +
                               std::to_string(4 * unit(rng) - 2) + " " +
                               std::to_string(-4 * unit(rng));
        if (i % 3 == 0) {
            const float a = 0.1f + unit(rng), b = 0.1f + unit(rng);
            text += "quadLight " + at + " " + std::to_string(a) + " 0 0 0 " + std::to_string(b) +
                    " 0 " + le + "\n";
        } else if (i % 3 == 1) {
            text += "point " + at + " " + le + "\n";
        } else {
            text += "directional 0 0 1 " + le + "\n";
        }
    }
    return text;
}

void compare(int count, const std::string& selection) {
    test::LoadedScene loaded = test::load_test_text(lights_scene(count));
    test::RenderOverrides o;
    o.settings = {{"light_selection", selection}};
    test::apply_overrides(loaded, o);
    const std::unique_ptr<Scene> scene = build_scene(loaded.desc);
    ASSERT_EQ(scene->lights.size(), size_t(count));
    const LightSampler& chooser = scene->light_sampler(loaded.settings.light_selection);
    const WavefrontScene tables(*scene, loaded.settings);
    std::mt19937 rng(42);
    int picked_zero = 0;
    std::vector<int> counts(size_t(count), 0);
    for (int r = 0; r < 20000; ++r) {
        float u[8], pmf[8];
        uint32_t light[8];
        for (int l = 0; l < 8; ++l) u[l] = test::random_u(rng);
        if (r == 0) u[0] = 0.0f, u[1] = 1.0f - 1.0f / 16777216.0f;  // both ends of [0, 1)
        ASSERT_TRUE(mist_wavefront::light_pick_probe(tables.kernel(), u, light, pmf));
        for (int l = 0; l < 8; ++l) {
            const uint32_t want = chooser.sample(u[l]);
            ASSERT_EQ(light[l], want) << selection << ", u = " << u[l];
            // The probability NEE divides by: bit for bit (a float copy of mist's pmf).
            EXPECT_EQ(pmf[l], chooser.pmf(want)) << selection << ", light " << want;
            picked_zero += chooser.pmf(want) == 0;
            ++counts[want];
        }
    }
    EXPECT_EQ(picked_zero, 0);  // a light of power 0 is never picked
    int used = 0;
    for (int c : counts) used += c > 0;
    std::printf("%s, %d lights: 160000 picks, %d lights picked\n", selection.c_str(), count, used);
}

TEST(WavefrontLightPickLanes, UniformPickIsMists) {
    MIST_SKIP_WITHOUT_WAVEFRONT();
    compare(5, "uniform");
    compare(37, "uniform");
}

TEST(WavefrontLightPickLanes, PowerPickThroughTheAliasTableIsMists) {
    MIST_SKIP_WITHOUT_WAVEFRONT();
    compare(5, "power");
    compare(37, "power");
}

}  // namespace
}  // namespace mist
