// Wavefront OBJ meshes (formats/obj_mesh.h) from the small files in tests/data/obj/, directly and
// through the JSON reader's {"type": "obj"} objects.
#include "formats/obj_mesh.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "formats/diagnostics.h"
#include "formats/scene_json.h"
#include "renderer/scene/scene.h"
#include "tests/support/test_paths.h"

namespace mist {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

fs::path obj_dir() {
    return test::source_dir() / "tests" / "data" / "obj";
}
fs::path data(const std::string& name) {
    return obj_dir() / name;
}

Vec3f face_normal(const MeshDesc& m, size_t t) {
    const auto& tri = m.triangles.at(t);
    const Vec3f a = m.positions.at(tri[0]), b = m.positions.at(tri[1]), c = m.positions.at(tri[2]);
    return cross(b - a, c - a);
}

double total_area(const MeshDesc& m) {
    double a = 0;
    for (size_t t = 0; t < m.triangles.size(); ++t) a += 0.5 * double(length(face_normal(m, t)));
    return a;
}

/// The message of the std::runtime_error that loading `path` must throw.
std::string load_error(const fs::path& path) {
    try {
        load_obj_mesh(path);
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    ADD_FAILURE() << "no error loading " << path;
    return {};
}

TEST(ObjMesh, QuadFaceBecomesTwoTriangles) {
    const ObjMesh o = load_obj_mesh(data("quad.obj"));
    const MeshDesc& m = o.mesh;
    EXPECT_EQ(m.positions.size(), 4u);
    ASSERT_EQ(m.triangles.size(), 2u);
    EXPECT_TRUE(m.normals.empty());
    EXPECT_TRUE(o.materials.empty());
    EXPECT_EQ(m.triangle_materials,
              (std::vector<uint32_t>{ObjMesh::kNoMaterial, ObjMesh::kNoMaterial}));
    EXPECT_NEAR(total_area(m), 1.0, 1e-6);
    // The face's counter-clockwise winding (normal +z) is kept by both triangles.
    for (size_t t = 0; t < 2; ++t) {
        const Vec3f n = face_normal(m, t);
        EXPECT_GT(n.z, 0) << t;
        EXPECT_EQ(n.x, 0);
        EXPECT_EQ(n.y, 0);
    }
    // Every corner of the square is used, nothing else.
    for (Vec3f p : m.positions) {
        EXPECT_TRUE(p.x == 0 || p.x == 1);
        EXPECT_TRUE(p.y == 0 || p.y == 1);
        EXPECT_EQ(p.z, 0);
    }
}

TEST(ObjMesh, PolygonWithRelativeIndicesIsTriangulated) {
    const ObjMesh o = load_obj_mesh(data("pentagon.obj"));
    EXPECT_EQ(o.mesh.positions.size(), 5u);
    ASSERT_EQ(o.mesh.triangles.size(), 3u);
    EXPECT_NEAR(total_area(o.mesh), 5.0, 1e-5);
    for (size_t t = 0; t < 3; ++t) EXPECT_GT(face_normal(o.mesh, t).z, 0) << t;
}

TEST(ObjMesh, VerticesWithDifferentNormalsAreSplit) {
    const ObjMesh crease = load_obj_mesh(data("crease.obj"));
    const MeshDesc& m = crease.mesh;
    // v2 and v3 are used with two different normals: 4 positions become 6 vertices.
    ASSERT_EQ(m.positions.size(), 6u);
    ASSERT_EQ(m.normals.size(), 6u);
    ASSERT_EQ(m.triangles.size(), 2u);
    for (uint32_t v : m.triangles[0]) EXPECT_EQ(m.normals.at(v), (Vec3f{0, 0, 1}));
    for (uint32_t v : m.triangles[1]) EXPECT_EQ(m.normals.at(v), (Vec3f{0, 1, 0}));
    for (uint32_t a : m.triangles[0])
        for (uint32_t b : m.triangles[1]) EXPECT_NE(a, b);
    // Both triangles still meet along the same edge in space.
    int shared_positions = 0;
    for (uint32_t a : m.triangles[0])
        for (uint32_t b : m.triangles[1]) shared_positions += m.positions[a] == m.positions[b];
    EXPECT_EQ(shared_positions, 2);

    const ObjMesh smooth = load_obj_mesh(data("smooth.obj"));
    EXPECT_EQ(smooth.mesh.positions.size(), 4u);  // same (position, normal) pairs are shared
    EXPECT_EQ(smooth.mesh.normals.size(), 4u);
    EXPECT_EQ(smooth.mesh.triangles.size(), 2u);
}

TEST(ObjMesh, MtlMaterialsAndPerFaceIds) {
    const ObjMesh o = load_obj_mesh(data("materials.obj"));
    ASSERT_EQ(o.materials.size(), 3u);
    const MaterialDesc &red = o.materials[0], &shiny = o.materials[1], &lamp = o.materials[2];
    EXPECT_EQ(red.name, "red");
    EXPECT_EQ(red.brdf, BrdfKind::Phong);
    EXPECT_EQ(red.diffuse, (Rgb{0.8f, 0.1f, 0.1f}));  // Kd
    EXPECT_EQ(red.specular, (Rgb{0, 0, 0}));          // Ks
    EXPECT_EQ(red.emission, (Rgb{0, 0, 0}));
    EXPECT_EQ(red.ambient, (Rgb{0, 0, 0}));  // not the course's 0.2
    EXPECT_EQ(shiny.name, "shiny");
    EXPECT_EQ(shiny.diffuse, (Rgb{0.1f, 0.2f, 0.3f}));
    EXPECT_EQ(shiny.specular, (Rgb{0.5f, 0.625f, 0.75f}));
    EXPECT_EQ(shiny.shininess, 64.0f);  // Ns
    EXPECT_EQ(lamp.name, "lamp");
    EXPECT_EQ(lamp.emission, (Rgb{5, 4, 3}));  // Ke
    EXPECT_EQ(lamp.diffuse, (Rgb{0, 0, 0}));
    for (const MaterialDesc& m : o.materials) EXPECT_GT(m.shininess, 0) << m.name;
    // The face before any usemtl has no material; then red, shiny, lamp.
    EXPECT_EQ(o.mesh.triangle_materials, (std::vector<uint32_t>{ObjMesh::kNoMaterial, 0, 1, 2}));
    EXPECT_EQ(o.mesh.positions.size(), 4u);
}

TEST(ObjMesh, MissingMtlFileLeavesFacesWithoutMaterial) {
    const ObjMesh o = load_obj_mesh(data("missing_mtl.obj"));
    EXPECT_TRUE(o.materials.empty());
    EXPECT_EQ(o.mesh.triangle_materials, (std::vector<uint32_t>{ObjMesh::kNoMaterial}));
}

TEST(ObjMesh, BadFilesThrowWithAMessage) {
    const std::string missing = load_error(data("no_such_file.obj"));
    EXPECT_NE(missing.find("no_such_file.obj"), std::string::npos) << missing;
    EXPECT_EQ(load_error(data("garbage.obj")), "OBJ file has no faces");
    EXPECT_EQ(load_error(data("no_faces.obj")), "OBJ file has no faces");
    EXPECT_EQ(load_error(data("bad_index.obj")), "face refers to a missing vertex");
    EXPECT_FALSE(load_error(obj_dir()).empty());  // a folder
}

TEST(ObjMesh, QuadFaceWithOutOfRangeIndexIsAnError) {
    // tinyobjloader drops a quad with a bad index (only a warning) while triangulating, so the
    // file loads with its other faces and the broken one silently missing.
    try {
        const ObjMesh o = load_obj_mesh(data("bad_quad_index.obj"));
        ADD_FAILURE() << "loaded with " << o.mesh.triangles.size()
                      << " triangles (the file has 1 + a quad)";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("missing vertex"), std::string::npos) << e.what();
    }
}

// ---- through the JSON reader ----

SceneJsonOptions options() {
    SceneJsonOptions o;
    o.base_dir = obj_dir();
    o.source = "obj.json";
    return o;
}

json doc_with(json object) {
    json doc = json::parse(R"({"version": 1,
        "camera": {"eye": [0, 0, 5], "look_at": [0, 0, 0], "fovy": 45, "width": 8, "height": 8},
        "materials": {"grey": {"type": "diffuse", "kd": [0.5, 0.5, 0.5]}}})");
    doc["objects"] = json::array({std::move(object)});
    return json::parse(doc.dump());
}

