#pragma once
// The body of `POST /v1/jobs` (and `/v1/jobs:validate`): a scene, given as a mist JSON document
// ("scene") or as text in another format ("scene_text" + "scene_format": "cse168"), settings
// overrides, and job options. Parsing validates everything a render needs, so a job that was
// accepted can only fail for reasons outside the submission.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "formats/diagnostics.h"
#include "formats/scene_json.h"
#include "formats/settings.h"
#include "renderer/render_settings.h"
#include "renderer/scene/scene_desc.h"

namespace mist {

/// Server-side limits on what one job may ask for.
struct JobLimits {
    int max_dimension = 8192;           ///< image width and height
    long long max_pixels = 16'777'216;  ///< width * height
    int max_spp = 1 << 16;
    int max_depth = 64;  ///< also caps -1 (unbounded) paths
    size_t max_triangles = 5'000'000;
};

struct JobRequest {
    nlohmann::json scene;     ///< normalised mist JSON scene (a .test submission is converted)
    RenderSettings settings;  ///< effective: defaults < the scene's own < the request's
    int priority = 0;         ///< higher runs first; ties run in submission order
    std::string name;
    bool write_exr = true;
    bool write_png = true;
    SceneDesc desc;  ///< the parsed scene (not stored)

    /// What a job record stores: everything needed to run it again after a restart.
    nlohmann::json to_spec() const;
};

/// The scene of a request body: "scene" (mist JSON) or "scene_text" + "scene_format". Shared by
/// jobs and comparisons; errors (located by body pointer) are appended to `errors`.
struct RequestScene {
    nlohmann::json scene;  ///< normalised mist JSON, its "settings" removed
    SceneDesc desc;
    std::vector<SettingAssignment> settings;  ///< the scene's own settings
};
RequestScene parse_request_scene(const nlohmann::json& body, const SceneJsonOptions& options,
                                 std::vector<Diagnostic>& errors);

/// Appends an error for each of `limits` that the scene or settings exceed.
void check_job_limits(const SceneDesc& scene, const RenderSettings& settings,
                      const JobLimits& limits, std::vector<Diagnostic>& errors);

/// Parses and validates a request body. Errors are located by JSON pointer into the body
/// ("/scene/materials/glass/roughness", "/settings/spp", "/scene_text" with the line number in
/// the message). Throws InputError.
JobRequest parse_job_request(const nlohmann::json& body, const SceneJsonOptions& options,
                             const JobLimits& limits);

/// Rebuilds a request from a stored spec (to_spec()); throws InputError if it no longer parses.
JobRequest job_request_from_spec(const nlohmann::json& spec, const SceneJsonOptions& options);

}  // namespace mist
