// mist's JSON scene format (api/scene_json.h): what valid documents read to, every class of
// invalid document with its JSON pointer and message, text-level errors (syntax, nesting), and
// the writer's round trip on synthetic scenes.
#include "api/scene_json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "api/cse168_format.h"
#include "api/diagnostics.h"
#include "api/obj_mesh.h"
#include "api/settings.h"
#include "renderer/render_settings.h"
#include "renderer/scene/scene.h"
#include "tests/api/scene_json_compare.h"
#include "tests/support/test_paths.h"

namespace mist {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

fs::path obj_dir() {
    return test::source_dir() / "tests" / "data" / "obj";
}

SceneJsonOptions options() {
    SceneJsonOptions o;
    o.base_dir = obj_dir();
    o.source = "test.json";
    return o;
}

json camera_json() {
    return {{"eye", {0, 0, 5}}, {"look_at", {0, 0, 0}}, {"up", {0, 1, 0}},
            {"fovy", 45},       {"width", 64},          {"height", 48}};
}

json minimal_doc() {
    return {{"version", 1}, {"camera", camera_json()}};
}

/// A document that uses every object and light type; the invalid cases below each break one thing.
json full_doc() {
    json doc = minimal_doc();
    doc["output"] = "full.png";
    doc["materials"] = {
        {"glass", {{"type", "ggx"}, {"ks", {0.04, 0.04, 0.04}}, {"roughness", 0.1}}},
        {"white", {{"type", "diffuse"}, {"kd", {0.8, 0.8, 0.8}}}},
        {"shiny",
         {{"type", "phong"}, {"kd", {0.1, 0.2, 0.3}}, {"ks", {0.5, 0.5, 0.5}}, {"shininess", 50}}},
    };
    doc["objects"] = json::array({
        {{"type", "sphere"}, {"center", {0, 0, 0}}, {"radius", 1}, {"material", "glass"}},
        {{"type", "mesh"},
         {"vertices", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}},
         {"triangles", {{0, 1, 2}}},
         {"material", "white"}},
        {{"type", "quad"},
         {"corner", {-1, -1, -1}},
         {"edge_ab", {2, 0, 0}},
         {"edge_ac", {0, 0, 2}},
         {"material", "shiny"}},
        {{"type", "obj"}, {"file", "quad.obj"}, {"material", "white"}},
    });
    doc["lights"] = json::array({
        {{"type", "quad"},
         {"corner", {-0.5, 2, -0.5}},
         {"edge_ab", {1, 0, 0}},
         {"edge_ac", {0, 0, 1}},
         {"radiance", {5, 5, 5}}},
        {{"type", "point"},
         {"position", {0, 3, 0}},
         {"intensity", {1, 1, 1}},
         {"attenuation", {0, 0, 1}}},
        {{"type", "directional"}, {"direction", {0, 1, 0}}, {"radiance", {0.5, 0.5, 0.5}}},
    });
    doc["settings"] = {{"spp", 4}, {"nee", "mis"}};
    return doc;
}

/// Documents are built in C++ for brevity but read as the text parser types them (a literal 0
/// is number_unsigned after json::parse, number_integer when built from an int).
json as_parsed(const json& doc) {
    return json::parse(doc.dump());
}

JsonScene parse(const json& doc) {
    return parse_scene_json(as_parsed(doc), options());
}

std::string describe(const std::vector<Diagnostic>& errors) {
    std::string s;
    for (const Diagnostic& d : errors) s += "  " + d.to_string() + "\n";
    return s.empty() ? "  (none)\n" : s;
}

/// The diagnostics of a document that must fail.
std::vector<Diagnostic> errors_of(const json& doc) {
    try {
        parse(doc);
    } catch (const InputError& e) {
        return e.diagnostics();
    }
    ADD_FAILURE() << "no InputError for:\n" << doc.dump(1);
    return {};
}

std::vector<Diagnostic> text_errors_of(const std::string& text) {
    try {
        parse_scene_json_text(text, options());
    } catch (const InputError& e) {
        return e.diagnostics();
    }
    ADD_FAILURE() << "no InputError for text of " << text.size() << " bytes";
    return {};
}

bool has_error(const std::vector<Diagnostic>& errors, const std::string& pointer,
               const std::string& substring) {
    for (const Diagnostic& d : errors)
        if (d.location == pointer && d.message.find(substring) != std::string::npos) return true;
    return false;
}

#define EXPECT_HAS_ERROR(errors, pointer, substring)                           \
    EXPECT_TRUE(has_error(errors, pointer, substring))                         \
        << "expected " << (pointer) << ": ..." << (substring) << "...\ngot:\n" \
        << describe(errors)

uint32_t material_id(const SceneDesc& scene, const std::string& name) {
    for (size_t i = 0; i < scene.materials.size(); ++i)
        if (scene.materials[i].name == name) return uint32_t(i);
    ADD_FAILURE() << "no material named " << name;
    return 0xffffffffu;
}

void expect_near(Vec3f a, Vec3f b, float tol = 1e-6f) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}

json sphere_with_transform(json transform) {
    json doc = minimal_doc();
    doc["materials"] = {{"m", {{"type", "diffuse"}}}};
    doc["objects"] = json::array({{{"type", "sphere"},
                                   {"center", {0, 0, 0}},
                                   {"radius", 1},
                                   {"material", "m"},
                                   {"transform", std::move(transform)}}});
    return doc;
}

Mat4 sphere_transform(json transform) {
    const JsonScene s = parse(sphere_with_transform(std::move(transform)));
    EXPECT_EQ(s.scene.spheres.size(), 1u);
    return s.scene.spheres.empty() ? Mat4{} : s.scene.spheres[0].world_from_object;
}

// ---- valid documents ----

TEST(SceneJson, MinimalDocument) {
    json doc = minimal_doc();
    doc["camera"].erase("up");
    doc["camera"]["eye"] = {1, 2, 3};
    doc["camera"]["look_at"] = {4, 5, 6.5};
    doc["camera"]["fovy"] = 30.5;
    const JsonScene s = parse(doc);
    const CameraDesc& c = s.scene.camera;
    EXPECT_EQ(c.eye, (Vec3f{1, 2, 3}));
    EXPECT_EQ(c.look_at, (Vec3f{4, 5, 6.5f}));
    EXPECT_EQ(c.up, (Vec3f{0, 1, 0}));  // default
    EXPECT_EQ(c.fovy_degrees, 30.5f);
    EXPECT_EQ(c.width, 64);
    EXPECT_EQ(c.height, 48);
    EXPECT_TRUE(s.scene.materials.empty());
    EXPECT_TRUE(s.scene.meshes.empty());
    EXPECT_TRUE(s.scene.spheres.empty());
    EXPECT_TRUE(s.scene.quad_lights.empty());
    EXPECT_TRUE(s.scene.point_lights.empty());
    EXPECT_TRUE(s.scene.directional_lights.empty());
    EXPECT_TRUE(s.scene.output.empty());
    EXPECT_TRUE(s.settings.empty());
    EXPECT_EQ(s.scene.location.file, "test.json");
}

TEST(SceneJson, TextAndSchemaKey) {
    const JsonScene s = parse_scene_json_text(
        R"({"$schema": "https://mist.invalid/schema/scene.schema.json", "version": 1, "output": "x.exr",
            "camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0], "fovy": 45, "width": 8, "height": 6}})",
        options());
    EXPECT_EQ(s.scene.output, "x.exr");
    EXPECT_EQ(s.scene.camera.width, 8);
    EXPECT_EQ(s.scene.camera.height, 6);
}

TEST(SceneJson, FullDocumentParses) {
    const JsonScene s = parse(full_doc());
    EXPECT_EQ(s.scene.output, "full.png");
    EXPECT_EQ(s.scene.materials.size(), 3u);
    EXPECT_EQ(s.scene.spheres.size(), 1u);
    EXPECT_EQ(s.scene.meshes.size(), 3u);  // mesh, quad, obj
    EXPECT_EQ(s.scene.quad_lights.size(), 1u);
    EXPECT_EQ(s.scene.point_lights.size(), 1u);
    EXPECT_EQ(s.scene.directional_lights.size(), 1u);
    EXPECT_EQ(s.settings.size(), 2u);
    EXPECT_NO_THROW(build_scene(s.scene));
}

