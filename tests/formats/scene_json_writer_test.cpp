// mist's JSON scene writer (formats/scene_json_writer.cpp): the round trip on synthetic scenes
// and on course scenes, bit for bit where the reader allows it.
#include "tests/formats/scene_json_documents.h"

#include <gtest/gtest.h>

namespace mist {
namespace {

using namespace mist::scene_json_test;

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
