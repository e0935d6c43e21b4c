// Regression tests for what the fuzzers of tests/fuzz found in the readers of formats/: each feeds
// the input (also kept in tests/fuzz/corpus/<target>/regression-*) and checks the located error
// or the corrected result.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "formats/cse168_format.h"
#include "formats/scene_json.h"

namespace mist {
namespace {

constexpr const char* kCamera = "camera 0 0 5 0 0 0 0 1 0 45\n";

/// The diagnostics of a .test parse that must fail.
std::vector<Diagnostic> cse168_errors(const std::string& text) {
    try {
        parse_cse168(text, "x.test");
    } catch (const InputError& e) {
        return e.diagnostics();
    }
    ADD_FAILURE() << "accepted:\n" << text;
    return {};
}

// fuzz_cse168: an output name that is not UTF-8 was accepted, and `mist convert` then failed
// with an unlocated JSON exception (the JSON writer cannot hold it).
TEST(FuzzRegressions, Cse168OutputNameMustBeUtf8) {
    for (const std::string bad : {"out\xff.png", "scene4-diffuse.p\xcdng", "\xc0\xaf.png",
                                  "\xed\xa0\x80.png", "\xf4\x90\x80\x80.png", "cut\xe2\x82"}) {
        const auto errors = cse168_errors(std::string(kCamera) + "output " + bad + "\n");
        ASSERT_EQ(errors.size(), 1u) << bad;
        EXPECT_EQ(errors[0].location, "x.test:2");
        EXPECT_EQ(errors[0].message, "output: file name is not valid UTF-8");
    }
    for (const std::string good :
         {"plain.png", "caf\xc3\xa9.png", "\xe2\x82\xac.exr", "\xf0\x9f\x98\x80.png"}) {
        const Cse168Scene s =
            parse_cse168(std::string(kCamera) + "output " + good + "\n", "x.test");
        EXPECT_EQ(s.scene.output, good);
        EXPECT_NO_THROW(scene_to_json(s.scene).dump()) << good;
    }
}

}  // namespace
}  // namespace mist
