// Bad numbers in scene input are rejected with a located error, never rendered: NaN, Inf,
// 1e400, negative or zero sizes and radii, zero-area lights, singular transforms, and finite
// numbers whose products overflow (a transform that takes a vertex, a sphere or a light to
// infinity, a light whose power is not a float). Each case is a small valid scene with one
// defect, written to a real file and read with load_scene_file (formats/scene_loader.h), for the
// course .test format (location "file:line") and mist's JSON format (a JSON pointer, or
// "file:line:column" for syntax errors); a few cases go through the real `mist render`, which
// must exit with code 2, print the location and write no image.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "formats/diagnostics.h"
#include "formats/scene_loader.h"
#include "tests/app/cli_helpers.h"

namespace mist {
namespace {

struct Outcome {
    bool rejected = false;
    std::string message;  ///< every diagnostic, one per line
};

Outcome load(const std::filesystem::path& p) {
    try {
        (void)load_scene_file(p);
        return {false, ""};
    } catch (const InputError& e) {
        return {true, e.what()};
    }
}

// ---- the course .test format ----

constexpr int kFirstBadLine = 9;
const char* const kTestBase =
    "size 8 8\n"
    "camera 0 0 3 0 0 0 0 1 0 45\n"
    "maxverts 3\n"
    "vertex -1 -1 0\n"
    "vertex 1 -1 0\n"
    "vertex 0 1 0\n"
    "tri 0 1 2\n"
    "quadLight -0.5 2 -0.5 1 0 0 0 0 1 5 5 5\n";

struct TestCase {
    const char* lines;  ///< appended from line kFirstBadLine
    int bad_line;       ///< the line the error must name
    const char* message;
};

const TestCase kTestCases[] = {
    {"vertex nan 0 0", 9, "'nan' is not a finite number"},
    {"vertex 0 NaN 0", 9, "is not a finite number"},
    {"vertex 0 inf 0", 9, "is not a finite number"},
    {"vertex 0 0 -infinity", 9, "is not a finite number"},
    {"vertex 1e400 0 0", 9, "is out of range"},
    {"vertex -1e400 0 0", 9, "is out of range"},
    {"vertex 4e38 0 0", 9, "is out of range"},
    {"sphere 0 0 0 nan", 9, "is not a finite number"},
    {"sphere 0 0 0 -1", 9, "radius must be > 0"},
    {"sphere 0 0 0 0", 9, "radius must be > 0"},
    {"sphere 0 0 0 1e400", 9, "is out of range"},
    {"size -1 8", 9, "width and height must be in"},
    {"size 8 0", 9, "width and height must be in"},
    {"size 1e9 8", 9, "is not an integer"},
    {"camera 0 0 3 0 0 0 0 1 0 nan", 9, "is not a finite number"},
    {"camera 0 0 3 0 0 0 0 1 0 0", 9, "fovy must be in (0, 180)"},
    {"camera 0 0 3 0 0 0 0 1 0 -45", 9, "fovy must be in (0, 180)"},
    {"camera 0 0 3 0 0 3 0 1 0 45", 9, "coincide"},
    {"camera 0 0 3 0 0 0 0 0 0 45", 9, "up vector is zero"},
    {"quadLight 0 0 0 1 0 0 2 0 0 1 1 1", 9, "edges must be non-zero and not parallel"},
    {"quadLight 0 0 0 0 0 0 0 0 1 1 1 1", 9, "edges must be non-zero and not parallel"},
    {"quadLight 0 0 0 1 0 0 0 0 1 -1 1 1", 9, "colour components must be >= 0"},
    {"quadLight 0 0 0 1 0 0 0 0 1 inf 1 1", 9, "is not a finite number"},
    {"diffuse nan 0 0", 9, "is not a finite number"},
    {"emission 1e400 0 0", 9, "is out of range"},
    {"specular -0.5 0 0", 9, "colour components must be >= 0"},
    {"shininess -1", 9, "exponent must be >= 0"},
    {"shininess nan", 9, "is not a finite number"},
    {"roughness -1e-3", 9, "alpha must be >= 0"},
    {"roughness inf", 9, "is not a finite number"},
    {"scale 0 1 1", 9, "scale factors must be non-zero"},
    {"scale nan 1 1", 9, "is not a finite number"},
    {"translate inf 0 0", 9, "is not a finite number"},
    {"rotate 0 0 0 30", 9, "axis must be non-zero"},
    {"rotate 1 0 0 nan", 9, "is not a finite number"},
    {"attenuation 0 0 0", 9, "not all zero"},
    {"attenuation -1 0 1", 9, "coefficients must be >= 0"},
    {"point 0 0 0 nan 1 1", 9, "is not a finite number"},
    {"directional 0 0 0 1 1 1", 9, "direction must be non-zero"},
    {"spp 0", 9, "spp"},
    {"spp -3", 9, "spp"},
    {"spp nan", 9, "spp"},
    {"maxdepth -2", 9, "maxdepth"},
    {"lightsamples 0", 9, "lightsamples"},
    {"gamma nan", 9, "gamma"},
    {"gamma 0", 9, "gamma"},
    {"tri 0 1 9", 9, "index 9 out of range"},
    {"tri -1 0 1", 9, "index -1 out of range"},
    // Finite numbers whose products overflow.
    {"translate 3e38 0 0\ntranslate 3e38 0 0\ntri 0 1 2", 11, "not finite"},
    {"scale 1e30 1e30 1e30\nvertex 1e10 0 0\ntri 0 1 3", 11, "not finite"},
    {"scale 1e30 1e30 1e30\nscale 1e30 1e30 1e30\nsphere 0 0 0 1", 11, "not finite"},
    {"sphere 0 0 0 3e38", 9, "not finite"},
    {"scale 1e30 1e30 1e30\nscale 1e30 1e30 1e30\npoint 0 0 0 1 1 1", 11, "not finite"},
    {"quadLight 0 0 0 1e20 0 0 0 0 1e20 1 1 1", 9, "not finite"},
    {"quadLight 0 0 0 1e19 0 0 0 0 1e19 1 1 1", 9, "not finite"},
    {"quadLight 0 0 0 1e9 0 0 0 0 1e9 1e30 1e30 1e30", 9, "power"},
    {"point 0 0 0 3e38 3e38 3e38", 9, "power"},
};

TEST(BadNumbers, CourseFormatRejectsEveryCaseWithItsLine) {
    const auto dir = test::output_dir() / "stress";
    std::filesystem::create_directories(dir);
    int rejected = 0, index = 0;
    for (const TestCase& c : kTestCases) {
        const auto path = dir / ("bad_" + std::to_string(index++) + ".test");
        std::ofstream(path) << kTestBase << c.lines << "\n";
        const Outcome o = load(path);
        const std::string where = path.string() + ":" + std::to_string(c.bad_line) + ":";
        const bool ok = o.rejected && o.message.find(where) != std::string::npos &&
                        o.message.find(c.message) != std::string::npos;
        rejected += o.rejected;
        EXPECT_TRUE(ok) << "'" << c.lines << "': "
                        << (o.rejected ? "rejected as: " + o.message : std::string("accepted"))
                        << "\n  expected '" << where << " ... " << c.message << "'";
    }
    std::printf("%d / %zu bad .test inputs rejected\n", rejected, std::size(kTestCases));
}

// ---- mist's JSON format ----

nlohmann::json json_base() {
    return nlohmann::json::parse(R"({
  "version": 1,
  "camera": {"eye": [0, 0, 3], "look_at": [0, 0, 0], "up": [0, 1, 0], "fovy": 45,
             "width": 8, "height": 8},
  "materials": {"white": {"type": "diffuse", "kd": [0.5, 0.5, 0.5]},
                "shiny": {"type": "ggx", "kd": [0.1, 0.1, 0.1], "ks": [0.5, 0.5, 0.5],
                          "roughness": 0.2}},
  "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "white"},
              {"type": "mesh", "vertices": [[-1, -1, 0], [1, -1, 0], [0, 1, 0]],
               "triangles": [[0, 1, 2]], "material": "shiny"}],
  "lights": [{"type": "point", "position": [0, 2, 2], "intensity": [1, 1, 1]},
             {"type": "quad", "corner": [-0.5, 2, -0.5], "edge_ab": [1, 0, 0],
              "edge_ac": [0, 0, 1], "radiance": [5, 5, 5]}]
})");
}

