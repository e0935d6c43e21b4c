// mist's JSON scene format (formats/scene_json.h): every class of invalid document with its JSON
// pointer and message, and text-level errors (syntax, nesting, numbers).
#include "tests/formats/scene_json_documents.h"

#include <gtest/gtest.h>

namespace mist {
namespace {

using namespace mist::scene_json_test;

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

}  // namespace
}  // namespace mist
