#pragma once
// Helpers shared by the /v1/jobs and /v1/comparisons routes.
#include <httplib.h>

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "server/jobs/job.h"

namespace mist::server {

class HttpServer;

/// The id in the route's first capture; nullopt when it is 0 or does not fit (no such job).
std::optional<int64_t> route_job_id(const httplib::Request& req);
void send_not_found(httplib::Response& res, const std::string& what);
/// The request body as JSON; answers 415 / 400 itself and returns nullopt when it is not.
std::optional<nlohmann::json> json_body(const httplib::Request& req, httplib::Response& res);
/// 200 with the bytes of job `id`'s file `name` (JobService::files), or 404 when it has none.
void serve_job_file(HttpServer& s, int64_t id, const std::string& name, const std::string& type,
                    httplib::Response& res);
/// The record `id` when it is of `kind`: a comparison is not a job under /v1/jobs, and the reverse.
std::optional<JobRecord> find_job(HttpServer& s, std::optional<int64_t> id, const char* kind);
/// DELETE of a finished record and its files: 204, 404, or 409 while it has not finished.
/// `noun` ("job", "comparison") names it in the messages.
void delete_finished(HttpServer& s, int64_t id, httplib::Response& res, const std::string& noun);
/// GET of the list of records of `kind` (?status=, ?limit=, ?before=; newest first, with a
/// `next` link when the page is full), in record_list.cpp.
void list_records(HttpServer& s, const httplib::Request& req, httplib::Response& res,
                  const char* kind);
/// Server-Sent Events of one record of `kind` (route capture 1), in record_events.cpp.
void stream_events(HttpServer& s, const httplib::Request& req, httplib::Response& res,
                   const char* kind);

}  // namespace mist::server