TEST(SceneJson, MaterialsByNameWithDefaults) {
    json doc = minimal_doc();
    doc["materials"] = {
        {"bare", {{"type", "diffuse"}}},
        {"matte",
         {{"type", "diffuse"},
          {"kd", {0.25, 0.5, 0.75}},
          {"emission", {1, 2, 3}},
          {"ambient", {0.1, 0.1, 0.1}}}},
        {"plastic",
         {{"type", "phong"},
          {"kd", {0.5, 0.5, 0.5}},
          {"ks", {0.25, 0.25, 0.25}},
          {"shininess", 40}}},
        {"metal", {{"type", "ggx"}, {"ks", {0.9, 0.6, 0.3}}, {"roughness", 0.125}}},
        {"phong_default", {{"type", "phong"}}},
        {"ggx_default", {{"type", "ggx"}}},
    };
    const JsonScene s = parse(doc);
    ASSERT_EQ(s.scene.materials.size(), 6u);
    for (const MaterialDesc& m : s.scene.materials) {
        SCOPED_TRACE(m.name);
        if (m.name != "matte") {
            EXPECT_EQ(m.ambient,
                      (Rgb{0, 0, 0}));  // JSON's ambient default is 0, not the course's 0.2
            EXPECT_EQ(m.emission, (Rgb{0, 0, 0}));
        }
    }
    const MaterialDesc& bare = s.scene.materials[material_id(s.scene, "bare")];
    EXPECT_EQ(bare.brdf, BrdfKind::Phong);
    EXPECT_EQ(bare.diffuse, (Rgb{0, 0, 0}));
    EXPECT_EQ(bare.specular, (Rgb{0, 0, 0}));
    EXPECT_EQ(bare.shininess, 1.0f);
    EXPECT_EQ(bare.roughness, 1.0f);

    const MaterialDesc& matte = s.scene.materials[material_id(s.scene, "matte")];
    EXPECT_EQ(matte.brdf, BrdfKind::Phong);
    EXPECT_EQ(matte.diffuse, (Rgb{0.25f, 0.5f, 0.75f}));
    EXPECT_EQ(matte.specular, (Rgb{0, 0, 0}));  // diffuse = Phong with ks 0
    EXPECT_EQ(matte.emission, (Rgb{1, 2, 3}));
    EXPECT_EQ(matte.ambient, (Rgb{0.1f, 0.1f, 0.1f}));

    const MaterialDesc& plastic = s.scene.materials[material_id(s.scene, "plastic")];
    EXPECT_EQ(plastic.brdf, BrdfKind::Phong);
    EXPECT_EQ(plastic.specular, (Rgb{0.25f, 0.25f, 0.25f}));
    EXPECT_EQ(plastic.shininess, 40.0f);

    const MaterialDesc& metal = s.scene.materials[material_id(s.scene, "metal")];
    EXPECT_EQ(metal.brdf, BrdfKind::Ggx);
    EXPECT_EQ(metal.specular, (Rgb{0.9f, 0.6f, 0.3f}));
    EXPECT_EQ(metal.roughness, 0.125f);
    EXPECT_EQ(metal.diffuse, (Rgb{0, 0, 0}));

    const MaterialDesc& pd = s.scene.materials[material_id(s.scene, "phong_default")];
    EXPECT_EQ(pd.shininess, 1.0f);
    EXPECT_EQ(pd.specular, (Rgb{0, 0, 0}));
    const MaterialDesc& gd = s.scene.materials[material_id(s.scene, "ggx_default")];
    EXPECT_EQ(gd.brdf, BrdfKind::Ggx);
    EXPECT_EQ(gd.roughness, 1.0f);
}

TEST(SceneJson, SphereRefersToMaterialByName) {
    json doc = minimal_doc();
    doc["materials"] = {{"a", {{"type", "diffuse"}}},
                        {"b", {{"type", "diffuse"}, {"kd", {1, 0, 0}}}},
                        {"c", {{"type", "diffuse"}}}};
    doc["objects"] = json::array(
        {{{"type", "sphere"}, {"center", {1, 2, 3}}, {"radius", 0.5}, {"material", "b"}}});
    const JsonScene s = parse(doc);
    ASSERT_EQ(s.scene.spheres.size(), 1u);
    const SphereDesc& sp = s.scene.spheres[0];
    EXPECT_EQ(sp.center, (Vec3f{1, 2, 3}));
    EXPECT_EQ(sp.radius, 0.5f);
    EXPECT_EQ(sp.material, material_id(s.scene, "b"));
    EXPECT_EQ(s.scene.materials.at(sp.material).diffuse, (Rgb{1, 0, 0}));
    const Mat4 id;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) EXPECT_EQ(sp.world_from_object.m[r][c], id.m[r][c]);
}

TEST(SceneJson, TransformStepsApplyInTheOrderListed) {
    // Scale first, then translate: (1,0,0) -> (2,0,0) -> (3,0,0).
    const Mat4 st =
        sphere_transform(json::array({{{"scale", {2, 2, 2}}}, {{"translate", {1, 0, 0}}}}));
    EXPECT_EQ(st.apply_point({1, 0, 0}), (Vec3f{3, 0, 0}));
    // Translate first, then scale: (1,0,0) -> (2,0,0) -> (4,0,0).
    const Mat4 ts =
        sphere_transform(json::array({{{"translate", {1, 0, 0}}}, {{"scale", {2, 2, 2}}}}));
    EXPECT_EQ(ts.apply_point({1, 0, 0}), (Vec3f{4, 0, 0}));
    // Rotate 90 degrees about +z (right-handed): +x -> +y; then translate.
    const Mat4 rt = sphere_transform(json::array(
        {{{"rotate", {{"axis", {0, 0, 1}}, {"degrees", 90}}}}, {{"translate", {0, 0, 5}}}}));
    expect_near(rt.apply_point({1, 0, 0}), {0, 1, 5});
    // The rotation axis need not be unit length.
    const Mat4 r2 =
        sphere_transform(json::array({{{"rotate", {{"axis", {0, 0, 10}}, {"degrees", 90}}}}}));
    expect_near(r2.apply_point({1, 0, 0}), {0, 1, 0});
    // An empty list is the identity.
    EXPECT_EQ(sphere_transform(json::array()).apply_point({1, 2, 3}), (Vec3f{1, 2, 3}));
}

TEST(SceneJson, MatrixStepIsRowMajor) {
    const json rows = {{1, 0, 0, 5}, {0, 2, 0, 6}, {0, 0, 3, 7}, {0, 0, 0, 1}};
    const Mat4 m = sphere_transform(json::array({{{"matrix", rows}}}));
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) EXPECT_EQ(m.m[r][c], rows[r][c].get<float>()) << r << "," << c;
    EXPECT_EQ(m.apply_point({1, 1, 1}), (Vec3f{6, 8, 10}));
    // Composed with the other steps in order: matrix first, then translate.
    const Mat4 mt =
        sphere_transform(json::array({{{"matrix", rows}}, {{"translate", {-6, 0, 0}}}}));
    EXPECT_EQ(mt.apply_point({1, 1, 1}), (Vec3f{0, 8, 10}));
    // Translate first, then the matrix.
    const Mat4 tm = sphere_transform(json::array({{{"translate", {1, 0, 0}}}, {{"matrix", rows}}}));
    EXPECT_EQ(tm.apply_point({0, 0, 0}), (Vec3f{6, 6, 7}));
}

