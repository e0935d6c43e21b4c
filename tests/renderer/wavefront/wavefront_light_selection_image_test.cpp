// The wavefront kernel's light selection by power (light_selection=power), in a room lit by two
// quad lights of the same size, one 100x brighter than the other:
//  - with a glossy floor (Phong s = 500, whose highlight of the bright light BSDF sampling finds
//    about as often as light sampling does), its image agrees with the specialised kernel's by
//    a Z-test, per 4 x 4 block at alpha 0.01 Šidák-corrected, at >= 99.75 % of blocks, and of
//    the whole image. A pick that does not follow its own pmf is biased and fails it: with the
//    uniform pmf in the emission's MIS weight, 4 of 160 blocks failed (max |Z| 8.5).
//  - a kernel that picked uniformly would pass that, so with a diffuse floor and direct light
//    only, where the light pick is most of the noise, the median pixel variance must be under
//    half the uniform render's (measured: 0.02x).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "renderer/wavefront/wavefront_render.h"
#include "tests/support/film_agreement.h"
#include "tests/support/render_helpers.h"
#include "tests/support/small_scenes.h"

namespace mist {
namespace {

/// The room: a floor (Phong kd 0.5, ks 0.3 at s = 500 when `glossy`, else Lambert 0.7) and a
/// back wall, a sphere, the two lights facing down.
std::unique_ptr<Scene> two_light_room(bool glossy, test::LoadedScene& loaded) {
    const std::string floor = glossy ? "diffuse 0.5 0.5 0.5\nspecular 0.3 0.3 0.3\nshininess 500\n"
                                     : "diffuse 0.7 0.7 0.7\n";
    loaded = test::load_test_text(R"(size 64 40
camera 0 0.8 3 0 0.3 0 0 1 0 45
integrator pathtracer
quadLight -0.5 1.2 -0.9 0 0 0.2 0.2 0 0 40 40 40
quadLight 0.3 1.2 -0.9 0 0 0.2 0.2 0 0 0.4 0.4 0.4
maxverts 6
)" + test::floor_and_back_wall_vertices() +
                                  floor + R"(tri 0 2 1
tri 0 3 2
diffuse 0.7 0.7 0.7
specular 0 0 0
tri 0 1 5
tri 0 5 4
sphere 0 0.3 0 0.3
)");
    return build_scene(loaded.desc);
}

Film render_room(const Scene& scene, const test::LoadedScene& base, const char* kernel,
                 const char* selection, uint64_t seed, const char* max_depth = "3") {
    return test::render_with(scene, base, 512, seed,
                             {{"kernel", kernel},
                              {"light_selection", selection},
                              {"nee", "mis"},
                              {"importance_sampling", "brdf"},
                              {"max_depth", max_depth}});
}

TEST(WavefrontLightSelection, PowerSelectionMatchesTheSpecialisedKernel) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    test::LoadedScene base;
    const std::unique_ptr<Scene> scene = two_light_room(true, base);
    ASSERT_EQ(scene->lights.size(), 2u);
    RenderSettings power_settings = base.settings;
    power_settings.light_selection = LightSelection::Power;
    ASSERT_EQ(wavefront_fallback_reason(*scene, power_settings), "");

    const Film ref = render_room(*scene, base, "specialized", "power", 1);
    const Film power = render_room(*scene, base, "wavefront", "power", 2);
    test::expect_films_agree(power, ref, "power selection, wavefront against specialised");
}

TEST(WavefrontLightSelection, PowerSelectionPicksTheBrightLightMostly) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    test::LoadedScene base;
    const std::unique_ptr<Scene> scene = two_light_room(false, base);
    // Direct light only, and the same seed: the same random numbers, only the pick differs.
    const double v_power =
        test::median_variance_of_mean(render_room(*scene, base, "wavefront", "power", 3, "1"));
    const double v_uniform =
        test::median_variance_of_mean(render_room(*scene, base, "wavefront", "uniform", 3, "1"));
    std::printf("median variance of the pixel mean: power %.3g, uniform %.3g (ratio %.3f)\n",
                v_power, v_uniform, v_power / v_uniform);
    EXPECT_LT(v_power, 0.5 * v_uniform);
}

}  // namespace
}  // namespace mist
