#pragma once
// A job as the server records it: a render, or a comparison (server/requests/comparison_request.h);
// both share one id sequence, one queue and the workers. States: queued -> running -> succeeded |
// failed | canceled; a job that was running when the server stopped goes back to queued on restart.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace mist::server {

enum class JobStatus : uint8_t { Queued, Running, Succeeded, Failed, Canceled };

const char* to_string(JobStatus s);
std::optional<JobStatus> job_status_from_string(const std::string& s);
inline bool is_finished(JobStatus s) {
    return s == JobStatus::Succeeded || s == JobStatus::Failed || s == JobStatus::Canceled;
}

inline constexpr const char* kKindRender = "render";
inline constexpr const char* kKindComparison = "comparison";

struct JobRecord {
    int64_t id = 0;
    std::string kind = kKindRender;  ///< kKindRender | kKindComparison
    std::string name;
    JobStatus status = JobStatus::Queued;
    int priority = 0;
    nlohmann::json spec;  ///< JobRequest / ComparisonJobRequest ::to_spec()
    std::string idempotency_key;
    std::string body_hash;  ///< of the request body, for Idempotency-Key replays
    double created_at = 0;  ///< Unix seconds
    double started_at = 0;
    double finished_at = 0;
    int attempts = 0;      ///< times it started (a restart or a lost coordinator starts it again)
    int64_t spp_done = 0;  ///< comparisons: progress units (see comparison_progress_total)
    int64_t spp_total = 0;
    int64_t pixels = 0;      ///< of the image (renders): progress is samples taken / pixels
    int64_t units_done = 0;  ///< work units (server/units/work_units.h) committed
    int64_t units_total = 0;
    std::string build;  ///< the worker build that renders it; empty until a unit is claimed
    std::vector<std::string> workers;  ///< who rendered its units (JobService::get fills it)
    nlohmann::json stats;              ///< null until finished
    std::string error_code;
    std::string error_message;
};

}  // namespace mist::server