TEST(SceneJson, InlineMeshWithNormalsAndTransform) {
    json doc = minimal_doc();
    doc["materials"] = {{"m", {{"type", "diffuse"}}}};
    const float s = 1.0f / std::sqrt(2.0f);
    doc["objects"] =
        json::array({{{"type", "mesh"},
                      {"vertices", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}},
                      {"normals", {{0, 0, 1}, {0, 0, 2}, {s, s, 0}, {0, 1, 0}}},
                      {"triangles", {{0, 1, 2}, {1, 3, 2}}},
                      {"material", "m"},
                      {"transform", {{{"scale", {2, 1, 1}}}, {{"translate", {0, 0, 1}}}}}}});
    const JsonScene sc = parse(doc);
    ASSERT_EQ(sc.scene.meshes.size(), 1u);
    const MeshDesc& m = sc.scene.meshes[0];
    ASSERT_EQ(m.positions.size(), 4u);
    EXPECT_EQ(m.positions[0], (Vec3f{0, 0, 1}));
    EXPECT_EQ(m.positions[1], (Vec3f{2, 0, 1}));
    EXPECT_EQ(m.positions[2], (Vec3f{0, 1, 1}));
    EXPECT_EQ(m.positions[3], (Vec3f{2, 1, 1}));
    ASSERT_EQ(m.normals.size(), 4u);
    expect_near(m.normals[0], {0, 0, 1});
    expect_near(m.normals[1], {0, 0, 1});  // normalised
    // Normals transform by the inverse transpose: scale x by 2 -> n.x / 2, then normalise.
    expect_near(m.normals[2], normalize(Vec3f{0.5f, 1, 0}));
    expect_near(m.normals[3], {0, 1, 0});
    ASSERT_EQ(m.triangles.size(), 2u);
    EXPECT_EQ(m.triangles[0], (std::array<uint32_t, 3>{0, 1, 2}));
    EXPECT_EQ(m.triangles[1], (std::array<uint32_t, 3>{1, 3, 2}));
    EXPECT_EQ(m.triangle_materials, (std::vector<uint32_t>{0, 0}));
    EXPECT_EQ(m.location.file, "/objects/0");
}

TEST(SceneJson, MeshWithMaterialPalette) {
    json doc = minimal_doc();
    doc["materials"] = {{"red", {{"type", "diffuse"}, {"kd", {1, 0, 0}}}},
                        {"green", {{"type", "diffuse"}, {"kd", {0, 1, 0}}}},
                        {"blue", {{"type", "diffuse"}, {"kd", {0, 0, 1}}}}};
    doc["objects"] = json::array({{{"type", "mesh"},
                                   {"vertices", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}},
                                   {"triangles", {{0, 1, 2}, {1, 3, 2}, {0, 3, 2}}},
                                   {"materials", {"green", "red"}},
                                   {"triangle_materials", {1, 0, 1}}}});
    const JsonScene s = parse(doc);
    ASSERT_EQ(s.scene.meshes.size(), 1u);
    const uint32_t red = material_id(s.scene, "red"), green = material_id(s.scene, "green");
    EXPECT_EQ(s.scene.meshes[0].triangle_materials, (std::vector<uint32_t>{red, green, red}));
    EXPECT_TRUE(s.scene.meshes[0].normals.empty());
}

TEST(SceneJson, QuadObjectIsTwoTriangles) {
    json doc = minimal_doc();
    doc["materials"] = {{"m", {{"type", "diffuse"}}}};
    doc["objects"] = json::array({{{"type", "quad"},
                                   {"corner", {1, 2, 3}},
                                   {"edge_ab", {2, 0, 0}},
                                   {"edge_ac", {0, 0, 4}},
                                   {"material", "m"},
                                   {"transform", {{{"translate", {0, 1, 0}}}}}}});
    const JsonScene s = parse(doc);
    ASSERT_EQ(s.scene.meshes.size(), 1u);
    const MeshDesc& m = s.scene.meshes[0];
    ASSERT_EQ(m.positions.size(), 4u);
    EXPECT_EQ(m.positions[0], (Vec3f{1, 3, 3}));  // a
    EXPECT_EQ(m.positions[1], (Vec3f{3, 3, 3}));  // a + ab
    EXPECT_EQ(m.positions[2], (Vec3f{3, 3, 7}));  // a + ab + ac
    EXPECT_EQ(m.positions[3], (Vec3f{1, 3, 7}));  // a + ac
    ASSERT_EQ(m.triangles.size(), 2u);
    EXPECT_EQ(m.triangle_materials, (std::vector<uint32_t>{0, 0}));
    // Both triangles wind the same way, towards ab x ac.
    const Vec3f n_quad = cross(Vec3f{2, 0, 0}, Vec3f{0, 0, 4});
    for (const auto& t : m.triangles) {
        const Vec3f n =
            cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]);
        EXPECT_GT(dot(n, n_quad), 0);
    }
}

TEST(SceneJson, ObjObjectWithFallbackMaterial) {
    json doc = minimal_doc();
    doc["materials"] = {{"m", {{"type", "diffuse"}, {"kd", {0.5, 0.5, 0.5}}}}};
    doc["objects"] = json::array({{{"type", "obj"},
                                   {"file", "quad.obj"},
                                   {"material", "m"},
                                   {"transform", {{{"translate", {0, 0, -2}}}}}}});
    const JsonScene s = parse(doc);
    ASSERT_EQ(s.scene.meshes.size(), 1u);
    const MeshDesc& m = s.scene.meshes[0];
    EXPECT_EQ(m.positions.size(), 4u);
    EXPECT_EQ(m.triangles.size(), 2u);
    for (Vec3f p : m.positions) EXPECT_EQ(p.z, -2.0f);
    EXPECT_EQ(m.triangle_materials, (std::vector<uint32_t>{0, 0}));
}

TEST(SceneJson, EachLightType) {
    json doc = minimal_doc();
    doc["lights"] = json::array({
        {{"type", "quad"},
         {"corner", {1, 2, 3}},
         {"edge_ab", {1, 0, 0}},
         {"edge_ac", {0, 0, 1}},
         {"radiance", {4, 5, 6}}},
        {{"type", "point"}, {"position", {0, 3, 0}}, {"intensity", {1, 2, 3}}},
        {{"type", "point"},
         {"position", {1, 1, 1}},
         {"intensity", {7, 7, 7}},
         {"attenuation", {0, 0.5, 2}}},
        {{"type", "directional"}, {"direction", {0, 2, 0}}, {"radiance", {0.5, 0.25, 0.125}}},
    });
    const JsonScene s = parse(doc);
    ASSERT_EQ(s.scene.quad_lights.size(), 1u);
    const QuadLightDesc& q = s.scene.quad_lights[0];
    EXPECT_EQ(q.corner, (Vec3f{1, 2, 3}));
    EXPECT_EQ(q.edge_ab, (Vec3f{1, 0, 0}));
    EXPECT_EQ(q.edge_ac, (Vec3f{0, 0, 1}));
    EXPECT_EQ(q.radiance, (Rgb{4, 5, 6}));
    EXPECT_EQ(q.location.file, "/lights/0");
    ASSERT_EQ(s.scene.point_lights.size(), 2u);
    EXPECT_EQ(s.scene.point_lights[0].position, (Vec3f{0, 3, 0}));
    EXPECT_EQ(s.scene.point_lights[0].intensity, (Rgb{1, 2, 3}));
    EXPECT_EQ(s.scene.point_lights[0].attenuation, (Vec3f{1, 0, 0}));  // default: constant
    EXPECT_EQ(s.scene.point_lights[1].attenuation, (Vec3f{0, 0.5f, 2}));
    ASSERT_EQ(s.scene.directional_lights.size(), 1u);
    EXPECT_EQ(s.scene.directional_lights[0].direction, (Vec3f{0, 2, 0}));
    EXPECT_EQ(s.scene.directional_lights[0].radiance, (Rgb{0.5f, 0.25f, 0.125f}));
}

TEST(SceneJson, SettingsObjectBecomesAssignments) {
    json doc = minimal_doc();
    doc["settings"] = {{"integrator", "direct"},    {"spp", 64},
                       {"max_depth", -1},           {"nee", "on"},
                       {"russian_roulette", false}, {"gamma", 1.8},
                       {"seed", 12345678901LL},     {"light_stratify", true}};
    const JsonScene s = parse(doc);
    ASSERT_EQ(s.settings.size(), 8u);
    for (const SettingAssignment& a : s.settings) EXPECT_EQ(a.location, "/settings/" + a.key);
    RenderSettings rs;
    ASSERT_NO_THROW(apply_settings(rs, s.settings));
    EXPECT_EQ(rs.integrator, IntegratorKind::Direct);
    EXPECT_EQ(rs.spp, 64);
    EXPECT_EQ(rs.max_depth, -1);
    EXPECT_EQ(rs.nee, NeeMode::On);
    EXPECT_FALSE(rs.russian_roulette);
    EXPECT_TRUE(rs.light_stratify);
    EXPECT_EQ(rs.gamma, 1.8f);
    EXPECT_EQ(rs.seed, 12345678901ull);
}