struct JsonCase {
    const char* pointer;   ///< where the bad value goes
    const char* value;     ///< raw JSON text (may be invalid JSON: NaN, Infinity)
    const char* location;  ///< expected in the message: a JSON pointer, or ":line:" for syntax
    const char* message;
};

const JsonCase kJsonCases[] = {
    {"/objects/0/radius", "NaN", ".json:1:", "syntax error"},
    {"/objects/0/radius", "Infinity", ".json:1:", "syntax error"},
    {"/objects/0/radius", "-Infinity", ".json:1:", "syntax error"},
    {"/objects/0/radius", "1e400", ".json:1:", "1e400 is out of range"},
    {"/objects/0/radius", "-1e400", ".json:1:", "-1e400 is out of range"},
    {"/objects/0/radius", "-1", "/objects/0/radius", ">= 0"},
    {"/objects/0/radius", "0", "/objects/0/radius", "> 0"},
    {"/objects/0/center/1", "1e400", ".json:1:", "1e400 is out of range"},
    {"/objects/1/vertices/2/0", "1e39", "/objects/1/vertices/2/0", "finite"},
    {"/camera/fovy", "1e400", ".json:1:", "1e400 is out of range"},
    {"/camera/fovy", "0", "/camera/fovy", "(0, 180)"},
    {"/camera/fovy", "180", "/camera/fovy", "(0, 180)"},
    {"/camera/width", "-8", "/camera/width", "must be in"},
    {"/camera/width", "0", "/camera/width", "must be in"},
    {"/camera/height", "1e400", ".json:1:", "1e400 is out of range"},
    {"/camera/height", "8.5", "/camera/height", "integer"},
    {"/camera/eye", "[0, 0, 0]", "/camera/look_at", "must differ from eye"},
    {"/materials/white/kd/0", "-0.5", "/materials/white/kd/0", ">= 0"},
    {"/materials/white/kd/1", "1e400", ".json:1:", "1e400 is out of range"},
    {"/materials/shiny/roughness", "-1", "/materials/shiny/roughness", ">= 0"},
    {"/materials/shiny/roughness", "1e400", ".json:1:", "1e400 is out of range"},
    {"/lights/0/intensity/0", "-1", "/lights/0/intensity/0", ">= 0"},
    {"/lights/0/intensity/2", "1e400", ".json:1:", "1e400 is out of range"},
    {"/lights/0/attenuation", "[0, 0, 0]", "/lights/0/attenuation", "all zero"},
    {"/lights/1/edge_ac", "[2, 0, 0]", "/lights/1/edge_ac", "parallel or zero"},
    {"/lights/1/edge_ab", "[0, 0, 0]", "/lights/1/edge_ac", "parallel or zero"},
    {"/objects/0/transform", R"([{"scale": [0, 1, 1]}])", "/objects/0/transform/0/scale",
     "non-zero"},
    {"/objects/0/transform", R"([{"translate": [1e400, 0, 0]}])",
     ".json:1:", "1e400 is out of range"},
    {"/objects/0/transform", R"([{"rotate": {"axis": [0, 0, 0], "degrees": 10}}])",
     "/objects/0/transform/0/rotate/axis", "non-zero"},
    {"/objects/0/transform",
     R"([{"matrix": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1e400, 0], [0, 0, 0, 1]]}])",
     ".json:1:", "1e400 is out of range"},
    {"/settings", R"({"spp": 0})", "/settings/spp", ""},
    {"/settings", R"({"spp": 1e400})", ".json:1:", "1e400 is out of range"},
    {"/settings", R"({"gamma": -1})", "/settings/gamma", ""},
    // Finite numbers whose products overflow.
    {"/objects/0/transform", R"([{"scale": [1e30, 1e30, 1e30]}, {"scale": [1e30, 1e30, 1e30]}])",
     "/objects/0/transform", "not finite"},
    {"/objects/1/transform", R"([{"scale": [1e20, 1e20, 1e20]}, {"scale": [1e20, 1e20, 1e20]}])",
     "/objects/1", "not finite"},
    {"/objects/0/radius", "3e38", "/objects/0", "not finite"},
    {"/lights/1/edge_ab", "[1e20, 0, 0]", "/lights/1", "not finite"},
    {"/lights/1/radiance", "[3e38, 3e38, 3e38]", "/lights/1", "power"},
    {"/lights/0/intensity", "[3e38, 3e38, 3e38]", "/lights/0", "power"},
};

