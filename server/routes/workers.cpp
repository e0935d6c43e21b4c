// GET /v1/workers: every worker the store has seen (this server's threads and `mist worker`
// processes), what each renders now, and its counts.
#include "server/error_response.h"
#include "server/http_server.h"
#include "server/jobs/job_service.h"
#include "server/routes/job_resource.h"

namespace mist::server {

void register_worker_routes(HttpServer& s) {
    s.http().Get("/v1/workers", [&s](const httplib::Request&, httplib::Response& res) {
        const double now = unix_now();
        nlohmann::json list = nlohmann::json::array();
        for (const WorkerRecord& w : s.jobs().workers()) {
            nlohmann::json current = nullptr;
            if (const size_t slash = w.current.find('/'); slash != std::string::npos)
                current = {{"job", w.current.substr(0, slash)},
                           {"unit", std::stoi(w.current.substr(slash + 1))}};
            list.push_back({{"name", w.info.name},
                            {"host", w.info.host},
                            {"threads", w.info.threads},
                            {"version", w.info.version},
                            {"build", w.info.build},
                            {"current_unit", current},
                            {"started_at", timestamp_json(w.started_at)},
                            {"last_heartbeat", timestamp_json(w.last_seen)},
                            {"seconds_since_heartbeat", now - w.last_seen},
                            {"units_done", w.counts.units_done},
                            {"failures", w.counts.failures},
                            {"lease_expirations", w.counts.lease_expirations},
                            {"commits_refused", w.counts.commits_refused},
                            {"leases_lost", w.counts.leases_lost}});
        }
        send_json(res, 200, {{"workers", list}});
    });
}

}  // namespace mist::server
