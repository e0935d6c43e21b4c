#include "formats/cse168_format.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "renderer/render_settings.h"
#include "tests/support/test_paths.h"

namespace mist {
namespace {

// Line 1 of most test inputs, so that the line under test is line 2.
constexpr const char* kCamera = "camera 0 0 5 0 0 0 0 1 0 45\n";

Cse168Scene parse(const std::string& body) {
    return parse_cse168(kCamera + body, "x.test");
}

/// The diagnostics of a parse that must fail.
std::vector<Diagnostic> errors_of(const std::string& text) {
    try {
        parse_cse168(text, "x.test");
    } catch (const InputError& e) {
        return e.diagnostics();
    }
    ADD_FAILURE() << "no InputError for:\n" << text;
    return {};
}

void expect_near(Vec3f a, Vec3f b, float tol = 1e-5f) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}

/// World positions of triangle t of mesh m.
std::array<Vec3f, 3> corners(const MeshDesc& m, size_t t) {
    const auto& tri = m.triangles.at(t);
    return {m.positions.at(tri[0]), m.positions.at(tri[1]), m.positions.at(tri[2])};
}

constexpr const char* kQuad = "vertex -1 -1 0\nvertex 1 -1 0\nvertex 1 1 0\nvertex -1 1 0\n";

TEST(Cse168Format, SizeCameraOutput) {
    const auto r =
        parse_cse168("size 320 200\ncamera 1 2 3 4 5 6 0 0 1 30\noutput out.png\n", "x.test");
    const CameraDesc& c = r.scene.camera;
    EXPECT_EQ(c.width, 320);
    EXPECT_EQ(c.height, 200);
    EXPECT_EQ(c.eye, (Vec3f{1, 2, 3}));
    EXPECT_EQ(c.look_at, (Vec3f{4, 5, 6}));
    EXPECT_EQ(c.up, (Vec3f{0, 0, 1}));
    EXPECT_FLOAT_EQ(c.fovy_degrees, 30);
    EXPECT_EQ(r.scene.output, "out.png");
    EXPECT_EQ(r.scene.location.file, "x.test");
    EXPECT_TRUE(r.scene.meshes.empty());
    EXPECT_TRUE(r.scene.materials.empty());  // materials exist only for geometry
}

TEST(Cse168Format, LaterCameraReplacesEarlier) {
    const auto r =
        parse_cse168("camera 0 0 5 0 0 0 0 1 0 45\ncamera 0 0 -7 0 0 0 0 1 0 60\n", "x.test");
    EXPECT_EQ(r.scene.camera.eye, (Vec3f{0, 0, -7}));
    EXPECT_FLOAT_EQ(r.scene.camera.fovy_degrees, 60);
}

TEST(Cse168Format, MissingCameraIsAnError) {
    const auto errors = errors_of("size 10 10\n");
    ASSERT_EQ(errors.size(), 1u);
    EXPECT_EQ(errors[0].location, "x.test");
    EXPECT_NE(errors[0].message.find("no camera command"), std::string::npos);
}

TEST(Cse168Format, TriangleAtIdentityKeepsWindingAndMaterial) {
    const auto r = parse(std::string("maxverts 4\n") + kQuad + "tri 0 1 2\ntri 0 2 3\n");
    ASSERT_EQ(r.scene.meshes.size(), 1u);
    const MeshDesc& m = r.scene.meshes[0];
    ASSERT_EQ(m.triangles.size(), 2u);
    EXPECT_EQ(m.positions.size(), 4u);  // shared corners are not duplicated
    EXPECT_TRUE(m.normals.empty());
    const auto c = corners(m, 0);
    expect_near(c[0], {-1, -1, 0});
    expect_near(c[1], {1, -1, 0});
    expect_near(c[2], {1, 1, 0});
    const Vec3f n = cross(c[1] - c[0], c[2] - c[0]);
    EXPECT_GT(n.z, 0);  // counter-clockwise seen from +z
    EXPECT_EQ(m.triangle_materials, (std::vector<uint32_t>{0, 0}));
    ASSERT_EQ(r.scene.materials.size(), 1u);
    EXPECT_EQ(r.scene.materials[0], MaterialDesc{});
    EXPECT_EQ(m.location.file, "x.test");
    EXPECT_EQ(m.location.line, 7);
}

TEST(Cse168Format, TransformsRightMultiply) {
    // translate then rotate: the rotation applies first, (1,0,0) -> (0,1,0) -> (1,1,0).
    auto r = parse("translate 1 0 0\nrotate 0 0 1 90\nvertex 1 0 0\ntri 0 0 0\n");
    expect_near(r.scene.meshes.at(0).positions.at(0), {1, 1, 0});
    // rotate then translate: (1,0,0) -> (2,0,0) -> (0,2,0).
    r = parse("rotate 0 0 1 90\ntranslate 1 0 0\nvertex 1 0 0\ntri 0 0 0\n");
    expect_near(r.scene.meshes.at(0).positions.at(0), {0, 2, 0});
    // scale then translate: (1,0,0) -> (2,1,1) -> (4,3,4).
    r = parse("scale 2 3 4\ntranslate 1 1 1\nvertex 1 0 0\ntri 0 0 0\n");
    expect_near(r.scene.meshes.at(0).positions.at(0), {4, 3, 4});
}

TEST(Cse168Format, PushPopRestoresTransform) {
    const auto r = parse(
        "vertex 1 0 0\ntranslate 0 0 1\npushTransform\nscale 2 2 2\ntri 0 0 0\npopTransform\n"
        "tri 0 0 0\npushTransform\npushTransform\nrotate 1 0 0 90\npopTransform\ntri 0 0 0\n"
        "popTransform\n");
    const MeshDesc& m = r.scene.meshes.at(0);
    ASSERT_EQ(m.triangles.size(), 3u);
    expect_near(corners(m, 0)[0], {2, 0, 1});  // T * S: scaled, then moved
    expect_near(corners(m, 1)[0], {1, 0, 1});
    expect_near(corners(m, 2)[0], {1, 0, 1});
}

TEST(Cse168Format, VertexCacheIsPerTransform) {
    const auto r = parse(std::string(kQuad) +
                         "tri 0 1 2\ntri 0 2 3\ntranslate 0 0 -1\ntri 0 1 2\ntri 0 2 3\n"
                         "tri 3 2 1\n");
    const MeshDesc& m = r.scene.meshes.at(0);
    ASSERT_EQ(m.triangles.size(), 5u);
    EXPECT_EQ(m.positions.size(), 8u);  // one copy of the quad per transform
    expect_near(corners(m, 2)[0], {-1, -1, -1});
    expect_near(corners(m, 3)[2], {-1, 1, -1});
    EXPECT_EQ(m.triangles[0][0], m.triangles[1][0]);
    EXPECT_NE(m.triangles[0][0], m.triangles[2][0]);
    EXPECT_EQ(m.triangles[4][1], m.triangles[3][1]);
}

TEST(Cse168Format, VerticesDeclaredUnderAnyTransformAreObjectSpace) {
    // The transform applies when `tri` is read, not when `vertex` is.
    const auto r = parse(
        "translate 5 0 0\nvertex 1 0 0\npushTransform\npopTransform\n"
        "translate 0 1 0\ntri 0 0 0\n");
    expect_near(r.scene.meshes.at(0).positions.at(0), {6, 1, 0});
}

TEST(Cse168Format, MaterialStateAndDedupe) {
    const auto r = parse(std::string(kQuad) +
                         "diffuse 1 0 0\ntri 0 1 2\ndiffuse 0 1 0\ntri 0 1 2\n"
                         "diffuse 1 0 0\ntri 0 1 2\nsphere 0 0 0 1\n"
                         "ambient 0.1 0.2 0.3\nspecular 0.4 0.5 0.6\nshininess 30\n"
                         "emission 1 2 3\nbrdf ggx\nroughness 0.25\nsphere 0 0 0 1\n"
                         "diffuse 0 0 0\ndiffuse 1 0 0\nbrdf phong\nbrdf ggx\nsphere 1 1 1 1\n");
    const auto& mats = r.scene.materials;
    ASSERT_EQ(mats.size(), 3u);
    EXPECT_EQ(r.scene.meshes.at(0).triangle_materials, (std::vector<uint32_t>{0, 1, 0}));
    EXPECT_EQ(mats[0].diffuse, (Rgb{1, 0, 0}));
    EXPECT_EQ(mats[1].diffuse, (Rgb{0, 1, 0}));
    EXPECT_EQ(mats[0].ambient, (Rgb{0.2f, 0.2f, 0.2f}));  // course default
    ASSERT_EQ(r.scene.spheres.size(), 3u);
    EXPECT_EQ(r.scene.spheres[0].material, 0u);
    EXPECT_EQ(r.scene.spheres[1].material, 2u);
    EXPECT_EQ(r.scene.spheres[2].material, 2u);  // same state reached again
    const MaterialDesc& g = mats[2];
    EXPECT_EQ(g.brdf, BrdfKind::Ggx);
    EXPECT_EQ(g.diffuse, (Rgb{1, 0, 0}));
    EXPECT_EQ(g.ambient, (Rgb{0.1f, 0.2f, 0.3f}));
    EXPECT_EQ(g.specular, (Rgb{0.4f, 0.5f, 0.6f}));
    EXPECT_FLOAT_EQ(g.shininess, 30);
    EXPECT_EQ(g.emission, (Rgb{1, 2, 3}));
    EXPECT_FLOAT_EQ(g.roughness, 0.25f);
}

TEST(Cse168Format, Sphere) {
    const auto r = parse("diffuse 0.5 0.5 0.5\ntranslate 1 2 3\nscale 2 1 1\nsphere 0 1 0 0.5\n");
    ASSERT_EQ(r.scene.spheres.size(), 1u);
    const SphereDesc& s = r.scene.spheres[0];
    EXPECT_EQ(s.center, (Vec3f{0, 1, 0}));  // object space
    EXPECT_FLOAT_EQ(s.radius, 0.5f);
    expect_near(s.world_from_object.apply_point({1, 0, 0}), {3, 2, 3});
    expect_near(s.world_from_object.apply_point({0, 0, 0}), {1, 2, 3});
    EXPECT_EQ(r.scene.materials.at(s.material).diffuse, (Rgb{0.5f, 0.5f, 0.5f}));
    EXPECT_EQ(s.location.line, 5);
}

TEST(Cse168Format, TriNormalMeshUsesInverseTranspose) {
    const auto r = parse(
        "maxvertnorms 3\nvertexnormal 0 0 0 1 1 0\nvertexnormal 1 0 0 0 0 1\n"
        "vertexnormal 0 1 0 0 0 1\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
        "tri 0 1 2\nrotate 0 0 1 45\nscale 2 1 1\ntrinormal 0 1 2\n");
    ASSERT_EQ(r.scene.meshes.size(), 2u);
    EXPECT_TRUE(r.scene.meshes[0].normals.empty());
    const MeshDesc& m = r.scene.meshes[1];
    ASSERT_EQ(m.triangles.size(), 1u);
    ASSERT_EQ(m.normals.size(), m.positions.size());
    const float h = std::sqrt(0.5f);
    expect_near(corners(m, 0)[1], {2 * h, 2 * h, 0});  // scaled, then rotated
    // M = R S, so (M^-1)^T = R S^-1: (1,1,0) -> R (0.5,1,0), normalized.
    const Vec3f n = m.normals[m.triangles[0][0]];
    expect_near(n, normalize(Vec3f{-1, 3, 0}));
    const Vec3f tangent = corners(m, 0)[1] - corners(m, 0)[2];  // M (1,-1,0), _|_ (1,1,0)
    EXPECT_NEAR(dot(n, tangent), 0, 1e-5f);
    expect_near(m.normals[m.triangles[0][2]], {0, 0, 1});
}

TEST(Cse168Format, OnlyNonEmptyMeshesAreMade) {
    const auto r = parse("vertex 0 0 0\nvertexnormal 0 0 0 0 0 1\ntrinormal 0 0 0\n");
    ASSERT_EQ(r.scene.meshes.size(), 1u);
    EXPECT_EQ(r.scene.meshes[0].normals.size(), 1u);
}

TEST(Cse168Format, Lights) {
    const auto r = parse(
        "point 1 2 3 0.1 0.2 0.3\nattenuation 0 0 1\npoint 4 5 6 1 1 1\n"
        "directional 0 1 0 0.5 0.5 0.5\n"
        "quadLight -0.25 1.999 -0.25 0 0 0.5  0.5 0 0  30 26 21\n"
        "translate 0 10 0\npoint 0 0 0 1 1 1\nrotate 0 0 1 90\ndirectional 1 0 0 1 1 1\n"
        "quadLight 0 0 0 1 0 0 0 0 1 1 1 1\n");
    const auto& points = r.scene.point_lights;
    ASSERT_EQ(points.size(), 3u);
    EXPECT_EQ(points[0].position, (Vec3f{1, 2, 3}));
    EXPECT_EQ(points[0].intensity, (Rgb{0.1f, 0.2f, 0.3f}));
    EXPECT_EQ(points[0].attenuation, (Vec3f{1, 0, 0}));  // default, not the later command
    EXPECT_EQ(points[1].attenuation, (Vec3f{0, 0, 1}));
    EXPECT_EQ(points[2].attenuation, (Vec3f{0, 0, 1}));
    EXPECT_EQ(points[1].location.line, 4);
    expect_near(points[2].position, {0, 10, 0});

    const auto& dirs = r.scene.directional_lights;
    ASSERT_EQ(dirs.size(), 2u);
    EXPECT_EQ(dirs[0].direction, (Vec3f{0, 1, 0}));
    EXPECT_EQ(dirs[0].radiance, (Rgb{0.5f, 0.5f, 0.5f}));
    expect_near(dirs[1].direction, {0, 1, 0});  // rotated, not translated

    const auto& quads = r.scene.quad_lights;
    ASSERT_EQ(quads.size(), 2u);
    EXPECT_EQ(quads[0].corner, (Vec3f{-0.25f, 1.999f, -0.25f}));
    EXPECT_EQ(quads[0].edge_ab, (Vec3f{0, 0, 0.5f}));
    EXPECT_EQ(quads[0].edge_ac, (Vec3f{0.5f, 0, 0}));
    EXPECT_EQ(quads[0].radiance, (Rgb{30, 26, 21}));
    EXPECT_EQ(quads[0].location.line, 6);
    expect_near(quads[1].corner, {0, 10, 0});
    expect_near(quads[1].edge_ab, {0, 1, 0});
    expect_near(quads[1].edge_ac, {0, 0, 1});
    EXPECT_TRUE(r.scene.materials.empty());  // lights take no material
}

TEST(Cse168Format, CourseDefaultSettings) {
    const auto r = parse("");
    ASSERT_EQ(r.settings.size(), 10u);
    for (const auto& a : r.settings) EXPECT_EQ(a.location, "x.test: course default");
    RenderSettings s;  // mist's own defaults differ from the course's
    apply_settings(s, r.settings);
    EXPECT_EQ(s.integrator, IntegratorKind::Raytracer);
    EXPECT_EQ(s.spp, 1);
    EXPECT_EQ(s.max_depth, 5);
    EXPECT_EQ(s.nee, NeeMode::Off);
    EXPECT_EQ(s.importance_sampling, DirectionSampling::Hemisphere);
    EXPECT_FALSE(s.russian_roulette);
    EXPECT_EQ(s.light_samples, 1);
    EXPECT_FALSE(s.light_stratify);
    EXPECT_FLOAT_EQ(s.gamma, 1);
    EXPECT_EQ(s.sampler, SamplerKind::Centered);
}

TEST(Cse168Format, FileSettingsOverrideDefaultsInOrder) {
    const auto r = parse(
        "integrator pathtracer\nspp 64\nmaxdepth -1\nnexteventestimation mis\n"
        "russianroulette on\nimportancesampling brdf\nlightsamples 9\nlightstratify on\n"
        "gamma 2.2\nspp 32\n");
    ASSERT_EQ(r.settings.size(), 20u);
    EXPECT_EQ(r.settings[10].key, "integrator");
    EXPECT_EQ(r.settings[10].location, "x.test:2");
    EXPECT_EQ(r.settings[12].key, "max_depth");
    EXPECT_EQ(r.settings[12].value, "-1");
    EXPECT_EQ(r.settings[13].key, "nee");
    EXPECT_EQ(r.settings[19].key, "spp");
    EXPECT_EQ(r.settings[19].location, "x.test:11");
    RenderSettings s;
    apply_settings(s, r.settings);
    EXPECT_EQ(s.integrator, IntegratorKind::PathTracer);
    EXPECT_EQ(s.spp, 32);  // the last one wins
    EXPECT_EQ(s.max_depth, -1);
    EXPECT_EQ(s.nee, NeeMode::Mis);
    EXPECT_TRUE(s.russian_roulette);
    EXPECT_EQ(s.importance_sampling, DirectionSampling::Brdf);
    EXPECT_EQ(s.light_samples, 9);
    EXPECT_TRUE(s.light_stratify);
    EXPECT_FLOAT_EQ(s.gamma, 2.2f);
    EXPECT_EQ(s.sampler, SamplerKind::Centered);
}

TEST(Cse168Format, TrailingCommentsAndCrLf) {
    const auto r = parse_cse168(
        "# header\n\n   \t\n  # indented comment\r\n"
        "size 10 20 # trailing comment\r\n"
        "\tcamera 0 0 5  0 0 0\t0 1 0 45 #camera 1 1 1 0 0 0 0 1 0 30\r\n"
        "vertex 0 0 0 #a\nvertex 1 0 0\nvertex 0 1 0\ntri 0 1 2 # tri 9 9 9\n"
        "output a.png #b.png",
        "x.test");
    EXPECT_EQ(r.scene.camera.width, 10);
    EXPECT_EQ(r.scene.camera.height, 20);
    EXPECT_FLOAT_EQ(r.scene.camera.fovy_degrees, 45);
    EXPECT_EQ(r.scene.meshes.at(0).triangles.size(), 1u);
    EXPECT_EQ(r.scene.output, "a.png");
}

TEST(Cse168Format, NumberForms) {
    const auto r = parse("vertex +1 -.5 2.\nvertex 1e2 -0 0.25E-1\ntri 0 +1 1\n");
    const MeshDesc& m = r.scene.meshes.at(0);
    const auto c = corners(m, 0);
    EXPECT_EQ(c[0], (Vec3f{1, -0.5f, 2}));
    EXPECT_EQ(c[1], (Vec3f{100, 0, 0.025f}));
}

TEST(Cse168Format, ZeroCountsAreAccepted) {
    EXPECT_NO_THROW(parse("maxverts 0\nmaxvertnorms 0\n"));
}

struct BadInput {
    std::string body;      ///< appended to kCamera, so the bad line is line 2
    std::string location;  ///< "x.test:2" unless stated
    std::string message;   ///< substring of the first diagnostic's message
};

TEST(Cse168Format, MalformedInputs) {
    const std::vector<BadInput> cases = {
        {"vertex 1 2\n", "x.test:2", "vertex: expected 3 numbers, got 2"},
        {"vertex 1 2 3 4\n", "x.test:2", "vertex: expected 3 numbers, got 4"},
        {"tri 0 1\n", "x.test:2", "tri: expected 3 integers, got 2"},
        {"size 640\n", "x.test:2", "size: expected 2 integers, got 1"},
        {"camera 0 0 5 0 0 0 0 1 0\n", "x.test:2", "camera: expected 10 numbers, got 9"},
        {"pushTransform 1\n", "x.test:2", "pushTransform: expected no arguments, got 1"},
        {"output\n", "x.test:2", "output: expected 1 argument, got 0"},
        {"quadLight 0 0 0 1 0 0 0 1 0 1 1 1 1\n", "x.test:2", "expected 12 numbers, got 13"},
        {"diffuse abc 0 0\n", "x.test:2", "diffuse: 'abc' is not a number"},
        {"vertex 1.2.3 0 0\n", "x.test:2", "vertex: '1.2.3' is not a number"},
        {"vertex nan 0 0\n", "x.test:2", "vertex: 'nan' is not a finite number"},
        {"vertex 0 inf 0\n", "x.test:2", "vertex: 'inf' is not a finite number"},
        {"vertex 0 0 -infinity\n", "x.test:2", "'-infinity' is not a finite number"},
        {"vertex 1e400 0 0\n", "x.test:2", "vertex: '1e400' is out of range"},
        {"vertex 1e39 0 0\n", "x.test:2", "vertex: '1e39' is out of range"},
        {"vertex 1,5 0 0\n", "x.test:2", "'1,5' is not a number"},
        {"vertex ++1 0 0\n", "x.test:2", "'++1' is not a number"},
        {"vertex 0 0 1#x\n", "x.test:2", "'1#x' is not a number"},  // '#' must start a token
        {"size 640.5 480\n", "x.test:2", "size: '640.5' is not an integer"},
        {"size 0 480\n", "x.test:2", "size: width and height must be in [1, 16384]"},
        {"size 640 16385\n", "x.test:2", "size: width and height must be in [1, 16384]"},
        {"size 99999999999999999999 1\n", "x.test:2", "size: '99999999999999999999' is out"},
        {"maxverts -1\n", "x.test:2", "maxverts: count must be >= 0"},
        {"maxvertnorms x\n", "x.test:2", "maxvertnorms: 'x' is not an integer"},
        {"sphre 0 0 0 1\n", "x.test:2", "unknown command 'sphre'; did you mean 'sphere'?"},
        {"pushtransform\n", "x.test:2", "did you mean 'pushTransform'?"},
        {"quadlight 0 0 0 1 0 0 0 1 0 1 1 1\n", "x.test:2", "did you mean 'quadLight'?"},
        {"frobnicate 1\n", "x.test:2", "unknown command 'frobnicate'"},
        {std::string(kQuad) + "tri 0 1 7\n", "x.test:6",
         "tri: index 7 out of range (4 vertices declared)"},
        {std::string(kQuad) + "tri 4 0 1\n", "x.test:6", "tri: index 4 out of range"},
        {"vertex 0 0 0\ntri 0 -1 0\n", "x.test:3", "tri: index -1 out of range (1 vertices"},
        {"tri 0 0 0\n", "x.test:2", "tri: index 0 out of range (0 vertices declared)"},
        {"vertex 0 0 0\ntrinormal 0 0 0\n", "x.test:3", "trinormal: index 0 out of range"},
        {"vertexnormal 0 0 0 0 0 0\n", "x.test:2", "vertexnormal: normal must be non-zero"},
        {"popTransform\n", "x.test:2", "popTransform: no matching pushTransform"},
        {"pushTransform\npopTransform\npopTransform\n", "x.test:4", "no matching pushTransform"},
        {"sphere 0 0 0 0\n", "x.test:2", "sphere: radius must be > 0, got 0"},
        {"sphere 0 0 0 -1\n", "x.test:2", "sphere: radius must be > 0"},
        {"rotate 0 0 0 45\n", "x.test:2", "rotate: axis must be non-zero"},
        {"scale 1 0 1\n", "x.test:2", "scale: scale factors must be non-zero"},
        {"diffuse 1 -0.5 0\n", "x.test:2", "diffuse: colour components must be >= 0"},
        {"ambient -1 0 0\n", "x.test:2", "ambient: colour components must be >= 0"},
        {"specular 0 0 -1\n", "x.test:2", "specular: colour components"},
        {"emission 0 -1 0\n", "x.test:2", "emission: colour components"},
        {"shininess -1\n", "x.test:2", "shininess: exponent must be >= 0"},
        {"roughness -0.1\n", "x.test:2", "roughness: alpha must be >= 0"},
        {"brdf lambert\n", "x.test:2", "brdf: expected phong or ggx, got 'lambert'"},
        {"attenuation 0 0 0\n", "x.test:2", "attenuation: coefficients must be >= 0 and not"},
        {"attenuation 1 -1 0\n", "x.test:2", "attenuation: coefficients must be >= 0"},
        {"point 0 0 0 1 -1 1\n", "x.test:2", "point: colour components must be >= 0"},
        {"directional 0 0 0 1 1 1\n", "x.test:2", "directional: direction must be non-zero"},
        {"quadLight 0 0 0 1 0 0 2 0 0 1 1 1\n", "x.test:2", "quadLight: edges must be non-zero"},
        {"quadLight 0 0 0 0 0 0 0 1 0 1 1 1\n", "x.test:2", "quadLight: edges must be non-zero"},
        {"quadLight 0 0 0 1 0 0 0 1 0 1 1 -1\n", "x.test:2", "quadLight: colour components"},
        {"camera 0 0 5 0 0 0 0 1 0 180\n", "x.test:2", "camera: fovy must be in (0, 180)"},
        {"camera 0 0 5 0 0 0 0 1 0 0\n", "x.test:2", "camera: fovy must be in (0, 180)"},
        {"camera 1 1 1 1 1 1 0 1 0 45\n", "x.test:2", "camera: eye and look-at point coincide"},
        {"camera 0 0 5 0 0 0 0 0 -2 45\n", "x.test:2", "camera: up vector is zero or parallel"},
        {"camera 0 0 5 0 0 0 0 0 0 45\n", "x.test:2", "camera: up vector is zero or parallel"},
        {"integrator whitted\n", "x.test:2",
         "integrator: expected one of raytracer, analyticdirect, direct, pathtracer; got "
         "'whitted'"},
        {"nexteventestimation yes\n", "x.test:2", "nexteventestimation: expected one of off, on"},
        {"importancesampling uniform\n", "x.test:2", "importancesampling: expected one of"},
        {"russianroulette maybe\n", "x.test:2", "russianroulette: expected on|off"},
        {"lightstratify 2\n", "x.test:2", "lightstratify: expected on|off"},
        {"spp 0\n", "x.test:2", "spp: expected an integer in [1, "},
        {"spp 1.5\n", "x.test:2", "spp: expected an integer"},
        {"maxdepth -2\n", "x.test:2", "maxdepth: expected an integer in [-1, "},
        {"lightsamples x\n", "x.test:2", "lightsamples: expected an integer"},
        {"gamma 0\n", "x.test:2", "gamma: expected a finite number"},
        {"spp\n", "x.test:2", "spp: expected 1 argument, got 0"},
    };
    for (const BadInput& c : cases) {
        SCOPED_TRACE(c.body);
        const auto errors = errors_of(kCamera + c.body);
        ASSERT_FALSE(errors.empty());
        EXPECT_EQ(errors[0].location, c.location);
        EXPECT_NE(errors[0].message.find(c.message), std::string::npos) << errors[0].message;
    }
}

TEST(Cse168Format, CollectsAllErrorsInOnePass) {
    const auto errors = errors_of(
        "camera 0 0 5 0 0 0 0 1 0 45\nvertex 0 0\nsphere 0 0 0 0\nbogus\n"
        "vertex 1 2 x\nvertex 0 0 0\ntri 0 1 2\ntri 0 1 3\n");
    ASSERT_EQ(errors.size(), 5u);
    EXPECT_EQ(errors[0].to_string(), "x.test:2: vertex: expected 3 numbers, got 2");
    EXPECT_EQ(errors[1].location, "x.test:3");
    EXPECT_EQ(errors[2].location, "x.test:4");
    EXPECT_EQ(errors[3].to_string(), "x.test:5: vertex: 'x' is not a number");
    // The bad vertices still count, so only the truly out-of-range index is reported.
    EXPECT_EQ(errors[4].to_string(), "x.test:8: tri: index 3 out of range (3 vertices declared)");
}

TEST(Cse168Format, ThrownMessageListsEveryDiagnostic) {
    try {
        parse_cse168("sphre 0 0 0 1\ndiffuse 0 0\n", "s.test");
        FAIL() << "no InputError";
    } catch (const InputError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("s.test:1: unknown command 'sphre'"), std::string::npos) << what;
        EXPECT_NE(what.find("s.test:2: diffuse: expected 3 numbers, got 2"), std::string::npos);
        EXPECT_NE(what.find("s.test: no camera command"), std::string::npos);
    }
}