// ---- invalid documents ----

struct InvalidCase {
    const char* name;
    std::function<void(json&)> edit;
    std::string pointer;
    std::string message;
};

void rename_key(json& obj, const std::string& from, const std::string& to) {
    obj[to] = obj[from];
    obj.erase(from);
}

json& sphere(json& d) {
    return d["objects"][0];
}
json& mesh(json& d) {
    return d["objects"][1];
}
json& quad(json& d) {
    return d["objects"][2];
}
json& obj(json& d) {
    return d["objects"][3];
}

const std::vector<InvalidCase>& invalid_cases() {
    static const std::vector<InvalidCase> cases = {
        // document level
        {"root not an object", [](json& d) { d = json::array(); }, "/", "must be an object"},
        {"missing version", [](json& d) { d.erase("version"); }, "/version", "is required"},
        {"unsupported version", [](json& d) { d["version"] = 2; }, "/version",
         "unsupported version 2"},
        {"version as string", [](json& d) { d["version"] = "1"; }, "/version",
         "must be an integer"},
        {"missing camera", [](json& d) { d.erase("camera"); }, "/camera", "is required"},
        {"unknown top-level key", [](json& d) { d["light"] = json::array(); }, "/light",
         "did you mean 'lights'?"},
        {"$schema not a string", [](json& d) { d["$schema"] = 3; }, "/$schema", "must be a string"},
        {"output number for a string", [](json& d) { d["output"] = 5; }, "/output",
         "must be a string, got 5"},
        // camera
        {"camera not an object", [](json& d) { d["camera"] = 1; }, "/camera", "must be an object"},
        {"camera missing fovy", [](json& d) { d["camera"].erase("fovy"); }, "/camera/fovy",
         "is required"},
        {"fovy string for a number", [](json& d) { d["camera"]["fovy"] = "45"; }, "/camera/fovy",
         "must be a number"},
        {"fovy 0", [](json& d) { d["camera"]["fovy"] = 0; }, "/camera/fovy", "must be in (0, 180)"},
        {"fovy 180", [](json& d) { d["camera"]["fovy"] = 180; }, "/camera/fovy",
         "must be in (0, 180)"},
        {"fovy 200", [](json& d) { d["camera"]["fovy"] = 200; }, "/camera/fovy", "must be <= 180"},
        {"fovy non-finite", [](json& d) { d["camera"]["fovy"] = 1e39; }, "/camera/fovy", "finite"},
        {"width 0", [](json& d) { d["camera"]["width"] = 0; }, "/camera/width",
         "must be in [1, 16384]"},
        {"width too large", [](json& d) { d["camera"]["width"] = 16385; }, "/camera/width",
         "must be in [1, 16384]"},
        {"height fractional", [](json& d) { d["camera"]["height"] = 1.5; }, "/camera/height",
         "must be an integer"},
        {"eye two numbers",
         [](json& d) {
             d["camera"]["eye"] = {0, 5};
         },
         "/camera/eye", "must be an array of 3 numbers"},
        {"eye element string", [](json& d) { d["camera"]["eye"][1] = "0"; }, "/camera/eye/1",
         "must be a number"},
        {"look_at equals eye",
         [](json& d) {
             d["camera"]["look_at"] = {0, 0, 5};
         },
         "/camera/look_at", "must differ from eye"},
        {"up parallel to view",
         [](json& d) {
             d["camera"]["up"] = {0, 0, -3};
         },
         "/camera/up", "must not be parallel"},
        {"camera typo", [](json& d) { rename_key(d["camera"], "look_at", "lookat"); },
         "/camera/lookat", "did you mean 'look_at'?"},
        // materials
        {"materials not an object", [](json& d) { d["materials"] = json::array(); }, "/materials",
         "must be an object mapping names"},
        {"negative roughness", [](json& d) { d["materials"]["glass"]["roughness"] = -0.5; },
         "/materials/glass/roughness", "must be >= 0"},
        {"negative shininess", [](json& d) { d["materials"]["shiny"]["shininess"] = -1; },
         "/materials/shiny/shininess", "must be >= 0"},
        {"negative colour",
         [](json& d) {
             d["materials"]["white"]["kd"] = {0.5, -0.1, 0.5};
         },
         "/materials/white/kd/1", "must be >= 0"},
        {"colour not an array", [](json& d) { d["materials"]["white"]["kd"] = 0.5; },
         "/materials/white/kd", "must be an array of 3 numbers"},
        {"material type number", [](json& d) { d["materials"]["white"]["type"] = 3; },
         "/materials/white/type", "must be a string"},
        {"material type unknown", [](json& d) { d["materials"]["glass"]["type"] = "metal"; },
         "/materials/glass/type", "must be one of diffuse, phong, ggx"},
        {"material type missing", [](json& d) { d["materials"]["glass"].erase("type"); },
         "/materials/glass/type", "is required"},
        {"ks on a diffuse material",
         [](json& d) {
             d["materials"]["white"]["ks"] = {1, 1, 1};
         },
         "/materials/white/ks", "unknown key 'ks'"},
        {"material key typo",
         [](json& d) { rename_key(d["materials"]["shiny"], "shininess", "shinyness"); },
         "/materials/shiny/shinyness", "did you mean 'shininess'?"},
        {"material name escaped in pointer",
         [](json& d) {
             d["materials"]["a/b~c"] = {{"type", "ggx"}, {"roughness", -1}};
         },
         "/materials/a~1b~0c/roughness", "must be >= 0"},
        // objects
        {"objects not an array", [](json& d) { d["objects"] = json::object(); }, "/objects",
         "must be an array"},
        {"object not an object", [](json& d) { d["objects"].push_back(3); }, "/objects/4",
         "must be an object"},
        {"object type unknown", [](json& d) { sphere(d)["type"] = "cube"; }, "/objects/0/type",
         "must be one of sphere, mesh, obj, quad"},
        {"object type missing", [](json& d) { sphere(d).erase("type"); }, "/objects/0/type",
         "is required"},
        {"unknown key with did-you-mean", [](json& d) { rename_key(sphere(d), "radius", "radus"); },
         "/objects/0/radus", "did you mean 'radius'?"},
        {"missing radius", [](json& d) { sphere(d).erase("radius"); }, "/objects/0/radius",
         "is required"},
        {"zero radius", [](json& d) { sphere(d)["radius"] = 0; }, "/objects/0/radius",
         "must be > 0"},
        {"negative radius", [](json& d) { sphere(d)["radius"] = -1; }, "/objects/0/radius",
         "must be >= 0"},
        {"radius overflows float", [](json& d) { sphere(d)["radius"] = 1e39; }, "/objects/0/radius",
         "finite"},
        {"centre overflows float", [](json& d) { sphere(d)["center"][2] = -1e39; },
         "/objects/0/center/2", "finite"},
        {"radius string", [](json& d) { sphere(d)["radius"] = "1"; }, "/objects/0/radius",
         "must be a number"},
        {"material number for a string", [](json& d) { sphere(d)["material"] = 7; },
         "/objects/0/material", "must be a string"},
        {"unknown material with did-you-mean", [](json& d) { sphere(d)["material"] = "glas"; },
         "/objects/0/material", "unknown material 'glas'; did you mean 'glass'?"},
        {"unknown material, no suggestion", [](json& d) { sphere(d)["material"] = "zzzzzzzz"; },
         "/objects/0/material", "unknown material 'zzzzzzzz'"},
        {"sphere missing material", [](json& d) { sphere(d).erase("material"); },
         "/objects/0/material", "is required"},
        // transforms
        {"transform not an array",
         [](json& d) {
             sphere(d)["transform"] = {{"scale", {1, 1, 1}}};
         },
         "/objects/0/transform", "must be an array of steps"},
        {"step with two keys",
         [](json& d) {
             sphere(d)["transform"] = {{{"scale", {1, 1, 1}}, {"translate", {0, 0, 0}}}};
         },
         "/objects/0/transform/0", "must be an object with one key"},
        {"zero scale (singular)",
         [](json& d) {
             sphere(d)["transform"] = {{{"translate", {1, 0, 0}}}, {{"scale", {1, 0, 1}}}};
         },
         "/objects/0/transform/1/scale", "non-zero"},
        {"singular matrix",
         [](json& d) {
             sphere(d)["transform"] = {
                 {{"matrix", {{1, 0, 0, 0}, {2, 0, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}}}};
         },
         "/objects/0/transform", "singular"},
        {"matrix not affine",
         [](json& d) {
             sphere(d)["transform"] = {
                 {{"matrix", {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 1, 1}}}}};
         },
         "/objects/0/transform/0/matrix", "last row must be [0, 0, 0, 1]"},
        {"matrix three rows",
         [](json& d) {
             sphere(d)["transform"] = {{{"matrix", {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}}}}};
         },
         "/objects/0/transform/0/matrix", "must be 4 rows of 4 numbers"},
        {"matrix short row",
         [](json& d) {
             sphere(d)["transform"] = {
                 {{"matrix", {{1, 0, 0, 0}, {0, 1, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}}}}};
         },
         "/objects/0/transform/0/matrix/1", "must be an array of 4 numbers"},
        {"matrix element string",
         [](json& d) {
             sphere(d)["transform"] = {
                 {{"matrix", {{1, 0, 0, 0}, {0, 1, 0, "x"}, {0, 0, 1, 0}, {0, 0, 0, 1}}}}};
         },
         "/objects/0/transform/0/matrix/1/3", "must be a number"},
        {"zero rotation axis",
         [](json& d) {
             sphere(d)["transform"] = {{{"rotate", {{"axis", {0, 0, 0}}, {"degrees", 30}}}}};
         },
         "/objects/0/transform/0/rotate/axis", "non-zero"},
        {"rotate missing degrees",
         [](json& d) {
             sphere(d)["transform"] = {{{"rotate", {{"axis", {0, 0, 1}}}}}};
         },
         "/objects/0/transform/0/rotate/degrees", "is required"},
        {"translate not a vector",
         [](json& d) {
             quad(d)["transform"] = {{{"translate", 3}}};
         },
         "/objects/2/transform/0/translate", "must be an array of 3 numbers"},
        // meshes
        {"triangle index out of range", [](json& d) { mesh(d)["triangles"][0][2] = 5; },
         "/objects/1/triangles/0/2", "index 5 out of range (3 vertices)"},
        {"negative triangle index", [](json& d) { mesh(d)["triangles"][0][0] = -1; },
         "/objects/1/triangles/0/0", "out of range"},
        {"triangle with two indices",
         [](json& d) {
             mesh(d)["triangles"][0] = {0, 1};
         },
         "/objects/1/triangles/0", "must be an array of 3 vertex indices"},
        {"empty vertices", [](json& d) { mesh(d)["vertices"] = json::array(); },
         "/objects/1/vertices", "must not be empty"},
        {"empty triangles", [](json& d) { mesh(d)["triangles"] = json::array(); },
         "/objects/1/triangles", "must not be empty"},
        {"missing vertices", [](json& d) { mesh(d).erase("vertices"); }, "/objects/1/vertices",
         "is required"},
        {"vertex with four numbers",
         [](json& d) {
             mesh(d)["vertices"][1] = {1, 0, 0, 1};
         },
         "/objects/1/vertices/1", "must be an array of 3 numbers"},
        {"normal count mismatch",
         [](json& d) {
             mesh(d)["normals"] = {{0, 0, 1}};
         },
         "/objects/1/normals", "one normal per vertex"},
        {"material and materials",
         [](json& d) {
             mesh(d)["materials"] = {"white"};
             mesh(d)["triangle_materials"] = {0};
         },
         "/objects/1/material", "give either material or materials"},
        {"palette index out of range",
         [](json& d) {
             mesh(d).erase("material");
             mesh(d)["materials"] = {"white", "shiny"};
             mesh(d)["triangle_materials"] = {2};
         },
         "/objects/1/triangle_materials/0", "must be an index into materials"},
        {"palette count mismatch",
         [](json& d) {
             mesh(d).erase("material");
             mesh(d)["materials"] = {"white"};
             mesh(d)["triangle_materials"] = {0, 0};
         },
         "/objects/1/triangle_materials", "one index into materials per triangle"},
        {"palette unknown name",
         [](json& d) {
             mesh(d).erase("material");
             mesh(d)["materials"] = {"whit"};
             mesh(d)["triangle_materials"] = {0};
         },
         "/objects/1/materials/0", "unknown material 'whit'; did you mean 'white'?"},
        {"mesh missing material", [](json& d) { mesh(d).erase("material"); }, "/objects/1/material",
         "is required"},
        // quads
        {"quad object parallel edges",
         [](json& d) {
             quad(d)["edge_ac"] = {4, 0, 0};
         },
         "/objects/2/edge_ac", "edges must not be parallel or zero"},
        {"quad object zero edge",
         [](json& d) {
             quad(d)["edge_ab"] = {0, 0, 0};
         },
         "/objects/2/edge_ac", "edges must not be parallel or zero"},
        // OBJ references
        {"obj file not found", [](json& d) { obj(d)["file"] = "bunny.obj"; }, "/objects/3/file",
         "file not found: bunny.obj"},
        {"obj absolute path", [](json& d) { obj(d)["file"] = (obj_dir() / "quad.obj").string(); },
         "/objects/3/file", "must be a relative path"},
        {"obj leaves the folder", [](json& d) { obj(d)["file"] = "../obj/quad.obj"; },
         "/objects/3/file", "must not leave the scene folder"},
        {"obj file number", [](json& d) { obj(d)["file"] = 1; }, "/objects/3/file",
         "must be a string"},
        {"obj missing file", [](json& d) { obj(d).erase("file"); }, "/objects/3/file",
         "is required"},
        {"obj not parseable", [](json& d) { obj(d)["file"] = "garbage.obj"; }, "/objects/3/file",
         "garbage.obj: OBJ file has no faces"},
        {"obj_materials not a bool", [](json& d) { obj(d)["obj_materials"] = "no"; },
         "/objects/3/obj_materials", "must be true or false"},
        // lights
        {"lights not an array", [](json& d) { d["lights"] = json::object(); }, "/lights",
         "must be an array"},
        {"light type unknown", [](json& d) { d["lights"][0]["type"] = "spot"; }, "/lights/0/type",
         "must be one of quad, point, directional"},
        {"quad light parallel edges",
         [](json& d) {
             d["lights"][0]["edge_ac"] = {-2, 0, 0};
         },
         "/lights/0/edge_ac", "edges must not be parallel or zero"},
        {"quad light negative radiance",
         [](json& d) {
             d["lights"][0]["radiance"] = {1, 1, -1};
         },
         "/lights/0/radiance/2", "must be >= 0"},
        {"quad light missing radiance", [](json& d) { d["lights"][0].erase("radiance"); },
         "/lights/0/radiance", "is required"},
        {"attenuation all zero",
         [](json& d) {
             d["lights"][1]["attenuation"] = {0, 0, 0};
         },
         "/lights/1/attenuation", "must not be all zero"},
        {"attenuation negative",
         [](json& d) {
             d["lights"][1]["attenuation"] = {1, -1, 0};
         },
         "/lights/1/attenuation/1", "must be >= 0"},
        {"point light typo", [](json& d) { rename_key(d["lights"][1], "intensity", "intensty"); },
         "/lights/1/intensty", "did you mean 'intensity'?"},
        {"directional zero direction",
         [](json& d) {
             d["lights"][2]["direction"] = {0, 0, 0};
         },
         "/lights/2/direction", "must be non-zero"},
        // settings
        {"settings not an object", [](json& d) { d["settings"] = json::array(); }, "/settings",
         "must be an object"},
        {"settings spp wrong type", [](json& d) { d["settings"]["spp"] = "4"; }, "/settings/spp",
         "must be an integer"},
        {"settings spp fractional", [](json& d) { d["settings"]["spp"] = 1.5; }, "/settings/spp",
         "must be an integer"},
        {"settings spp out of range", [](json& d) { d["settings"]["spp"] = 0; }, "/settings/spp",
         "expected an integer in [1, 16777216]"},
        {"settings nee bad value", [](json& d) { d["settings"]["nee"] = "sometimes"; },
         "/settings/nee", "expected one of off, on, mis; got 'sometimes'"},
        {"settings bool as string", [](json& d) { d["settings"]["russian_roulette"] = "on"; },
         "/settings/russian_roulette", "must be true or false"},
        {"unknown setting did-you-mean", [](json& d) { d["settings"]["sp"] = 4; }, "/settings/sp",
         "unknown setting 'sp'; did you mean 'spp'?"},
    };
    return cases;
}

