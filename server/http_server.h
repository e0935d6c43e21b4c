#pragma once
// The HTTP side of `mist serve`: cpp-httplib set-up (bind address, thread pool, limits,
// timeouts), authentication, request logging, and the route table (routes/*.cpp).
#include <httplib.h>

#include <atomic>
#include <string>

#include "server/jobs/job_service.h"
#include "server/metrics.h"
#include "server/server_config.h"

namespace mist::server {

class HttpServer {
  public:
    HttpServer(const ServerConfig& config, JobService& jobs, Metrics& metrics);

    /// Binds; returns the port (useful with port 0). Throws std::runtime_error on failure.
    int bind();
    /// Serves until stop(); call after bind().
    void serve();
    /// Answers 503 to new work from now on, then stops the listener.
    void begin_shutdown() { m_shutting_down = true; }
    void stop() { m_http.stop(); }

    httplib::Server& http() { return m_http; }
    JobService& jobs() { return m_jobs; }
    Metrics& metrics() { return m_metrics; }
    const ServerConfig& config() const { return m_config; }
    bool shutting_down() const { return m_shutting_down; }
    std::atomic<int>& event_streams() { return m_event_streams; }

  private:
    const ServerConfig& m_config;
    JobService& m_jobs;
    Metrics& m_metrics;
    httplib::Server m_http;
    std::atomic<bool> m_shutting_down{false};
    std::atomic<int> m_event_streams{0};
    int m_listen_socket = -1;  ///< set by bind()
};

void register_job_routes(HttpServer& server);
void register_comparison_routes(HttpServer& server);
/// POST /v1/{jobs,comparisons}/{id}:cancel (also reached from the pre-routing handler, see
/// http_server.cpp); `kind` is kKindRender or kKindComparison.
void cancel_job(HttpServer& server, int64_t id, httplib::Response& res, const char* kind);
void register_health_routes(HttpServer& server);
void register_worker_routes(HttpServer& server);

/// The JSON Schemas of formats/schema/, compiled in (generated at build time).
extern const char* const kSceneSchemaJson;
extern const char* const kSettingsSchemaJson;

}  // namespace mist::server
