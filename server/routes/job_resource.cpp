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
    std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                  tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, millis);
    return buf;
}

nlohmann::json job_json(const JobRecord& job) {
    const std::string self = "/v1/jobs/" + std::to_string(job.id);
    const int64_t total = job.spp_total;
    const int64_t done =
        job.status == JobStatus::Succeeded ? std::max(job.spp_done, total) : job.spp_done;
    nlohmann::json links = {{"self", self},
                            {"events", self + "/events"},
                            {"cancel", self + ":cancel"},
                            {"preview.png", self + "/preview.png"}};
    const nlohmann::json outputs = job.spec.value("outputs", nlohmann::json::array());
    for (const auto& o : outputs)
        links["image." + o.get<std::string>()] = self + "/image." + o.get<std::string>();
    nlohmann::json j = {
        {"id", std::to_string(job.id)},
        {"name", job.name},
        {"status", to_string(job.status)},
        {"priority", job.priority},
        {"progress",
         {{"spp_done", done},
          {"spp_total", total},
          {"fraction", total > 0 ? std::min(1.0, double(done) / double(total)) : 0.0},
          {"units_done", job.status == JobStatus::Succeeded ? job.units_total : job.units_done},
          {"units_total", job.units_total}}},
        {"workers", job.workers},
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

nlohmann::json comparison_json(const JobRecord& job) {
    using nlohmann::json;
    const std::string self = "/v1/comparisons/" + std::to_string(job.id);
    const bool done = job.status == JobStatus::Succeeded;
    const int64_t total = job.spp_total;
    const int64_t units = done ? total : job.spp_done;
    json links = {{"self", self}, {"events", self + "/events"}, {"cancel", self + ":cancel"}};
    if (done) {
        for (const char* f : {"grid.png", "convergence.svg", "report.html", "report.json"})
            links[f] = self + "/" + f;
        if (job.stats.value("reference", json::object()).contains("images"))
            links["reference.exr"] = self + "/reference.exr";
    }
    // Per-strategy numbers from report.json (stats); before that, the names asked for.
    json strategies = json::array();
    if (done && job.stats.contains("strategies")) {
        for (const json& s : job.stats["strategies"]) {
            json entry = json::object();
            for (const char* k :
                 {"name", "spp", "seconds", "mse", "relmse", "smape", "mean_variance", "efficiency",
                  "efficiency_ratio", "consistency", "biased", "consistency_verdict"})
                entry[k] = s.value(k, json(nullptr));
            json images = json::object();
            const json files = s.value("images", json::object());  // items() of a temporary dangles
            for (const auto& [k, file] : files.items())
                images[k] = self + "/" + file.get<std::string>();
            entry["links"] = images;
            strategies.push_back(entry);
        }
    } else {
        for (const json& s : job.spec.value("strategies", json::array()))
            strategies.push_back({{"name", s.is_string() ? s : s.value("name", json(""))}});
    }
    return {
        {"id", std::to_string(job.id)},
        {"kind", job.kind},
        {"name", job.name},
        {"status", to_string(job.status)},
        {"priority", job.priority},
        // Units: samples per pixel summed over the reference and every strategy (a strategy
        // under a seconds budget counts its budget in milliseconds).
        {"progress",
         {{"done", units},
          {"total", total},
          {"fraction", total > 0 ? std::min(1.0, double(units) / double(total)) : 0.0}}},
        {"created_at", timestamp_json(job.created_at)},
        {"started_at", timestamp_json(job.started_at)},
        {"finished_at", timestamp_json(job.finished_at)},
        {"attempts", job.attempts},
        {"budget", job.spec.value("budget", json::object())},
        {"reference", job.spec.value("reference", json(nullptr))},
        {"error_estimate", done ? job.stats.value("error_estimate", json(nullptr)) : json(nullptr)},
        {"strategies", strategies},
        {"error", job.error_code.empty() || done
                      ? json(nullptr)
                      : json{{"code", job.error_code}, {"message", job.error_message}}},
        {"links", links},
    };
}

}  // namespace mist::server