TEST(SceneJson, InvalidDocumentsAreLocated) {
    ASSERT_NO_THROW(parse(full_doc()));
    for (const InvalidCase& c : invalid_cases()) {
        SCOPED_TRACE(c.name);
        json doc = full_doc();
        c.edit(doc);
        try {
            parse(doc);
            ADD_FAILURE() << "accepted";
        } catch (const InputError& e) {
            EXPECT_HAS_ERROR(e.diagnostics(), c.pointer, c.message);
            // what() lists every diagnostic as "pointer: message".
            EXPECT_NE(std::string(e.what()).find(c.pointer + ": "), std::string::npos) << e.what();
        } catch (const std::exception& e) {
            ADD_FAILURE() << "not an InputError: " << e.what();
        }
    }
}

TEST(SceneJson, AllIndependentErrorsAreReportedTogether) {
    json doc = full_doc();
    doc["version"] = 7;
    doc["materials"]["glass"]["roughness"] = -1;
    rename_key(sphere(doc), "radius", "radus");
    mesh(doc)["triangles"][0][1] = 9;
    obj(doc)["file"] = "bunny.obj";
    doc["lights"][1]["attenuation"] = {0, 0, 0};
    doc["settings"]["nee"] = "maybe";
    doc["settings"]["spp"] = "64";
    const std::vector<Diagnostic> errors = errors_of(doc);
    EXPECT_HAS_ERROR(errors, "/version", "unsupported version 7");
    EXPECT_HAS_ERROR(errors, "/materials/glass/roughness", "must be >= 0");
    EXPECT_HAS_ERROR(errors, "/objects/0/radus", "did you mean 'radius'?");
    EXPECT_HAS_ERROR(errors, "/objects/1/triangles/0/1", "out of range");
    EXPECT_HAS_ERROR(errors, "/objects/3/file", "file not found: bunny.obj");
    EXPECT_HAS_ERROR(errors, "/lights/1/attenuation", "must not be all zero");
    EXPECT_HAS_ERROR(errors, "/settings/nee", "expected one of");
    EXPECT_HAS_ERROR(errors, "/settings/spp", "must be an integer");
    EXPECT_GE(errors.size(), 8u);
}

