#pragma once
// The body of `POST /v1/comparisons`: a scene (as for jobs: "scene", or "scene_text" +
// "scene_format"), base "settings", "strategies" (preset names and/or {"name", "settings"}),
// a "budget" ({"spp": N} or {"seconds": T}) and an optional "reference" ({"spp": N[,
// "strategy": preset]} rendered, MIS by default, or {"job": "<id>"}: a render job's image.exr).
// Errors are located by JSON pointer into the body ("/strategies/2", "/budget").
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "compare/comparison.h"
#include "server/requests/job_request.h"

namespace mist {

struct ComparisonJobRequest {
    nlohmann::json scene;            ///< normalised mist JSON scene
    SceneDesc desc;                  ///< parsed (not stored)
    RenderSettings base;             ///< defaults < the scene's own < the request's "settings"
    nlohmann::json strategies_json;  ///< as given (validated): names and {"name", "settings"}
    std::vector<Strategy> strategies;
    ComparisonBudget budget;
    ReferenceSpec reference;    ///< Render, or None; a job reference is `reference_job`
    int64_t reference_job = 0;  ///< > 0: the reference is that render job's image.exr
    int priority = 0;
    std::string name;

    /// What the job record stores; comparison_request_from_spec() reads it back.
    nlohmann::json to_spec() const;
    /// The ComparisonRequest for run_comparison (a job reference needs its file set by the caller).
    ComparisonRequest to_comparison() const;
};

/// Parses and validates a request body. Throws InputError.
ComparisonJobRequest parse_comparison_request(const nlohmann::json& body,
                                              const SceneJsonOptions& options,
                                              const JobLimits& limits);

/// Rebuilds a request from a stored spec; throws InputError if it no longer parses.
ComparisonJobRequest comparison_request_from_spec(const nlohmann::json& spec,
                                                  const SceneJsonOptions& options);

}  // namespace mist
