#pragma once
// Documents and assertions shared by the tests of mist's JSON scene format
// (scene_json_test.cpp: valid documents and files; scene_json_errors_test.cpp: invalid
// documents and text-level errors; scene_json_writer_test.cpp: the writer's round trip).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "formats/cse168_format.h"
#include "formats/diagnostics.h"
#include "formats/obj_mesh.h"
#include "formats/scene_json.h"
#include "formats/settings.h"
#include "renderer/render_settings.h"
#include "renderer/scene/scene.h"
#include "tests/formats/scene_json_compare.h"
#include "tests/support/test_paths.h"

namespace mist::scene_json_test {

using nlohmann::json;
namespace fs = std::filesystem;

inline fs::path obj_dir() {
    return test::source_dir() / "tests" / "data" / "obj";
}

inline SceneJsonOptions options() {
    SceneJsonOptions o;
    o.base_dir = obj_dir();
    o.source = "test.json";
    return o;
}

inline json camera_json() {
    return {{"eye", {0, 0, 5}}, {"look_at", {0, 0, 0}}, {"up", {0, 1, 0}},
            {"fovy", 45},       {"width", 64},          {"height", 48}};
}

inline json minimal_doc() {
    return {{"version", 1}, {"camera", camera_json()}};
}

/// A document that uses every object and light type; the invalid cases below each break one thing.
inline json full_doc() {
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
inline json as_parsed(const json& doc) {
    return json::parse(doc.dump());
}

inline JsonScene parse(const json& doc) {
    return parse_scene_json(as_parsed(doc), options());
}

inline std::string describe(const std::vector<Diagnostic>& errors) {
    std::string s;
    for (const Diagnostic& d : errors) s += "  " + d.to_string() + "\n";
    return s.empty() ? "  (none)\n" : s;
}

/// The diagnostics of a document that must fail.
inline std::vector<Diagnostic> errors_of(const json& doc) {
    try {
        parse(doc);
    } catch (const InputError& e) {
        return e.diagnostics();
    }
    ADD_FAILURE() << "no InputError for:\n" << doc.dump(1);
    return {};
}

inline std::vector<Diagnostic> text_errors_of(const std::string& text) {
    try {
        parse_scene_json_text(text, options());
    } catch (const InputError& e) {
        return e.diagnostics();
    }
    ADD_FAILURE() << "no InputError for text of " << text.size() << " bytes";
    return {};
}

inline bool has_error(const std::vector<Diagnostic>& errors, const std::string& pointer,
                      const std::string& substring) {
    for (const Diagnostic& d : errors)
        if (d.location == pointer && d.message.find(substring) != std::string::npos) return true;
    return false;
}

#define EXPECT_HAS_ERROR(errors, pointer, substring)                           \
    EXPECT_TRUE(has_error(errors, pointer, substring))                         \
        << "expected " << (pointer) << ": ..." << (substring) << "...\ngot:\n" \
        << describe(errors)

inline uint32_t material_id(const SceneDesc& scene, const std::string& name) {
    for (size_t i = 0; i < scene.materials.size(); ++i)
        if (scene.materials[i].name == name) return uint32_t(i);
    ADD_FAILURE() << "no material named " << name;
    return 0xffffffffu;
}

inline void expect_near(Vec3f a, Vec3f b, float tol = 1e-6f) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}

inline json sphere_with_transform(json transform) {
    json doc = minimal_doc();
    doc["materials"] = {{"m", {{"type", "diffuse"}}}};
    doc["objects"] = json::array({{{"type", "sphere"},
                                   {"center", {0, 0, 0}},
                                   {"radius", 1},
                                   {"material", "m"},
                                   {"transform", std::move(transform)}}});
    return doc;
}

inline Mat4 sphere_transform(json transform) {
    const JsonScene s = parse(sphere_with_transform(std::move(transform)));
    EXPECT_EQ(s.scene.spheres.size(), 1u);
    return s.scene.spheres.empty() ? Mat4{} : s.scene.spheres[0].world_from_object;
}

}  // namespace mist::scene_json_test
