// /v1/comparisons: submit, list, get, events, cancel, delete, and the outputs of
// compare/comparison.h (report, grid, plot, per-strategy images). A comparison is a job record of
// kind "comparison".
#include "server/error_response.h"
#include "server/http_server.h"
#include "server/routes/job_resource.h"
#include "server/routes/route_helpers.h"

namespace mist::server {
namespace {

using nlohmann::json;

std::optional<JobRecord> find_comparison(HttpServer& s, const httplib::Request& req) {
    return find_job(s, route_job_id(req), kKindComparison);
}

void submit(HttpServer& s, const httplib::Request& req, httplib::Response& res) {
    const std::optional<json> body = json_body(req, res);
    if (!body) return;
    const std::string key = req.get_header_value("Idempotency-Key");
    if (key.size() > 200)
        return send_error(res, 400, "bad_request", "Idempotency-Key is longer than 200 characters");
    try {
        const JobService::Submitted sub = s.jobs().submit_comparison(*body, req.body, key);
        res.set_header("Location", "/v1/comparisons/" + std::to_string(sub.job.id));
        if (sub.existed) res.set_header("Idempotent-Replayed", "true");
        send_json(res, 202, comparison_json(s.jobs().get(sub.job.id).value_or(sub.job)));
    } catch (const InputError& e) {
        send_input_error(res, e);
    } catch (const QueueFull& e) {
        res.set_header("Retry-After", "10");
        send_error(res, 429, "queue_full", std::string(e.what()) + "; retry later");
    } catch (const IdempotencyConflict& e) {
        send_error(res, 422, "idempotency_conflict", e.what());
    }
}

const char* content_type(const std::string& file) {
    if (file.ends_with(".exr")) return "image/x-exr";
    if (file.ends_with(".png")) return "image/png";
    if (file.ends_with(".svg")) return "image/svg+xml";
    if (file.ends_with(".html")) return "text/html; charset=utf-8";
    return "application/json";
}

}  // namespace

void register_comparison_routes(HttpServer& s) {
    httplib::Server& http = s.http();
    http.Post("/v1/comparisons",
              [&s](const httplib::Request& req, httplib::Response& res) { submit(s, req, res); });
    http.Get("/v1/comparisons", [&s](const httplib::Request& req, httplib::Response& res) {
        list_records(s, req, res, kKindComparison);
    });
    http.Get(R"(/v1/comparisons/(\d+)/events)",
             [&s](const httplib::Request& req, httplib::Response& res) {
                 stream_events(s, req, res, kKindComparison);
             });
    http.Get(R"(/v1/comparisons/(\d+))", [&s](const httplib::Request& req, httplib::Response& res) {
        const std::optional<JobRecord> job = find_comparison(s, req);
        if (!job) return send_not_found(res, "comparison");
        send_json(res, 200, comparison_json(*job));
    });
    // Output names are [A-Za-z0-9_-] stems (strategy_file_stem) and an extension: nothing that
    // could leave the comparison's folder.
    http.Get(R"(/v1/comparisons/(\d+)/([A-Za-z0-9_-]+\.(?:png|exr|svg|html|json)))",
             [&s](const httplib::Request& req, httplib::Response& res) {
                 const std::optional<JobRecord> job = find_comparison(s, req);
                 if (!job) return send_not_found(res, "comparison");
                 if (job->status != JobStatus::Succeeded)
                     return send_error(res, 409, "not_ready",
                                       "the comparison is " + std::string(to_string(job->status)) +
                                           "; its outputs exist once it has succeeded");
                 const std::string file = req.matches[2].str();
                 serve_job_file(s, job->id, file, content_type(file), res);
             });
    http.Post(R"(/v1/comparisons/(\d+):cancel)",
              [&s](const httplib::Request& req, httplib::Response& res) {
                  const auto id = route_job_id(req);
                  if (!id) return send_not_found(res, "comparison");
                  cancel_job(s, *id, res, kKindComparison);
              });
    http.Delete(R"(/v1/comparisons/(\d+))",
                [&s](const httplib::Request& req, httplib::Response& res) {
                    const std::optional<JobRecord> job = find_comparison(s, req);
                    if (!job) return send_not_found(res, "comparison");
                    delete_finished(s, job->id, res, "comparison");
                });
}

}  // namespace mist::server
