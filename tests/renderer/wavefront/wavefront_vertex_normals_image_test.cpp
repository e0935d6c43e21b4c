// The wavefront kernel's shading normals (meshes with vertex normals), on two coarse tessellated
// spheres (a glossy Phong one and a GGX one, 8 x 16 facets, whose interpolated normals differ
// from the facets' by up to 11 degrees) and three panels whose vertex normals lean far from
// their geometric normal, on a floor without vertex normals:
//  - its image agrees with the specialised kernel's by a Z-test per 4 x 4 block at alpha 0.01
//    Šidák-corrected, at >= 99.75 % of blocks, and of the whole image;
//  - the same scene with flat normals does not: the test sees what the normals change (a kernel
//    that ignored them would fail the first part).
// Planted in the kernel, each of these failed the first part: shading normals that face away
// from the viewer kept (instead of the geometric normal; 28 of 118 blocks, max |Z| 34), bounces
// below the geometric surface kept (30 blocks, max |Z| 22). The third rule, no light sample
// from behind the geometric surface, changes no image: the surface itself would block the
// shadow ray (it saves that ray).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "renderer/wavefront/wavefront_render.h"
#include "tests/support/film_agreement.h"
#include "tests/support/render_helpers.h"

namespace mist {
namespace {

/// A latitude-longitude sphere of `rings` x `segments` facets around `centre`, in the course's
/// format: with `smooth`, vertex normals (vertexnormal / trinormal), else flat (vertex / tri).
/// `first` is the index of its first vertex in its list.
std::string tessellated_sphere(float cx, float cy, float cz, float r, bool smooth, int first) {
    constexpr int kRings = 8, kSegments = 16;
    constexpr double kPi = 3.14159265358979323846;
    std::string out;
    char line[160];
    for (int i = 0; i <= kRings; ++i)
        for (int j = 0; j < kSegments; ++j) {
            const double theta = kPi * i / kRings, phi = 2 * kPi * j / kSegments;
            const double nx = std::sin(theta) * std::cos(phi), ny = std::cos(theta),
                         nz = std::sin(theta) * std::sin(phi);
            if (smooth)
                std::snprintf(line, sizeof line, "vertexnormal %.7g %.7g %.7g %.7g %.7g %.7g\n",
                              cx + r * nx, cy + r * ny, cz + r * nz, nx, ny, nz);
            else
                std::snprintf(line, sizeof line, "vertex %.7g %.7g %.7g\n", cx + r * nx,
                              cy + r * ny, cz + r * nz);
            out += line;
        }
    const char* tri = smooth ? "trinormal" : "tri";
    for (int i = 0; i < kRings; ++i)
        for (int j = 0; j < kSegments; ++j) {
            const int a = first + i * kSegments + j,
                      b = first + i * kSegments + (j + 1) % kSegments;
            const int c = a + kSegments, d = b + kSegments;
            // Outward winding; the poles' degenerate triangles are left out.
            if (i > 0) {
                std::snprintf(line, sizeof line, "%s %d %d %d\n", tri, a, b, c);
                out += line;
            }
            if (i < kRings - 1) {
                std::snprintf(line, sizeof line, "%s %d %d %d\n", tri, b, d, c);
                out += line;
            }
        }
    return out;
}

/// Three panels whose vertex normals lean far from their geometric normal, where each of
/// mist's rules for shading normals decides much of the image:
///  - on the floor, leaning 70 degrees away from the viewer: the shading normal faces away,
///    and mist shades with the geometric normal instead;
///  - on the floor, leaning 50 degrees towards the viewer: many bounces around the shading
///    normal go below the panel, and must end there (or they would find the floor);
///  - upright in front of the spheres, facing the viewer and leaning 60 degrees up: the light
///    is behind its plane but above the shading normal's (no shadow ray is traced).
/// `first`: as above.
std::string leaning_panels(bool smooth, int first) {
    struct Panel {
        float corners[4][3];
        float normal[3];
    };
    const double r50 = 50 * 3.14159265358979323846 / 180, r70 = 70 * 3.14159265358979323846 / 180;
    const Panel panels[3] = {
        {{{-1, 0.02f, 0.6f}, {-0.05f, 0.02f, 0.6f}, {-0.05f, 0.02f, 1.4f}, {-1, 0.02f, 1.4f}},
         {0, float(std::cos(r70)), -float(std::sin(r70))}},
        {{{0.05f, 0.02f, 0.6f}, {1, 0.02f, 0.6f}, {1, 0.02f, 1.4f}, {0.05f, 0.02f, 1.4f}},
         {0, float(std::cos(r50)), float(std::sin(r50))}},
        {{{-1, 0.02f, 0.55f}, {1, 0.02f, 0.55f}, {1, 0.3f, 0.55f}, {-1, 0.3f, 0.55f}},
         {0, 0.8660254f, 0.5f}},
    };
    std::string out;
    char line[160];
    for (int k = 0; k < 3; ++k) {
        const Panel& q = panels[k];
        for (const auto& c : q.corners) {
            if (smooth)
                std::snprintf(line, sizeof line, "vertexnormal %g %g %g %.7g %.7g %.7g\n", c[0],
                              c[1], c[2], q.normal[0], q.normal[1], q.normal[2]);
            else
                std::snprintf(line, sizeof line, "vertex %g %g %g\n", c[0], c[1], c[2]);
            out += line;
        }
        const char* tri = smooth ? "trinormal" : "tri";
        const int b = first + 4 * k;
        std::snprintf(line, sizeof line, "%s %d %d %d\n%s %d %d %d\n", tri, b, b + 1, b + 2, tri, b,
                      b + 2, b + 3);
        out += line;
    }
    return out;
}

std::unique_ptr<Scene> spheres_on_floor(bool smooth, test::LoadedScene& loaded) {
    const int first_second = smooth ? 9 * 16 : 4 + 9 * 16;
    loaded = test::load_test_text(
        std::string(R"(size 64 40
camera 0 1 2.6 0 0.45 0 0 1 0 40
integrator pathtracer
nexteventestimation mis
importancesampling brdf
maxdepth 3
quadLight -0.6 2 -0.4 0 0 0.8 1.2 0 0 25 25 25
maxverts 300
maxvertnorms 300
diffuse 0.6 0.6 0.6
vertex -4 0 -3
vertex 4 0 -3
vertex 4 0 4
vertex -4 0 4
tri 0 2 1
tri 0 3 2
diffuse 0.3 0.1 0.1
specular 0.5 0.5 0.5
shininess 60
)") + tessellated_sphere(-0.55f, 0.5f, 0.0f, 0.5f, smooth, smooth ? 0 : 4) +
        "brdf ggx\ndiffuse 0.1 0.1 0.3\nspecular 0.6 0.6 0.6\nroughness 0.15\n" +
        tessellated_sphere(0.55f, 0.5f, 0.0f, 0.5f, smooth, first_second) +
        "brdf phong\ndiffuse 0.5 0.5 0.5\nspecular 0.3 0.3 0.3\nshininess 20\n" +
        leaning_panels(smooth, first_second + 9 * 16));
    return build_scene(loaded.desc);
}

Film render_spheres(const Scene& scene, const test::LoadedScene& base, const char* kernel,
                    uint64_t seed) {
    return test::render_with(scene, base, 512, seed, {{"kernel", kernel}});
}

test::ZTestResult block_test(const Film& a, const Film& b, int block) {
    return test::z_test(test::block_average(test::estimate_from_film(a), block),
                        test::block_average(test::estimate_from_film(b), block));
}

TEST(WavefrontVertexNormals, ShadingNormalsMatchTheSpecialisedKernel) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    test::LoadedScene smooth_base, flat_base;
    const std::unique_ptr<Scene> smooth = spheres_on_floor(true, smooth_base);
    const std::unique_ptr<Scene> flat = spheres_on_floor(false, flat_base);
    // The floor's mesh has no vertex normals, the spheres' has.
    const auto has_normals = [](const MeshData& m) { return !m.normals.empty(); };
    ASSERT_TRUE(std::any_of(smooth->meshes.begin(), smooth->meshes.end(), has_normals));
    ASSERT_FALSE(std::all_of(smooth->meshes.begin(), smooth->meshes.end(), has_normals));
    ASSERT_EQ(wavefront_fallback_reason(*smooth, smooth_base.settings), "");

    const Film reference = render_spheres(*smooth, smooth_base, "specialized", 1);
    const Film wavefront = render_spheres(*smooth, smooth_base, "wavefront", 2);
    test::expect_films_agree(wavefront, reference, "smooth, wavefront against specialised");

    // The same facets shaded flat: what the test above would see if the normals were ignored.
    const Film flat_image = render_spheres(*flat, flat_base, "wavefront", 2);
    const test::ZTestResult flat_blocks = block_test(flat_image, reference, 4);
    std::printf("flat, wavefront against smooth specialised: blocks %s\n",
                flat_blocks.summary().c_str());
    EXPECT_LT(flat_blocks.pass_fraction(), 0.9975);
}

}  // namespace
}  // namespace mist