TEST(Cse168Format, DiagnosticsAreCapped) {
    std::string text = kCamera;
    for (int i = 0; i < 200; ++i) text += "sphere 0 0 0 0\n";
    const auto errors = errors_of(text);
    ASSERT_EQ(errors.size(), 51u);
    EXPECT_EQ(errors[49].location, "x.test:51");
    EXPECT_NE(errors.back().message.find("too many errors"), std::string::npos);
}

TEST(Cse168Format, ReadFileErrors) {
    const std::filesystem::path missing = test::output_dir() / "no-such-scene.test";
    try {
        read_cse168_file(missing);
        FAIL() << "no InputError";
    } catch (const InputError& e) {
        ASSERT_EQ(e.diagnostics().size(), 1u);
        EXPECT_EQ(e.diagnostics()[0].location, missing.string());
        EXPECT_EQ(e.diagnostics()[0].message, "cannot read file");
    }
    EXPECT_THROW(read_cse168_file(test::output_dir()), InputError);  // a folder
}

TEST(Cse168Format, ReadFileUsesPathInLocations) {
    const std::filesystem::path path = test::output_dir() / "cse168_read_test.test";
    {
        std::ofstream out(path, std::ios::binary);
        out << kCamera << "vertex 0 0 0\ntri 0 0 0\n";
    }
    const auto r = read_cse168_file(path);
    EXPECT_EQ(r.scene.location.file, path.string());
    EXPECT_EQ(r.scene.meshes.at(0).location.file, path.string());
    EXPECT_EQ(r.settings.at(0).location, path.string() + ": course default");
    {
        std::ofstream out(path, std::ios::binary);
        out << kCamera << "tri 0 0 0\n";
    }
    try {
        read_cse168_file(path);
        FAIL() << "no InputError";
    } catch (const InputError& e) {
        EXPECT_EQ(e.diagnostics().at(0).location, path.string() + ":2");
    }
}