TEST(SceneJson, ErrorListIsCappedAt50) {
    json doc = minimal_doc();
    for (int i = 0; i < 80; ++i)
        doc["materials"]["m" + std::to_string(i)] = {{"type", "ggx"}, {"roughness", -1}};
    const std::vector<Diagnostic> errors = errors_of(doc);
    ASSERT_EQ(errors.size(), 51u);
    EXPECT_EQ(errors.back().message, "too many errors; stopping");
}

// A transform step with an unknown key ("translat") falls through to the "matrix" branch of
// read_transform, which reads step["matrix"] from a const json that has no such key:
// nlohmann's const operator[] asserts (debug) or dereferences end() (release). Run in a child
// process so that a crash fails this test rather than the whole executable.
TEST(SceneJson, UnknownTransformStepIsOneClearError) {
    GTEST_FLAG_SET(death_test_style, "threadsafe");
    const json doc = sphere_with_transform(json::array({{{"translat", {1, 0, 0}}}}));
    EXPECT_EXIT(
        {
            std::vector<Diagnostic> errors;
            try {
                parse(doc);
            } catch (const InputError& e) {
                errors = e.diagnostics();
            }
            std::fprintf(stderr, "diagnostics:\n%s", describe(errors).c_str());
            const bool ok =
                errors.size() == 1 &&
                has_error(errors, "/objects/0/transform/0/translat", "did you mean 'translate'?");
            std::_Exit(ok ? 0 : 1);
        },
        ::testing::ExitedWithCode(0), "");
}

TEST(SceneJson, ZeroNormalIsRejected) {
    // MeshDesc holds unit normals; the .test reader rejects a zero normal ("normal must be
    // non-zero"), and so should the JSON reader instead of passing (0, 0, 0) on.
    json doc = minimal_doc();
    doc["materials"] = {{"m", {{"type", "diffuse"}}}};
    doc["objects"] = json::array({{{"type", "mesh"},
                                   {"vertices", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}},
                                   {"normals", {{0, 0, 1}, {0, 0, 0}, {0, 0, 1}}},
                                   {"triangles", {{0, 1, 2}}},
                                   {"material", "m"}}});
    try {
        const JsonScene s = parse(doc);
        ADD_FAILURE() << "accepted; normal 1 read as "
                      << test::str(s.scene.meshes.at(0).normals.at(1));
    } catch (const InputError& e) {
        bool located = false;
        for (const Diagnostic& d : e.diagnostics())
            located |= d.location.rfind("/objects/0/normals", 0) == 0;
        EXPECT_TRUE(located) << e.what();
    }
}

// ---- text-level errors ----

TEST(SceneJson, SyntaxErrorIsLocatedByLineAndColumn) {
    const std::vector<Diagnostic> errors =
        text_errors_of("{\n  \"version\": 1,\n  \"camera\": }\n");
    ASSERT_EQ(errors.size(), 1u);
    EXPECT_EQ(errors[0].location, "test.json:3:13");
    EXPECT_NE(errors[0].message.find("syntax error"), std::string::npos) << errors[0].message;
    EXPECT_EQ(errors[0].message.find("[json.exception"), std::string::npos) << errors[0].message;

    const std::vector<Diagnostic> trailing = text_errors_of("{\"version\": 1,}");
    ASSERT_EQ(trailing.size(), 1u);
    EXPECT_EQ(trailing[0].location, "test.json:1:15");

    const std::vector<Diagnostic> empty = text_errors_of("");
    ASSERT_EQ(empty.size(), 1u);
    EXPECT_EQ(empty[0].location, "test.json:1:1");
    EXPECT_NE(empty[0].message.find("unexpected end of input"), std::string::npos)
        << empty[0].message;

    const std::vector<Diagnostic> unterminated =
        text_errors_of("{\"version\": 1, \"output\": \"abc");
    ASSERT_EQ(unterminated.size(), 1u);
    EXPECT_EQ(unterminated[0].location.rfind("test.json:1:", 0), 0u) << unterminated[0].location;
}

TEST(SceneJson, DeepNestingIsRejectedWithoutCrashing) {
    const std::vector<Diagnostic> open = text_errors_of(std::string(300, '['));
    ASSERT_EQ(open.size(), 1u);
    EXPECT_EQ(open[0].location, "test.json:1:257");
    EXPECT_NE(open[0].message.find("nested deeper than 256 levels"), std::string::npos)
        << open[0].message;

    // Balanced, syntactically valid, still too deep; objects count too.
    const std::vector<Diagnostic> balanced =
        text_errors_of(std::string(300, '[') + std::string(300, ']'));
    ASSERT_EQ(balanced.size(), 1u);
    EXPECT_NE(balanced[0].message.find("nested deeper"), std::string::npos);
    std::string objects;
    for (int i = 0; i < 100000; ++i) objects += "{\"a\":";
    const std::vector<Diagnostic> deep_objects = text_errors_of(objects);
    ASSERT_EQ(deep_objects.size(), 1u);
    EXPECT_NE(deep_objects[0].message.find("nested deeper"), std::string::npos);

    // At the limit (256 levels, the root object included) the document is read normally.
    const std::string at_limit =
        "{\"version\": 1, \"camera\": {\"eye\": [0, 0, 5], \"look_at\": [0, 0, 0], \"fovy\": 45, "
        "\"width\": 8, \"height\": 8}, \"output\": " +
        std::string(255, '[') + std::string(255, ']') + "}";
    const std::vector<Diagnostic> limit = text_errors_of(at_limit);
    ASSERT_EQ(limit.size(), 1u) << describe(limit);
    EXPECT_EQ(limit[0].location, "/output");
    EXPECT_NE(limit[0].message.find("must be a string"), std::string::npos);
}

