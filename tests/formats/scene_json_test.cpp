// mist's JSON scene format (formats/scene_json.h): what valid documents read to, and scene files
// with their references. Invalid documents: scene_json_errors_test.cpp; the writer:
// scene_json_writer_test.cpp.
#include "tests/formats/scene_json_documents.h"

#include <gtest/gtest.h>

namespace mist {
namespace {

using namespace mist::scene_json_test;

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

}  // namespace
}  // namespace mist