// ---- the course's own scenes -----------------------------------------------------------------

/// Counts of first tokens in a file, by a reader independent of the one under test.
std::map<std::string, size_t> count_commands(const std::filesystem::path& path) {
    std::ifstream in(path);
    std::map<std::string, size_t> counts;
    std::string line;
    while (std::getline(in, line)) {
        const size_t begin = line.find_first_not_of(" \t\r");
        if (begin == std::string::npos || line[begin] == '#') continue;
        const size_t end = line.find_first_of(" \t\r", begin);
        ++counts[line.substr(begin, end == std::string::npos ? end : end - begin)];
    }
    return counts;
}

std::vector<std::filesystem::path> course_files() {
    std::vector<std::filesystem::path> files;
    for (const auto& dir : {test::cse168_dir() / "scenes", test::cse168_dir() / "references/hw2"})
        for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
            if (e.path().extension() == ".test") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    return files;
}

size_t triangle_count(const SceneDesc& s) {
    size_t n = 0;
    for (const auto& m : s.meshes) n += m.triangles.size();
    return n;
}

TEST(Cse168Format, EveryCourseSceneParses) {
    const auto files = course_files();
    ASSERT_GE(files.size(), 32u);
    for (const auto& path : files) {
        SCOPED_TRACE(path.string());
        Cse168Scene r;
        try {
            r = read_cse168_file(path);
        } catch (const InputError& e) {
            ADD_FAILURE() << e.what();
            continue;
        }
        auto counts = count_commands(path);
        EXPECT_EQ(triangle_count(r.scene), counts["tri"] + counts["trinormal"]);
        EXPECT_EQ(r.scene.spheres.size(), counts["sphere"]);
        EXPECT_EQ(r.scene.quad_lights.size(), counts["quadLight"]);
        EXPECT_EQ(r.scene.point_lights.size(), counts["point"]);
        EXPECT_EQ(r.scene.directional_lights.size(), counts["directional"]);
        EXPECT_EQ(r.settings.size(), 10 + counts["integrator"] + counts["spp"] +
                                         counts["maxdepth"] + counts["nexteventestimation"] +
                                         counts["russianroulette"] + counts["importancesampling"] +
                                         counts["lightsamples"] + counts["lightstratify"] +
                                         counts["gamma"]);
        for (const auto& m : r.scene.meshes) {
            EXPECT_EQ(m.triangle_materials.size(), m.triangles.size());
            for (uint32_t i : m.triangle_materials) EXPECT_LT(i, r.scene.materials.size());
            for (const Vec3f& p : m.positions) EXPECT_TRUE(is_finite(p));
        }
        RenderSettings s;
        EXPECT_NO_THROW(apply_settings(s, r.settings));
    }
}