TEST(SceneJson, BracketsInsideStringsDoNotCountAsNesting) {
    const std::string brackets = std::string(300, '[') + "\\\"" + std::string(300, '{');
    const JsonScene s =
        parse_scene_json_text("{\"version\": 1, \"output\": \"" + brackets +
                                  "\", \"camera\": {\"eye\": [0, 0, 5], \"look_at\": [0, 0, 0], "
                                  "\"fovy\": 45, \"width\": 8, \"height\": 8}}",
                              options());
    EXPECT_EQ(s.scene.output, std::string(300, '[') + "\"" + std::string(300, '{'));
}

TEST(SceneJson, NumberTooLargeForDoubleIsAnError) {
    const std::vector<Diagnostic> errors = text_errors_of(
        "{\"version\": 1, \"camera\": {\"eye\": [0, 0, 5], \"look_at\": [0, 0, 0], \"fovy\": "
        "1e400, \"width\": 8, \"height\": 8}}");
    ASSERT_EQ(errors.size(), 1u);
    EXPECT_EQ(errors[0].location.rfind("test.json", 0), 0u) << errors[0].to_string();
    EXPECT_NE(errors[0].message.find("1e400"), std::string::npos) << errors[0].to_string();
}

// ---- files ----

TEST(SceneJson, ReadFileResolvesReferencesInItsFolder) {
    const fs::path file = test::source_dir() / "tests" / "data" / "json" / "scene_with_obj.json";
    const JsonScene s = read_scene_json_file(file);
    EXPECT_EQ(s.scene.location.file, file.string());
    ASSERT_EQ(s.scene.meshes.size(), 1u);
    EXPECT_EQ(s.scene.meshes[0].triangles.size(), 1u);
    ASSERT_EQ(s.scene.spheres.size(), 1u);
    EXPECT_EQ(s.settings.size(), 2u);
    EXPECT_NO_THROW(build_scene(s.scene));

    try {
        read_scene_json_file(test::source_dir() / "tests" / "data" / "json" /
                             "does_not_exist.json");
        ADD_FAILURE() << "no error for a missing file";
    } catch (const InputError& e) {
        ASSERT_EQ(e.diagnostics().size(), 1u);
        EXPECT_EQ(e.diagnostics()[0].message, "cannot read file");
    }
}

// Every scenes/*.json of the project reads and builds.
TEST(SceneJson, ProjectScenesParseAndBuild) {
    const fs::path dir = test::source_dir() / "scenes";
    std::vector<fs::path> files;
    if (fs::is_directory(dir))
        for (const auto& e : fs::directory_iterator(dir))
            if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
    if (files.empty()) GTEST_SKIP() << "no scenes/*.json yet";
    for (const fs::path& f : files) {
        SCOPED_TRACE(f.string());
        try {
            const JsonScene s = read_scene_json_file(f);
            RenderSettings settings;
            apply_settings(settings, s.settings);
            EXPECT_NO_THROW(build_scene(s.scene));
        } catch (const InputError& e) {
            ADD_FAILURE() << e.what();
        }
    }
}

// ---- the writer ----

/// A scene of every kind of thing the writer handles, with values that survive exactly.
SceneDesc synthetic_scene() {
    SceneDesc s;
    s.camera.eye = {0.1f, 2.2f, 7.3f};
    s.camera.look_at = {0, 0.5f, -1};
    s.camera.up = {0, 1, 0.25f};
    s.camera.fovy_degrees = 33.3f;
    s.camera.width = 77;
    s.camera.height = 33;
    s.output = "out.exr";
    MaterialDesc a;  // course defaults, unnamed
    MaterialDesc b;
    b.diffuse = {0.1f, 0.2f, 0.3f};
    b.specular = {0.7f, 0.7f, 0.7f};
    b.shininess = 123.25f;
    b.ambient = {0, 0, 0};
    b.name = "named";
    MaterialDesc g;
    g.brdf = BrdfKind::Ggx;
    g.specular = {0.9f, 0.6f, 0.3f};
    g.roughness = 0.05f;
    g.emission = {1.5f, 0, 2};
    s.materials = {a, g, b};  // "material_0", "material_1", "named": sorted as they are listed
    MeshDesc m;
    m.positions = {{0, 0, 0}, {1e-7f, 3.14159274f, -2}, {1e6f, 0.333333343f, 5}, {-0.0f, 1, 1}};
    m.normals = {{0, 0, 1}, {0, 1, 0}, {1, 0, 0}, {0, -1, 0}};
    m.triangles = {{0, 1, 2}, {1, 3, 2}, {0, 3, 1}};
    m.triangle_materials = {1, 0, 1};
    MeshDesc m2;
    m2.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    m2.triangles = {{0, 1, 2}};
    m2.triangle_materials = {2};
    s.meshes = {m, m2};
    SphereDesc plain;
    plain.center = {1, 2, 3};
    plain.radius = 0.75f;
    plain.material = 2;
    SphereDesc ellipsoid;
    ellipsoid.center = {0, 0, 0};
    ellipsoid.radius = 2;
    ellipsoid.material = 1;
    ellipsoid.world_from_object =
        Mat4::translate({1, 2, 3}) * Mat4::rotate({1, 1, 0}, 33) * Mat4::scale({1, 2, 0.5f});
    s.spheres = {plain, ellipsoid};
    s.quad_lights = {{{-1, 5, -1}, {2, 0, 0}, {0, 0, 2}, {10, 9, 8}, {}}};
    s.point_lights = {{{1, 1, 1}, {3, 3, 3}, {0, 0.5f, 1}, {}},
                      {{2, 2, 2}, {1, 0, 1}, {1, 0, 0}, {}}};
    s.directional_lights = {{{0.3f, -1, 0.2f}, {0.25f, 0.5f, 1}, {}}};
    return s;
}

JsonScene round_trip(const SceneDesc& scene, const RenderSettings* settings = nullptr) {
    const std::string text = scene_to_json(scene, settings).dump(1);
    return parse_scene_json_text(text, options());
}

TEST(SceneJson, WriterRoundTripIsExact) {
    const SceneDesc s = synthetic_scene();
    RenderSettings settings;
    settings.integrator = IntegratorKind::Direct;
    settings.spp = 3;
    settings.max_depth = -1;
    settings.gamma = 1.7f;
    settings.mis_power = 3.3f;
    settings.seed = 9007199254740992ull;
    settings.sampler = SamplerKind::Centered;
    const JsonScene back = round_trip(s, &settings);
    const std::vector<std::string> diffs = test::scene_differences(s, back.scene);
    EXPECT_TRUE(diffs.empty()) << test::join_differences(diffs);
    RenderSettings settings_back;
    apply_settings(settings_back, back.settings);
    EXPECT_EQ(settings_to_json(settings_back), settings_to_json(settings));

    const json doc = scene_to_json(s, &settings);
    EXPECT_EQ(doc["version"], kSceneFormatVersion);
    EXPECT_TRUE(doc["materials"].contains("material_0"));  // unnamed: by index
    EXPECT_TRUE(doc["materials"].contains("named"));
    EXPECT_EQ(doc["materials"]["material_1"]["type"], "ggx");
    EXPECT_EQ(doc["materials"]["named"]["type"], "phong");
    EXPECT_EQ(doc["settings"]["gamma"].dump(), "1.7");  // shortest float decimals
    EXPECT_EQ(scene_to_json(s).count("settings"), 0u);
    EXPECT_NO_THROW(build_scene(back.scene));
}

