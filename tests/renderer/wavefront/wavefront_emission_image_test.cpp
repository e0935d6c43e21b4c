// The wavefront kernel's emissive surfaces (a material's emission on ordinary geometry: found
// by rays only, not sampled as lights), in a room lit by a quad light with an emissive panel
// (triangles) and an emissive sphere: under NEE off, NEE on and MIS (1 and 4 bounces) its image
// agrees with the specialised kernel's by a Z-test per 4 x 4 block at alpha 0.01 Šidák-corrected,
// at >= 99.75 % of blocks, and of the whole image. Planted in the kernel, each of these failed:
//  - the ray of the last bounce not traced under NEE on (as without emissive surfaces, where it
//    could find nothing that counts): 45 of 160 blocks under NEE on, max |Z| 14;
//  - no surface emission added for the last bounce's ray (traced and finished in the same round,
//    without a rebuild of its hit): that and 153 of 160 blocks under MIS with 1 bounce, max |Z|
//    58.
// The same room without its quad light, lit by the emissive surfaces alone, under NEE off, on
// and MIS (nothing to sample).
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

/// The room, with the quad light where `quad_light`, else lit by its emissive surfaces alone.
std::unique_ptr<Scene> glowing_room(test::LoadedScene& loaded, bool quad_light = true) {
    loaded = test::load_test_text(std::string(R"(size 64 40
camera 0 0.9 3 0 0.5 0 0 1 0 45
integrator pathtracer
)") + (quad_light ? "quadLight 0.4 1.8 -0.6 0 0 0.3 0.3 0 0 12 12 12\n" : "") +
                                  R"(maxverts 12
)" + test::floor_and_back_wall_vertices() +
                                  R"(diffuse 0.6 0.6 0.6
specular 0.2 0.2 0.2
shininess 30
tri 0 2 1
tri 0 3 2
specular 0 0 0
tri 0 1 5
tri 0 5 4
vertex -1.2 0.2 -0.9
vertex -0.4 0.2 -0.9
vertex -0.4 1.0 -0.9
vertex -1.2 1.0 -0.9
diffuse 0.2 0.2 0.2
emission 3 2 0.5
tri 6 7 8
tri 6 8 9
diffuse 0.5 0.5 0.5
emission 0.6 0.1 0.1
sphere 0.3 0.3 0 0.3
emission 0 0 0
)");
    return build_scene(loaded.desc);
}

Film render_room(const Scene& scene, const test::LoadedScene& base, const char* kernel,
                 const char* nee, const char* max_depth, uint64_t seed) {
    return test::render_with(scene, base, 512, seed,
                             {{"kernel", kernel},
                              {"nee", nee},
                              {"importance_sampling", "brdf"},
                              {"max_depth", max_depth}});
}

/// Renders each (nee, max_depth) case with both kernels and Z-tests the wavefront's image
/// against the other's.
void expect_kernels_agree(const Scene& scene, const test::LoadedScene& base,
                          const std::vector<std::pair<const char*, const char*>>& cases) {
    uint64_t seed = 1;
    for (const auto& [nee, max_depth] : cases) {
        SCOPED_TRACE(std::string("nee ") + nee + ", max_depth " + max_depth);
        const Film reference = render_room(scene, base, "specialized", nee, max_depth, seed++);
        const Film image = render_room(scene, base, "wavefront", nee, max_depth, seed++);
        test::expect_films_agree(image, reference,
                                 std::string("nee ") + nee + ", max_depth " + max_depth);
    }
}

TEST(WavefrontEmission, EmissiveSurfacesMatchTheSpecialisedKernel) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    test::LoadedScene base;
    const std::unique_ptr<Scene> scene = glowing_room(base);
    ASSERT_TRUE(scene->features.has_emissive_surfaces);
    ASSERT_EQ(wavefront_fallback_reason(*scene, base.settings), "");
    expect_kernels_agree(*scene, base, {{"off", "3"}, {"on", "2"}, {"mis", "1"}, {"mis", "4"}});
}

TEST(WavefrontEmission, EmissiveSurfacesAloneMatchTheSpecialisedKernel) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    test::LoadedScene base;
    const std::unique_ptr<Scene> scene = glowing_room(base, false);
    ASSERT_TRUE(scene->lights.empty());
    ASSERT_EQ(wavefront_fallback_reason(*scene, base.settings), "");
    // No light to sample: NEE on and MIS must neither lose nor double the emission.
    expect_kernels_agree(*scene, base, {{"off", "3"}, {"on", "3"}, {"mis", "3"}});
}

}  // namespace
}  // namespace mist
