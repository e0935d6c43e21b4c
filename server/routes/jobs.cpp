// /v1/jobs: submit, validate, list, get, cancel, delete, images, and Server-Sent Events.
#include <spdlog/spdlog.h>

#include "formats/scene_json.h"
#include "server/error_response.h"
#include "server/http_server.h"
#include "server/requests/job_request.h"
#include "server/routes/job_resource.h"
#include "server/routes/route_helpers.h"

namespace mist::server {
namespace {

using nlohmann::json;

std::optional<int64_t> job_id(const httplib::Request& req) {
    return route_job_id(req);
}

void not_found(httplib::Response& res, const std::string& what) {
    send_not_found(res, what);
}

json validation_summary(const JobRequest& r) {
    size_t triangles = 0;
    for (const MeshDesc& m : r.desc.meshes) triangles += m.triangles.size();
    return {{"valid", true},
            {"summary",
             {{"width", r.desc.camera.width},
              {"height", r.desc.camera.height},
              {"materials", r.desc.materials.size()},
              {"triangles", triangles},
              {"spheres", r.desc.spheres.size()},
              {"lights", r.desc.quad_lights.size() + r.desc.point_lights.size() +
                             r.desc.directional_lights.size()}}},
            {"settings", settings_to_json(r.settings)}};
}

void submit(HttpServer& s, const httplib::Request& req, httplib::Response& res) {
    const std::optional<json> body = json_body(req, res);
    if (!body) return;
    const std::string key = req.get_header_value("Idempotency-Key");
    if (key.size() > 200)
        return send_error(res, 400, "bad_request", "Idempotency-Key is longer than 200 characters");
    try {
        const JobService::Submitted sub = s.jobs().submit(*body, req.body, key);
        const std::string location = "/v1/jobs/" + std::to_string(sub.job.id);
        res.set_header("Location", location);
        if (sub.existed) res.set_header("Idempotent-Replayed", "true");
        std::optional<JobRecord> now = s.jobs().get(sub.job.id);
        send_json(res, 202, job_json(now.value_or(sub.job)));
    } catch (const InputError& e) {
        send_input_error(res, e);
    } catch (const QueueFull& e) {
        res.set_header("Retry-After", "10");
        send_error(res, 429, "queue_full",
                   std::string(e.what()) + " (" + std::to_string(s.config().max_queue) +
                       " jobs); retry later");
    } catch (const IdempotencyConflict& e) {
        send_error(res, 422, "idempotency_conflict", e.what());
    }
}

void image(HttpServer& s, const httplib::Request& req, httplib::Response& res) {
    const auto id = job_id(req);
    const std::optional<JobRecord> job = find_job(s, id, kKindRender);
    if (!job) return not_found(res, "job");
    const std::string file = req.matches[2].str();
    const std::string type = file.ends_with(".exr") ? "image/x-exr" : "image/png";
    if (file == "preview.png") {
        const std::optional<std::string> preview = s.jobs().files().read(*id, file);
        if (!preview)
            return send_error(res, 404, "not_ready",
                              "no preview yet: the first pass has not finished");
        res.status = 200;
        return res.set_content(*preview, type);
    }
    if (job->status != JobStatus::Succeeded)
        return send_error(res, 409, "not_ready",
                          "the job is " + std::string(to_string(job->status)) +
                              "; images exist once it has succeeded");
    serve_job_file(s, *id, file, type, res);
}

}  // namespace

void cancel_job(HttpServer& s, int64_t id, httplib::Response& res, const char* kind) {
    const bool comparison = std::string(kind) == kKindComparison;
    const char* what = comparison ? "comparison" : "job";
    if (!find_job(s, id, kind)) return not_found(res, what);
    JobRecord after;
    switch (s.jobs().cancel(id, after)) {
        case JobService::Outcome::NotFound:
            return not_found(res, what);
        case JobService::Outcome::Conflict:
            return send_error(
                res, 409, "conflict",
                "the " + std::string(what) + " already " + std::string(to_string(after.status)));
        case JobService::Outcome::Ok:
            return send_json(res, 200, comparison ? comparison_json(after) : job_json(after));
    }
}

void register_job_routes(HttpServer& s) {
    httplib::Server& http = s.http();
    http.Post("/v1/jobs:validate", [&s](const httplib::Request& req, httplib::Response& res) {
        const std::optional<json> body = json_body(req, res);
        if (!body) return;
        try {
            SceneJsonOptions options;
            options.base_dir = s.config().scenes_dir;
            send_json(res, 200,
                      validation_summary(parse_job_request(*body, options, s.config().limits)));
        } catch (const InputError& e) {
            send_input_error(res, e);
        }
    });
    http.Post("/v1/jobs",
              [&s](const httplib::Request& req, httplib::Response& res) { submit(s, req, res); });
    http.Get("/v1/jobs", [&s](const httplib::Request& req, httplib::Response& res) {
        list_records(s, req, res, kKindRender);
    });
    http.Get(R"(/v1/jobs/(\d+))", [&s](const httplib::Request& req, httplib::Response& res) {
        const std::optional<JobRecord> job = find_job(s, job_id(req), kKindRender);
        if (!job) return not_found(res, "job");
        send_json(res, 200, job_json(*job));
    });
    http.Get(R"(/v1/jobs/(\d+)/(image\.exr|image\.png|preview\.png))",
             [&s](const httplib::Request& req, httplib::Response& res) { image(s, req, res); });
    http.Get(R"(/v1/jobs/(\d+)/events)", [&s](const httplib::Request& req, httplib::Response& res) {
        stream_events(s, req, res, kKindRender);
    });
    http.Post(R"(/v1/jobs/(\d+):cancel)",
              [&s](const httplib::Request& req, httplib::Response& res) {
                  const auto id = job_id(req);
                  if (!id) return not_found(res, "job");
                  cancel_job(s, *id, res, kKindRender);
              });
    http.Delete(R"(/v1/jobs/(\d+))", [&s](const httplib::Request& req, httplib::Response& res) {
        const auto id = job_id(req);
        if (!find_job(s, id, kKindRender)) return not_found(res, "job");
        delete_finished(s, *id, res, "job");
    });
}

}  // namespace mist::server
