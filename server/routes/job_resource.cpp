#include "server/routes/job_resource.h"

#include <cmath>
#include <ctime>

namespace mist::server {

nlohmann::json timestamp_json(double t) {
    if (!(t > 0)) return nullptr;
    const auto secs = std::time_t(std::floor(t));
    const int millis = int((t - std::floor(t)) * 1000.0);
    std::tm tm{};
    gmtime_r(&secs, &tm);
    char buf[96];
    std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900, tm.tm_mon + 1,
                  tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, millis);
    return buf;
}

nlohmann::json job_json(const JobRecord& job) {
    const std::string self = "/v1/jobs/" + std::to_string(job.id);
    const int64_t total = job.spp_total;
    const int64_t done = job.status == JobStatus::Succeeded ? std::max(job.spp_done, total) : job.spp_done;
    nlohmann::json links = {{"self", self}, {"events", self + "/events"}, {"cancel", self + ":cancel"},
                            {"preview.png", self + "/preview.png"}};
    const nlohmann::json outputs = job.spec.value("outputs", nlohmann::json::array());
    for (const auto& o : outputs) links["image." + o.get<std::string>()] = self + "/image." + o.get<std::string>();
    nlohmann::json j = {
        {"id", std::to_string(job.id)},
        {"name", job.name},
        {"status", to_string(job.status)},
        {"priority", job.priority},
        {"progress", {{"spp_done", done}, {"spp_total", total},
                      {"fraction", total > 0 ? std::min(1.0, double(done) / double(total)) : 0.0}}},
        {"created_at", timestamp_json(job.created_at)},
        {"started_at", timestamp_json(job.started_at)},
        {"finished_at", timestamp_json(job.finished_at)},
        {"attempts", job.attempts},
        {"settings", job.spec.value("settings", nlohmann::json::object())},
        {"outputs", outputs},
        {"stats", job.stats},
        {"error", job.error_code.empty() || job.status == JobStatus::Succeeded
                      ? nlohmann::json(nullptr)
                      : nlohmann::json{{"code", job.error_code}, {"message", job.error_message}}},
        {"links", links},
    };
    return j;
}

}  // namespace mist::server
