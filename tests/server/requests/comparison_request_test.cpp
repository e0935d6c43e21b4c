// Request bodies of the HTTP API: regressions the fuzzers of tests/fuzz found in their readers,
// each input also kept in tests/fuzz/corpus/job_request/regression-*.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "server/requests/comparison_request.h"

namespace mist {
namespace {

// fuzz_job_request: a comparison strategy object without "settings" was read with const
// operator[] after its "is required" error had been recorded (undefined behaviour in
// nlohmann::json; ASan reported a heap-buffer-overflow or use-after-free).
TEST(FuzzRegressions, ComparisonStrategyWithoutSettingsIsLocated) {
    const nlohmann::json body = nlohmann::json::parse(R"({
        "scene_text": "camera 0 0 5 0 0 0 0 1 0 45\n", "scene_format": "cse168",
        "strategies": [{"name": "mine"}, {"settings": {"nee": "on"}}, "mis"],
        "budget": {"spp": 1}})");
    try {
        parse_comparison_request(body, SceneJsonOptions{}, JobLimits{});
        ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
        std::vector<std::string> where;
        for (const Diagnostic& d : e.diagnostics()) where.push_back(d.location + " " + d.message);
        EXPECT_EQ(where, (std::vector<std::string>{"/strategies/0/settings is required",
                                                   "/strategies/1/name is required"}));
    }
}

}  // namespace
}  // namespace mist
