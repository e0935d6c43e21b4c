#pragma once
// The JSON representation of a job (GET /v1/jobs/{id} and every answer that returns a job) and of
// a comparison (GET /v1/comparisons/{id}).
#include <nlohmann/json.hpp>

#include "server/jobs/job.h"

namespace mist::server {

/// RFC 3339 UTC time with milliseconds, or null for 0.
nlohmann::json timestamp_json(double unix_seconds);

nlohmann::json job_json(const JobRecord& job);
/// GET /v1/comparisons/{id}: status, progress, per-strategy numbers (once succeeded), links.
nlohmann::json comparison_json(const JobRecord& job);

}  // namespace mist::server