TEST(BadNumbers, JsonFormatRejectsEveryCaseWithItsPointer) {
    const auto dir = test::output_dir() / "stress";
    std::filesystem::create_directories(dir);
    int rejected = 0, index = 0;
    for (const JsonCase& c : kJsonCases) {
        nlohmann::json doc = json_base();
        doc[nlohmann::json::json_pointer(c.pointer)] = "__BAD__";
        std::string text = doc.dump();
        text.replace(text.find("\"__BAD__\""), 9, c.value);
        const auto path = dir / ("bad_" + std::to_string(index++) + ".json");
        std::ofstream(path) << text;
        const Outcome o = load(path);
        const bool ok = o.rejected && o.message.find(c.location) != std::string::npos &&
                        o.message.find(c.message) != std::string::npos;
        rejected += o.rejected;
        EXPECT_TRUE(ok) << c.pointer << " = " << c.value << ": "
                        << (o.rejected ? "rejected as: " + o.message : std::string("accepted"))
                        << "\n  expected '" << c.location << " ... " << c.message << "'";
    }
    std::printf("%d / %zu bad JSON inputs rejected\n", rejected, std::size(kJsonCases));
}

// The base scenes themselves load: the cases above fail because of their defect alone.
TEST(BadNumbers, BaseScenesLoad) {
    const auto dir = test::output_dir() / "stress";
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "good.test") << kTestBase;
    std::ofstream(dir / "good.json") << json_base().dump();
    EXPECT_FALSE(load(dir / "good.test").rejected) << load(dir / "good.test").message;
    EXPECT_FALSE(load(dir / "good.json").rejected) << load(dir / "good.json").message;
}