std::vector<Diagnostic> errors_of(const json& doc) {
    try {
        parse_scene_json(doc, options());
    } catch (const InputError& e) {
        return e.diagnostics();
    }
    ADD_FAILURE() << "no InputError for " << doc.dump();
    return {};
}

std::string describe(const std::vector<Diagnostic>& errors) {
    std::string s;
    for (const Diagnostic& d : errors) s += "  " + d.to_string() + "\n";
    return s;
}

bool has_error(const std::vector<Diagnostic>& errors, const std::string& pointer,
               const std::string& substring) {
    for (const Diagnostic& d : errors)
        if (d.location == pointer && d.message.find(substring) != std::string::npos) return true;
    return false;
}

TEST(ObjMesh, JsonObjMaterialsJoinTheScene) {
    const JsonScene s = parse_scene_json(doc_with({{"type", "obj"},
                                                   {"file", "all_materials.obj"},
                                                   {"transform", {{{"translate", {0, 0, 2}}}}}}),
                                         options());
    // grey + the MTL file's three, numbered in name order (scene_json.h)
    ASSERT_EQ(s.scene.materials.size(), 4u);
    EXPECT_EQ(s.scene.materials[0].name, "all_materials.obj:lamp");
    EXPECT_EQ(s.scene.materials[1].name, "all_materials.obj:red");
    EXPECT_EQ(s.scene.materials[2].name, "all_materials.obj:shiny");
    EXPECT_EQ(s.scene.materials[3].name, "grey");
    ASSERT_EQ(s.scene.meshes.size(), 1u);
    const MeshDesc& m = s.scene.meshes[0];
    EXPECT_EQ(m.triangle_materials, (std::vector<uint32_t>{2, 1}));  // shiny, red
    for (Vec3f p : m.positions) EXPECT_EQ(p.z, 2.0f);
    EXPECT_EQ(m.location.file, "/objects/0");
    EXPECT_NO_THROW(build_scene(s.scene));
}

