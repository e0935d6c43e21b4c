// The specialised path kernels render exactly the image of the general kernel (same samples,
// same arithmetic, branches removed at compile time): every instantiated combination of NEE
// mode, delta lights, emissive surfaces and BSDF policy, bit for bit.
#include <gtest/gtest.h>

#include <string>

#include "formats/settings.h"
#include "tests/support/render_helpers.h"
#include "tests/support/small_scenes.h"

namespace mist {
namespace {

void expect_same_film(const std::string& extra, const std::string& what) {
    for (const char* nee : {"off", "on", "mis"}) {
        test::LoadedScene s = test::load_test_text(
            test::small_box_test(16, 12, "integrator pathtracer\nmaxdepth 3\n" + extra));
        s.settings.spp = 4;
        s.settings.seed = 11;
        apply_settings(s.settings, {{"nee", nee, "test"}});
        RenderSettings general = s.settings;
        general.kernel = KernelChoice::General;
        RenderSettings special = s.settings;
        special.kernel = KernelChoice::Specialized;
        const Film a = test::render(s.desc, general), b = test::render(s.desc, special);
        for (int y = 0; y < a.height(); ++y)
            for (int x = 0; x < a.width(); ++x)
                for (int c = 0; c < 3; ++c) {
                    ASSERT_EQ(a.pixel(x, y).mean[c], b.pixel(x, y).mean[c])
                        << what << ", nee " << nee << ", pixel " << x << "," << y;
                    ASSERT_EQ(a.pixel(x, y).m2[c], b.pixel(x, y).m2[c]);
                }
    }
}

TEST(PathKernel, SpecializedEqualsGeneralOnALambertScene) {
    expect_same_film("", "lambert only");
}
TEST(PathKernel, SpecializedEqualsGeneralWithGlossyMaterials) {
    expect_same_film("brdf ggx\nspecular 0.5 0.5 0.5\nroughness 0.2\n", "ggx");
    expect_same_film("specular 0.4 0.4 0.4\nshininess 30\n", "phong");
}
TEST(PathKernel, SpecializedEqualsGeneralWithEmissiveSurfacesAndDeltaLights) {
    expect_same_film("emission 0.5 0.2 0.1\n", "emissive surfaces");
    expect_same_film("point 0 1.5 0.5 2 2 2\ndirectional 0 1 1 0.3 0.3 0.3\n", "delta lights");
    expect_same_film("maxdepth 1\nemission 0.5 0.2 0.1\npoint 0 1.5 0.5 2 2 2\n",
                     "direct light only, emissive, delta");
}

}  // namespace
}  // namespace mist