TEST(Cse168Format, CornellMisCounts) {
    const auto r = read_cse168_file(test::cse168_dir() / "scenes/hw4/cornellMIS.test");
    const SceneDesc& s = r.scene;
    EXPECT_EQ(s.camera.width, 480);
    EXPECT_EQ(s.camera.height, 480);
    EXPECT_EQ(s.output, "cornellMIS.png");
    ASSERT_EQ(s.quad_lights.size(), 1u);
    EXPECT_EQ(s.quad_lights[0].radiance, (Rgb{30, 26, 21}));
    ASSERT_EQ(s.spheres.size(), 1u);
    expect_near(s.spheres[0].world_from_object.apply_point({0, 0, 1}), {0, 0.5f, 0.5f});
    ASSERT_EQ(s.meshes.size(), 1u);
    EXPECT_EQ(s.meshes[0].triangles.size(), 10u);
    EXPECT_EQ(s.meshes[0].positions.size(), 20u);  // 5 walls x 4 corners
    // red, green, white (back, top and bottom share it), and the sphere's.
    EXPECT_EQ(s.materials.size(), 4u);
    const MaterialDesc& sphere = s.materials.at(s.spheres[0].material);
    EXPECT_EQ(sphere.specular, (Rgb{0.8f, 0.8f, 0.8f}));
    EXPECT_FLOAT_EQ(sphere.shininess, 1000);
    RenderSettings settings;
    apply_settings(settings, r.settings);
    EXPECT_EQ(settings.integrator, IntegratorKind::PathTracer);
    EXPECT_EQ(settings.spp, 64);
    EXPECT_EQ(settings.max_depth, -1);
    EXPECT_EQ(settings.nee, NeeMode::Mis);
    EXPECT_EQ(settings.importance_sampling, DirectionSampling::Brdf);
    EXPECT_TRUE(settings.russian_roulette);
    EXPECT_FLOAT_EQ(settings.gamma, 1);  // course default
}

TEST(Cse168Format, Dragons) {
    // hw2-hw4: 100000 dragon triangles and a two-triangle floor; hw1 scene7: the dragon alone.
    for (const char* name : {"scenes/hw2/dragon.test", "scenes/hw3/dragon.test",
                             "scenes/hw4/dragon.test", "references/hw2/dragon-fake.test"}) {
        SCOPED_TRACE(name);
        const auto r = read_cse168_file(test::cse168_dir() / name);
        ASSERT_EQ(r.scene.meshes.size(), 1u);
        EXPECT_EQ(r.scene.meshes[0].triangles.size(), 100002u);
        EXPECT_EQ(r.scene.quad_lights.size(), 2u);
        EXPECT_EQ(r.scene.materials.size(), 2u);  // dragon and floor
    }
    const auto r = read_cse168_file(test::cse168_dir() / "scenes/hw1/scene7.test");
    ASSERT_EQ(r.scene.meshes.size(), 1u);
    EXPECT_EQ(r.scene.meshes[0].triangles.size(), 100000u);
    EXPECT_EQ(r.scene.meshes[0].positions.size(), 50000u);  // vertex 0 is never used
}

}  // namespace
}  // namespace mist