TEST(ObjMesh, JsonFacesWithoutMaterialUseTheFallback) {
    const JsonScene s = parse_scene_json(
        doc_with({{"type", "obj"}, {"file", "materials.obj"}, {"material", "grey"}}), options());
    ASSERT_EQ(s.scene.meshes.size(), 1u);
    ASSERT_EQ(s.scene.materials.size(), 4u);
    // Materials are numbered in name order: map each triangle's material back to its name.
    std::vector<std::string> names;
    for (uint32_t t : s.scene.meshes[0].triangle_materials)
        names.push_back(s.scene.materials.at(t).name);
    ASSERT_EQ(names.size(), 4u);
    EXPECT_EQ(names[0], "grey");  // the face without a material
    for (size_t k = 1; k < 4; ++k) EXPECT_EQ(names[k].rfind("materials.obj:", 0), 0u) << names[k];
    EXPECT_EQ(s.scene.materials.at(s.scene.meshes[0].triangle_materials[3]).emission,
              (Rgb{5, 4, 3}));
    EXPECT_NO_THROW(build_scene(s.scene));
}

TEST(ObjMesh, JsonFacesWithoutMaterialAndNoFallbackIsAnError) {
    const std::vector<Diagnostic> errors =
        errors_of(doc_with({{"type", "obj"}, {"file", "materials.obj"}}));
    EXPECT_TRUE(has_error(errors, "/objects/0/material",
                          "is required: materials.obj has faces without a material"))
        << describe(errors);
    const std::vector<Diagnostic> quad =
        errors_of(doc_with({{"type", "obj"}, {"file", "quad.obj"}}));
    EXPECT_TRUE(has_error(quad, "/objects/0/material", "is required")) << describe(quad);
}

