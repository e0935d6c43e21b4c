// libFuzzer target: the bodies of POST /v1/jobs (and /v1/jobs:validate) and POST
// /v1/comparisons, parsed and validated as the server does (server/requests/job_request.h,
// server/requests/comparison_request.h) but without HTTP. Every body is tried as both. A rejected
// body must get diagnostics located by JSON pointer that the server can encode; an accepted one
// must be within the server's limits and must come back from what the job store keeps (to_spec() as
// text, then *_from_spec), or a restart would lose the job.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "formats/scene_json.h"
#include "server/requests/comparison_request.h"
#include "server/requests/job_request.h"
#include "tests/formats/scene_json_compare.h"
#include "tests/fuzz/fuzz_oracles.h"

namespace {

using nlohmann::json;

const mist::SceneJsonOptions kOptions{MIST_SOURCE_DIR "/scenes", "scene"};

/// The store keeps the spec as JSON text: encode and decode it as the store does.
json stored(const json& spec) {
    try {
        return json::parse(spec.dump());
    } catch (const json::exception& e) {
        mist::fuzz::fail("the job spec cannot be stored as JSON text: " + std::string(e.what()));
    }
}

void check_limits(const mist::SceneDesc& scene, const mist::RenderSettings& s,
                  const mist::JobLimits& limits) {
    const mist::CameraDesc& c = scene.camera;
    MIST_FUZZ_EXPECT(c.width <= limits.max_dimension && c.height <= limits.max_dimension &&
                         (long long)c.width * c.height <= limits.max_pixels,
                     "image over the limits");
    MIST_FUZZ_EXPECT(s.spp >= 1 && s.spp <= limits.max_spp, "spp over the limit");
    MIST_FUZZ_EXPECT(s.max_depth <= limits.max_depth, "max_depth over the limit");
}

void try_job(const json& body) {
    using namespace mist;
    const JobLimits limits;
    JobRequest req;
    try {
        req = parse_job_request(body, kOptions, limits);
    } catch (const InputError& e) {
        return fuzz::check_located(e, {"/"});
    }
    fuzz::check_scene(req.desc);
    check_limits(req.desc, req.settings, limits);
    try {
        const JobRequest back = job_request_from_spec(stored(req.to_spec()), kOptions);
        const auto diffs = test::scene_differences(req.desc, back.desc);
        MIST_FUZZ_EXPECT(diffs.empty(), test::join_differences(diffs));
        MIST_FUZZ_EXPECT(settings_to_json(back.settings) == settings_to_json(req.settings),
                         "settings changed through the store");
        MIST_FUZZ_EXPECT(back.priority == req.priority && back.name == req.name &&
                             back.write_exr == req.write_exr && back.write_png == req.write_png,
                         "job options changed through the store");
    } catch (const std::exception& e) {
        fuzz::fail("an accepted job does not come back from its spec: " + std::string(e.what()));
    }
}

void try_comparison(const json& body) {
    using namespace mist;
    const JobLimits limits;
    ComparisonJobRequest req;
    try {
        req = parse_comparison_request(body, kOptions, limits);
    } catch (const InputError& e) {
        return fuzz::check_located(e, {"/"});
    }
    fuzz::check_scene(req.desc);
    check_limits(req.desc, req.base, limits);
    MIST_FUZZ_EXPECT(!req.strategies.empty(), "no strategies");
    MIST_FUZZ_EXPECT((req.budget.spp > 0) != (req.budget.seconds > 0), "budget");
    try {
        const ComparisonJobRequest back =
            comparison_request_from_spec(stored(req.to_spec()), kOptions);
        const auto diffs = test::scene_differences(req.desc, back.desc);
        MIST_FUZZ_EXPECT(diffs.empty(), test::join_differences(diffs));
        MIST_FUZZ_EXPECT(settings_to_json(back.base) == settings_to_json(req.base),
                         "settings changed through the store");
        MIST_FUZZ_EXPECT(back.strategies.size() == req.strategies.size(), "strategies");
        MIST_FUZZ_EXPECT(
            back.budget.spp == req.budget.spp && back.budget.seconds == req.budget.seconds &&
                back.reference.kind == req.reference.kind &&
                back.reference.spp == req.reference.spp && back.reference_job == req.reference_job,
            "budget or reference changed through the store");
    } catch (const std::exception& e) {
        fuzz::fail("an accepted comparison does not come back from its spec: " +
                   std::string(e.what()));
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    json body;
    try {
        body = mist::parse_json_text({reinterpret_cast<const char*>(data), size}, "body");
    } catch (const mist::InputError& e) {
        mist::fuzz::check_located(e, {"body"});
        return 0;
    }
    try_job(body);
    try_comparison(body);
    return 0;
}
