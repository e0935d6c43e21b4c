#include "server/jobs/job.h"

namespace mist::server {

const char* to_string(JobStatus s) {
    switch (s) {
        case JobStatus::Queued:
            return "queued";
        case JobStatus::Running:
            return "running";
        case JobStatus::Succeeded:
            return "succeeded";
        case JobStatus::Failed:
            return "failed";
        case JobStatus::Canceled:
            return "canceled";
    }
    return "?";
}

std::optional<JobStatus> job_status_from_string(const std::string& s) {
    for (JobStatus st : {JobStatus::Queued, JobStatus::Running, JobStatus::Succeeded,
                         JobStatus::Failed, JobStatus::Canceled})
        if (s == to_string(st)) return st;
    return std::nullopt;
}

}  // namespace mist::server