// ---- through the real binary ----

void expect_cli_rejects(const std::string& name, const std::string& text,
                        const std::string& location) {
    const auto scene = test::write_file(name, text);
    const auto out = test::scratch(name + ".png");
    std::filesystem::remove(out);
    const test::RunResult r = test::run_mist("render " + test::q(scene) + " -o " + test::q(out));
    std::printf("mist render %s: exit %d: %s", name.c_str(), r.exit_code, r.output.c_str());
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(location), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(BadNumbers, MistRenderExitsWithCode2AndTheLocation) {
    expect_cli_rejects("stress_nan.test", std::string(kTestBase) + "vertex nan 0 0\n",
                       "stress_nan.test:9: vertex: 'nan' is not a finite number");
    expect_cli_rejects("stress_overflow.test",
                       std::string(kTestBase) +
                           "scale 1e30 1e30 1e30\nscale 1e30 1e30 1e30\n"
                           "sphere 0 0 0 1\n",
                       "stress_overflow.test:11:");
    nlohmann::json doc = json_base();
    doc["objects"][0]["radius"] = "__BAD__";
    std::string text = doc.dump();
    text.replace(text.find("\"__BAD__\""), 9, "1e400");
    expect_cli_rejects("stress_radius.json", text, "stress_radius.json:1:");
}

}  // namespace
}  // namespace mist