TEST(SceneJson, WriterKeepsMaterialOrder) {
    // Unnamed materials are written as "material_<i>"; the reader takes them in the order of
    // the parsed object, which nlohmann::json sorts by key ("material_10" < "material_2").
    SceneDesc s = synthetic_scene();
    s.materials.clear();
    for (int i = 0; i < 12; ++i) {
        MaterialDesc m;
        m.diffuse = {float(i) / 16, 0, 0};
        s.materials.push_back(m);
    }
    s.meshes.resize(1);
    s.meshes[0].triangle_materials = {11, 2, 10};
    s.spheres[0].material = 3;
    s.spheres[1].material = 10;
    const JsonScene back = round_trip(s);
    const std::vector<std::string> diffs = test::scene_differences(s, back.scene);
    EXPECT_TRUE(diffs.empty()) << test::join_differences(diffs);
    // Whatever the order, every primitive must keep its material.
    ASSERT_EQ(back.scene.meshes.size(), 1u);
    for (size_t t = 0; t < 3; ++t)
        EXPECT_EQ(back.scene.materials.at(back.scene.meshes[0].triangle_materials.at(t)).diffuse,
                  s.materials[s.meshes[0].triangle_materials[t]].diffuse);
    EXPECT_EQ(back.scene.materials.at(back.scene.spheres.at(1).material).diffuse,
              s.materials[10].diffuse);

    // Named materials out of name order (a SceneDesc no reader makes: both readers number
    // materials in name order) come back sorted by name, each primitive keeping its material.
    SceneDesc n = synthetic_scene();
    n.materials[0].name = "zeta";
    n.materials[2].name = "alpha";
    const JsonScene nb = round_trip(n);
    ASSERT_EQ(nb.scene.materials.size(), n.materials.size());
    for (size_t i = 1; i < nb.scene.materials.size(); ++i)
        EXPECT_LE(nb.scene.materials[i - 1].name, nb.scene.materials[i].name);
    ASSERT_EQ(nb.scene.spheres.size(), n.spheres.size());
    for (size_t i = 0; i < n.spheres.size(); ++i) {
        MaterialDesc before = n.materials[n.spheres[i].material],
                     after = nb.scene.materials[nb.scene.spheres[i].material];
        if (before.name.empty()) before.name = after.name;  // unnamed ones get a name on the way
        EXPECT_EQ(before, after) << "sphere " << i;
    }
    // A scene whose materials are in name order (what the readers produce) is exact.
    const JsonScene again = round_trip(nb.scene);
    const std::vector<std::string> ndiffs = test::scene_differences(nb.scene, again.scene);
    EXPECT_TRUE(ndiffs.empty()) << test::join_differences(ndiffs);
}

TEST(SceneJson, WriterKeepsPhongRoughness) {
    // The .test reader keeps the roughness command's value on Phong materials (hw4/dragon.test
    // does this); the writer drops it and the reader then defaults it to 1.
    SceneDesc s = synthetic_scene();
    s.materials[0].roughness = 0.1f;
    const JsonScene back = round_trip(s);
    ASSERT_EQ(back.scene.materials.size(), s.materials.size());
    EXPECT_EQ(back.scene.materials[0].roughness, 0.1f);
}

TEST(SceneJson, WriterKeepsNormalsBitExact) {
    // Unit normals as the .test reader stores them (normalize() of the file's vector). Reading
    // back must not re-normalise them: normalize(normalize(v)) != normalize(v) for many v.
    SceneDesc s = synthetic_scene();
    std::vector<Vec3f> unit;
    for (int i = 1; unit.size() < 4 && i < 1000; ++i) {
        const Vec3f n =
            normalize(Vec3f{float(i % 7) + 0.3f, float(i % 13) - 6.1f, float(i) * 0.01f});
        if (!(normalize(n) == n)) unit.push_back(n);
    }
    ASSERT_EQ(unit.size(), 4u);
    s.meshes[0].normals = unit;
    const JsonScene back = round_trip(s);
    ASSERT_EQ(back.scene.meshes.size(), s.meshes.size());
    ASSERT_EQ(back.scene.meshes[0].normals.size(), 4u);
    for (size_t i = 0; i < 4; ++i)
        EXPECT_EQ(back.scene.meshes[0].normals[i], unit[i])
            << i << ": " << test::str(back.scene.meshes[0].normals[i]) << " vs "
            << test::str(unit[i]);
}

TEST(SceneJson, WriterKeepsCourseTrinormalsBitExact) {
    // The same through the .test reader: vertexnormal + trinormal under a transform.
    const Cse168Scene course = parse_cse168(
        "camera 0 0 5 0 0 0 0 1 0 45\nmaxvertnorms 3\n"
        "vertexnormal 0 0 0 0 0 1\nvertexnormal 1 0 0 0 1 1\nvertexnormal 0 1 0 1 0 1\n"
        "rotate 0 1 0 30\ntrinormal 0 1 2\n",
        "normals.test");
    ASSERT_EQ(course.scene.meshes.size(), 1u);
    const JsonScene back = round_trip(course.scene);
    const std::vector<std::string> diffs = test::scene_differences(course.scene, back.scene);
    EXPECT_TRUE(diffs.empty()) << test::join_differences(diffs);
}

TEST(SceneJson, WriterOutputReadsBackWithoutText) {
    // parse_scene_json takes a json value; the writer's own value must do, not only its text.
    // The writer stores palette indices as signed integers (ptrdiff_t), which the reader's
    // is_number_unsigned() check rejects.
    SceneDesc s = synthetic_scene();
    try {
        const JsonScene back = parse_scene_json(scene_to_json(s), options());
        const std::vector<std::string> diffs = test::scene_differences(s, back.scene);
        EXPECT_TRUE(diffs.empty()) << test::join_differences(diffs);
    } catch (const InputError& e) {
        ADD_FAILURE() << e.what();
    }
}

TEST(SceneJson, IndicesBuiltFromSignedIntegersAreAccepted) {
    // A document built in code (the HTTP API's job records, tests) holds non-negative ints as
    // number_integer, not number_unsigned; they are valid vertex and palette indices.
    json doc = minimal_doc();
    doc["materials"] = {{"a", {{"type", "diffuse"}}}, {"b", {{"type", "diffuse"}}}};
    doc["objects"] = json::array({{{"type", "mesh"},
                                   {"vertices", {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}},
                                   {"triangles", {{0, 1, 2}}},
                                   {"materials", {"a", "b"}},
                                   {"triangle_materials", {1}}}});
    ASSERT_TRUE(doc["objects"][0]["triangles"][0][0].is_number_integer());
    ASSERT_FALSE(doc["objects"][0]["triangles"][0][0].is_number_unsigned());
    try {
        const JsonScene s = parse_scene_json(doc, options());
        ASSERT_EQ(s.scene.meshes.size(), 1u);
        EXPECT_EQ(s.scene.meshes[0].triangles[0], (std::array<uint32_t, 3>{0, 1, 2}));
        EXPECT_EQ(s.scene.meshes[0].triangle_materials, (std::vector<uint32_t>{1}));
    } catch (const InputError& e) {
        ADD_FAILURE() << e.what();
    }
}

TEST(SceneJson, WriterHandlesAWholeCourseScene) {
    // .test -> SceneDesc -> JSON -> SceneDesc through the public readers, with the course's
    // transform stack, several materials and every light type.
    const Cse168Scene course = parse_cse168(
        "size 40 30\ncamera 0 0 5 0 0 0 0 1 0 45\noutput x.png\nmaxverts 4\n"
        "vertex -1 -1 0\nvertex 1 -1 0\nvertex 1 1 0\nvertex -1 1 0\n"
        "diffuse 0.5 0.5 0.5\nspecular 0.2 0.2 0.2\nshininess 10\n"
        "pushTransform\ntranslate 0 0 -1\nrotate 0 1 0 30\nscale 2 2 2\ntri 0 1 2\ndiffuse 0.25 0 "
        "0\ntri 0 2 3\n"
        "sphere 0 0 0 0.5\npopTransform\n"
        "brdf ggx\nroughness 0.3\nemission 1 1 1\nsphere 1 1 1 0.25\n"
        "point 0 3 0 1 1 1\nattenuation 0 0 1\npoint 0 -3 0 1 1 1\ndirectional 0 1 0 0.5 0.5 0.5\n"
        "quadLight -1 2 -1 2 0 0 0 0 2 5 5 5\n",
        "inline.test");
    RenderSettings settings;
    apply_settings(settings, course.settings);
    const JsonScene back = round_trip(course.scene, &settings);
    const std::vector<std::string> diffs = test::scene_differences(course.scene, back.scene);
    EXPECT_TRUE(diffs.empty()) << test::join_differences(diffs);
    RenderSettings settings_back;
    apply_settings(settings_back, back.settings);
    EXPECT_EQ(settings_to_json(settings_back), settings_to_json(settings));
}

}  // namespace
}  // namespace mist
