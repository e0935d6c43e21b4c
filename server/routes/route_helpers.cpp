#include "server/routes/route_helpers.h"

#include <cctype>

#include "formats/scene_json.h"
#include "server/error_response.h"
#include "server/http_server.h"

namespace mist::server {
namespace {

/// "application/json", any case, optionally with parameters ("; charset=utf-8"); not
/// "application/json-seq" or "application/jsonx".
bool is_json_media_type(const std::string& content_type) {
    std::string type = content_type.substr(0, content_type.find(';'));
    while (!type.empty() && (type.back() == ' ' || type.back() == '\t')) type.pop_back();
    for (char& c : type) c = char(std::tolower(static_cast<unsigned char>(c)));
    return type == "application/json";
}

}  // namespace

std::optional<int64_t> route_job_id(const httplib::Request& req) {
    try {
        const long long id = std::stoll(req.matches[1].str());
        return id > 0 ? std::optional<int64_t>(id) : std::nullopt;
    } catch (const std::exception&) {
        return std::nullopt;  // more digits than fit: no such job
    }
}

void send_not_found(httplib::Response& res, const std::string& what) {
    send_error(res, 404, "not_found", what + " not found");
}

std::optional<nlohmann::json> json_body(const httplib::Request& req, httplib::Response& res) {
    const std::string type = req.get_header_value("Content-Type");
    if (!is_json_media_type(type)) {
        send_error(res, 415, "unsupported_media_type",
                   "send the request body as application/json" +
                       (type.empty() ? std::string() : ", not " + type));
        return std::nullopt;
    }
    try {
        return parse_json_text(req.body, "body");
    } catch (const InputError& e) {
        send_input_error(res, e, 400, "malformed_json");
        return std::nullopt;
    }
}

void serve_job_file(HttpServer& s, int64_t id, const std::string& name, const std::string& type,
                    httplib::Response& res) {
    const std::optional<std::string> bytes = s.jobs().files().read(id, name);
    if (!bytes) return send_error(res, 404, "not_found", name + " is not available");
    res.status = 200;
    res.set_content(*bytes, type);
}

std::optional<JobRecord> find_job(HttpServer& s, std::optional<int64_t> id, const char* kind) {
    std::optional<JobRecord> job = id ? s.jobs().get(*id) : std::nullopt;
    if (job && job->kind != kind) return std::nullopt;
    return job;
}

void delete_finished(HttpServer& s, int64_t id, httplib::Response& res, const std::string& noun) {
    switch (s.jobs().remove(id)) {
        case JobService::Outcome::NotFound:
            return send_not_found(res, noun);
        case JobService::Outcome::Conflict:
            return send_error(res, 409, "conflict",
                              "the " + noun + " has not finished; cancel it first");
        case JobService::Outcome::Ok:
            res.status = 204;
            return;
    }
}

}  // namespace mist::server
