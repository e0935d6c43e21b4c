// The wavefront kernel's next-event estimation against the specialised kernel's, in a room with
// a glossy floor (Phong s = 300) and a sphere under a large quad light close above them (where
// BSDF sampling and light sampling both matter under MIS), with a directional light (infinitely
// far, no falloff) and a point light with the course's quadratic attenuation. Each image agrees
// with the specialised kernel's by a Z-test per 4 x 4 block at alpha 0.01 Šidák-corrected, at
// >= 99.75 % of blocks, and of the whole image:
//  - delta lights, under NEE on and MIS, lights picked uniformly and by power, and under NEE
//    off (each delta light sampled at every vertex, the quad light found by bounces only);
//  - several light samples per vertex (light_samples), stratified (light_stratify: 4 samples on
//    a 2 x 2 grid; 5, the fifth not stratified) or not, and the power heuristic with beta 3
//    (only a beta applied to one weight and not the other would bias the image: one beta for
//    both is another valid MIS, which no Z-test tells from beta 2).
// With technique_aovs, each technique's image (light samples, bounces) is Z-tested too, under
// MIS, NEE on and NEE off; planted, camera-seen emission in the bounces' AOV failed 12-16 of
// 160 blocks, light samples in the bounces' AOV nearly all of them.
// With the quad light alone and direct light only, 4 stratified light samples must have under
// 0.6x the median pixel variance of 4 plain ones at the same seed (measured 0.33x).
// Planted in the kernel, each of these failed (blocks failed of 160, max |Z|):
//  - a directional light's shadow ray stopped at distance 1: 11-14 in every delta case, 17-26;
//  - its direction taken for a position: 118-133, 48-50;
//  - light samples' MIS weight without the factor n: 43 and 63, 37 and 46 (the MIS cases);
//  - the emission's MIS weight without it: 41 and 61, 24 and 28;
//  - the strata ignored: variance ratio 1.00;
//  - beta 3 in the light samples' weights but 2 in the emission's: the whole image (blocks
//    passed, their mean Z 0.35);
//  - under NEE off, the delta lights not sampled: 157 of 160, 53; their pick probability
//    applied: 158 of 160, 101.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "renderer/wavefront/wavefront_render.h"
#include "tests/support/film_agreement.h"
#include "tests/support/render_helpers.h"
#include "tests/support/small_scenes.h"

namespace mist {
namespace {

/// The room, lit by the quad light and, with `delta_lights`, the directional and point lights.
std::unique_ptr<Scene> three_light_room(test::LoadedScene& loaded, bool delta_lights = true) {
    const std::string delta = delta_lights ? R"(directional 0.6 1 0.5 0.5 0.45 0.4
attenuation 0 0 1
point 0.9 0.9 0.6 0.8 0.8 1.2
attenuation 1 0 0
)"
                                           : "";
    loaded = test::load_test_text(R"(size 64 40
camera 0 1 3 0 0.4 0 0 1 0 45
integrator pathtracer
quadLight -0.6 1.3 -0.6 0 0 1.2 1.2 0 0 2 2 2
)" + delta + R"(maxverts 6
)" + test::floor_and_back_wall_vertices() +
                                  R"(diffuse 0.5 0.5 0.5
specular 0.3 0.3 0.3
shininess 300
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

struct NeeCase {
    const char* nee;
    const char* selection;
    const char* light_samples = "1";
    const char* stratify = "off";
    const char* max_depth = "3";
    const char* mis_power = "2";
    const char* technique_aovs = "off";
};

Film render_room(const Scene& scene, const test::LoadedScene& base, const char* kernel,
                 const NeeCase& c, uint64_t seed) {
    return test::render_with(scene, base, 512, seed,
                             {{"kernel", kernel},
                              {"nee", c.nee},
                              {"light_selection", c.selection},
                              {"light_samples", c.light_samples},
                              {"light_stratify", c.stratify},
                              {"importance_sampling", "brdf"},
                              {"max_depth", c.max_depth},
                              {"mis_power", c.mis_power},
                              {"technique_aovs", c.technique_aovs}});
}

/// Renders each case with both kernels and Z-tests the wavefront's image against the other's:
/// the radiance, or with technique AOVs each technique's image too.
void expect_kernels_agree(const Scene& scene, const test::LoadedScene& base,
                          const std::vector<NeeCase>& cases) {
    uint64_t seed = 1;
    for (const NeeCase& c : cases) {
        const bool aovs = std::string(c.technique_aovs) == "on";
        const std::string what = std::string("nee ") + c.nee + ", " + c.selection + ", " +
                                 c.light_samples + " light samples, stratify " + c.stratify +
                                 ", mis_power " + c.mis_power;
        SCOPED_TRACE(what);
        const Film reference = render_room(scene, base, "specialized", c, seed++);
        const Film image = render_room(scene, base, "wavefront", c, seed++);
        ASSERT_EQ(image.has_technique_aovs(), aovs);
        const std::pair<test::FilmLayer, const char*> layers[] = {
            {test::FilmLayer::Radiance, "radiance"},
            {test::FilmLayer::Nee, "light samples' AOV"},
            {test::FilmLayer::Bsdf, "bounces' AOV"}};
        for (const auto& [layer, name] : layers)
            if (layer == test::FilmLayer::Radiance || aovs)
                test::expect_films_agree(image, reference, what + ", " + name, layer);
    }
}

TEST(WavefrontNee, DirectionalAndPointLightsMatchTheSpecialisedKernel) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    test::LoadedScene base;
    const std::unique_ptr<Scene> scene = three_light_room(base);
    ASSERT_EQ(scene->lights.size(), 3u);
    RenderSettings nee_on = base.settings;
    nee_on.nee = NeeMode::On;
    ASSERT_EQ(wavefront_fallback_reason(*scene, nee_on), "");

