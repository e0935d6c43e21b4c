#pragma once
// The JSON representation of a job (GET /v1/jobs/{id} and every answer that returns a job).
#include <nlohmann/json.hpp>

#include "server/job.h"

namespace mist::server {

/// RFC 3339 UTC time with milliseconds, or null for 0.
nlohmann::json timestamp_json(double unix_seconds);

nlohmann::json job_json(const JobRecord& job);

}  // namespace mist::server
