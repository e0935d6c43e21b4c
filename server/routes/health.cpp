// /healthz (alive), /readyz (store writable, workers running), /metrics (Prometheus), /v1/schema.
#include "server/error_response.h"
#include "server/http_server.h"

namespace mist::server {

void register_health_routes(HttpServer& s) {
    httplib::Server& http = s.http();
    http.Get("/healthz", [](const httplib::Request&, httplib::Response& res) {
        send_json(res, 200, {{"status", "ok"}});
    });
    http.Get("/readyz", [&s](const httplib::Request&, httplib::Response& res) {
        const bool ready = !s.shutting_down() && s.jobs().ready();
        send_json(res, ready ? 200 : 503,
                  {{"status", ready ? "ready" : "not ready"}, {"role", s.jobs().role()}});
    });
    http.Get("/metrics", [&s](const httplib::Request&, httplib::Response& res) {
        res.status = 200;
        res.set_content(s.metrics().render(s.jobs().gauges(size_t(s.event_streams().load()))),
                        "text/plain; version=0.0.4; charset=utf-8");
    });
    http.Get("/v1/schema", [](const httplib::Request&, httplib::Response& res) {
        send_json(res, 200,
                  {{"scene", nlohmann::json::parse(kSceneSchemaJson)},
                   {"settings", nlohmann::json::parse(kSettingsSchemaJson)}});
    });
}

}  // namespace mist::server
