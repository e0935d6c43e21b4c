// The wavefront kernel's delta lights beside a quad light: a directional light (infinitely far,
// no falloff) and a point light with the course's quadratic attenuation, in a room with a glossy
// floor and a sphere that casts both their shadows. Under NEE on and MIS, lights picked uniformly
// and by power, its image agrees with the specialised kernel's by a Z-test per 4 x 4 block at
// alpha 0.01 Šidák-corrected, at >= 99.75 % of blocks, and of the whole image. Planted in the
// kernel, each of these failed every case: a directional light's shadow ray stopped at distance
// 1, as if the light were near (3 of 160 blocks, max |Z| 17-18); its direction taken for a
// position (about 144 of 160 blocks, max |Z| 72-87).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>

#include "renderer/wavefront/wavefront_render.h"
#include "tests/support/image_compare.h"
#include "tests/support/render_helpers.h"

namespace mist {
namespace {

std::unique_ptr<Scene> three_light_room(test::LoadedScene& loaded) {
    loaded = test::load_test_text(R"(size 64 40
camera 0 1 3 0 0.4 0 0 1 0 45
integrator pathtracer
quadLight -0.9 1.6 -0.5 0 0 0.3 0.3 0 0 6 6 6
directional 0.6 1 0.5 0.5 0.45 0.4
attenuation 0 0 1
point 0.9 0.9 0.6 0.8 0.8 1.2
attenuation 1 0 0
maxverts 6
vertex -3 0 -1
vertex 3 0 -1
vertex 3 0 3
vertex -3 0 3
vertex -3 3 -1
vertex 3 3 -1
diffuse 0.5 0.5 0.5
specular 0.3 0.3 0.3
shininess 40
tri 0 2 1
tri 0 3 2
diffuse 0.7 0.7 0.7
specular 0 0 0
tri 0 1 5
tri 0 5 4
sphere 0 0.35 0 0.35
)");
    return build_scene(loaded.desc);
}

Film render_room(const Scene& scene, const test::LoadedScene& base, const char* kernel,
                 const char* nee, const char* selection, uint64_t seed) {
    test::LoadedScene s = base;
    test::RenderOverrides o;
    o.spp = 512;
    o.seed = seed;
    o.settings = {{"kernel", kernel},
                  {"nee", nee},
                  {"light_selection", selection},
                  {"importance_sampling", "brdf"},
                  {"max_depth", "3"}};
    test::apply_overrides(s, o);
    return test::render(scene, s.settings);
}

TEST(WavefrontDeltaLights, DirectionalAndPointLightsMatchTheSpecialisedKernel) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    test::LoadedScene base;
    const std::unique_ptr<Scene> scene = three_light_room(base);
    ASSERT_EQ(scene->lights.size(), 3u);
    RenderSettings nee_on = base.settings;
    nee_on.nee = NeeMode::On;
    ASSERT_EQ(wavefront_fallback_reason(*scene, nee_on), "");

    const struct {
        const char* nee;
        const char* selection;
    } cases[] = {{"on", "uniform"}, {"mis", "uniform"}, {"mis", "power"}};
    uint64_t seed = 1;
    for (const auto& c : cases) {
        SCOPED_TRACE(std::string("nee ") + c.nee + ", light_selection " + c.selection);
        const Film reference = render_room(*scene, base, "specialized", c.nee, c.selection, seed++);
        const Film image = render_room(*scene, base, "wavefront", c.nee, c.selection, seed++);
        const test::EstimateImage img = test::estimate_from_film(image);
        const test::EstimateImage ref = test::estimate_from_film(reference);
        const test::ZTestResult blocks =
            test::z_test(test::block_average(img, 4), test::block_average(ref, 4));
        const int all = std::max(img.width, img.height);
        const test::ZTestResult whole =
            test::z_test(test::block_average(img, all), test::block_average(ref, all));
        std::printf("nee %s, %s: blocks %s\nwhole image %s\n", c.nee, c.selection,
                    blocks.summary().c_str(), whole.summary().c_str());
        EXPECT_GE(blocks.pass_fraction(), 0.9975);
        EXPECT_EQ(whole.passed, whole.tested);
    }
}

}  // namespace
}  // namespace mist