TEST(ObjMesh, JsonObjMaterialsFalseUsesTheFallbackEverywhere) {
    const JsonScene s = parse_scene_json(doc_with({{"type", "obj"},
                                                   {"file", "all_materials.obj"},
                                                   {"material", "grey"},
                                                   {"obj_materials", false}}),
                                         options());
    ASSERT_EQ(s.scene.meshes.size(), 1u);
    for (uint32_t t : s.scene.meshes[0].triangle_materials)
        EXPECT_EQ(s.scene.materials.at(t).name, "grey");
    EXPECT_EQ(s.scene.meshes[0].triangle_materials.size(), 2u);

    const std::vector<Diagnostic> errors = errors_of(
        doc_with({{"type", "obj"}, {"file", "all_materials.obj"}, {"obj_materials", false}}));
    EXPECT_TRUE(has_error(errors, "/objects/0/material", "is required")) << describe(errors);
}

TEST(ObjMesh, JsonObjNormalsFollowTheTransform) {
    // Rotating 90 degrees about +x takes the crease's +z normal to -y and its +y normal to +z.
    const JsonScene s = parse_scene_json(
        doc_with({{"type", "obj"},
                  {"file", "crease.obj"},
                  {"material", "grey"},
                  {"transform", {{{"rotate", {{"axis", {1, 0, 0}}, {"degrees", 90}}}}}}}),
        options());
    ASSERT_EQ(s.scene.meshes.size(), 1u);
    const MeshDesc& m = s.scene.meshes[0];
    ASSERT_EQ(m.normals.size(), 6u);
    for (uint32_t v : m.triangles.at(0)) {
        EXPECT_NEAR(m.normals[v].y, -1, 1e-6);
        EXPECT_NEAR(m.normals[v].z, 0, 1e-6);
    }
    for (uint32_t v : m.triangles.at(1)) {
        EXPECT_NEAR(m.normals[v].z, 1, 1e-6);
        EXPECT_NEAR(m.normals[v].y, 0, 1e-6);
    }
}

TEST(ObjMesh, JsonBadObjFilesAreLocated) {
    const std::vector<Diagnostic> missing =
        errors_of(doc_with({{"type", "obj"}, {"file", "bunny.obj"}, {"material", "grey"}}));
    EXPECT_TRUE(has_error(missing, "/objects/0/file", "file not found: bunny.obj"))
        << describe(missing);
    const std::vector<Diagnostic> garbage =
        errors_of(doc_with({{"type", "obj"}, {"file", "garbage.obj"}, {"material", "grey"}}));
    EXPECT_TRUE(has_error(garbage, "/objects/0/file", "garbage.obj: OBJ file has no faces"))
        << describe(garbage);
    const std::vector<Diagnostic> bad =
        errors_of(doc_with({{"type", "obj"}, {"file", "bad_index.obj"}, {"material", "grey"}}));
    EXPECT_TRUE(has_error(bad, "/objects/0/file", "bad_index.obj: face refers to a missing vertex"))
        << describe(bad);
    const std::vector<Diagnostic> fallback =
        errors_of(doc_with({{"type", "obj"}, {"file", "quad.obj"}, {"material", "gray"}}));
    EXPECT_TRUE(
        has_error(fallback, "/objects/0/material", "unknown material 'gray'; did you mean 'grey'?"))
        << describe(fallback);
    const std::vector<Diagnostic> typo = errors_of(doc_with(
        {{"type", "obj"}, {"file", "quad.obj"}, {"material", "grey"}, {"obj_material", true}}));
    EXPECT_TRUE(has_error(typo, "/objects/0/obj_material", "did you mean 'obj_materials'?"))
        << describe(typo);
}

}  // namespace
}  // namespace mist