    expect_kernels_agree(
        *scene, base,
        {{"off", "uniform"}, {"on", "uniform"}, {"mis", "uniform"}, {"mis", "power"}});
}

TEST(WavefrontNee, SeveralLightSamplesMatchTheSpecialisedKernel) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    test::LoadedScene base;
    const std::unique_ptr<Scene> scene = three_light_room(base);
    RenderSettings four = base.settings;
    four.nee = NeeMode::Mis;
    four.light_samples = 4;
    ASSERT_EQ(wavefront_fallback_reason(*scene, four), "");
    expect_kernels_agree(*scene, base,
                         {{"on", "uniform", "4", "on"},
                          {"mis", "power", "5", "on"},
                          {"mis", "uniform", "4", "off"},
                          {"mis", "uniform", "2", "off", "3", "3"}});
}

TEST(WavefrontNee, TechniqueAovsMatchTheSpecialisedKernel) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    test::LoadedScene base;
    const std::unique_ptr<Scene> scene = three_light_room(base);
    RenderSettings aovs = base.settings;
    aovs.technique_aovs = true;
    ASSERT_EQ(wavefront_fallback_reason(*scene, aovs), "");
    // MIS (both techniques), NEE on (the bounces' AOV is 0 from the lights) and off (the delta
    // lights in the light samples' AOV).
    expect_kernels_agree(*scene, base,
                         {{"mis", "power", "2", "off", "3", "2", "on"},
                          {"on", "uniform", "1", "off", "3", "2", "on"},
                          {"off", "uniform", "1", "off", "3", "2", "on"}});
}

TEST(WavefrontNee, StratifiedLightSamplesHaveLessVariance) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    test::LoadedScene base;
    const std::unique_ptr<Scene> scene = three_light_room(base, false);
    // The quad light only (picks among several would spread each pixel's strata over them),
    // direct light only, where the light samples are most of the noise, and the same seed.
    const NeeCase stratified{"on", "power", "4", "on", "1"}, plain{"on", "power", "4", "off", "1"};
    const double v_stratified =
        test::median_variance_of_mean(render_room(*scene, base, "wavefront", stratified, 7));
    const double v_plain =
        test::median_variance_of_mean(render_room(*scene, base, "wavefront", plain, 7));
    std::printf("median variance of the pixel mean: stratified %.3g, not %.3g (ratio %.3f)\n",
                v_stratified, v_plain, v_stratified / v_plain);
    EXPECT_LT(v_stratified, 0.6 * v_plain);
}

}  // namespace
}  // namespace mist
