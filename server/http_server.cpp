#include "server/http_server.h"

#include <spdlog/spdlog.h>
#include <sys/socket.h>

#include <regex>

#include "server/error_response.h"
#include "server/http_task_queue.h"

namespace mist::server {
namespace {

bool starts_with(const std::string& s, const char* prefix) {
    return s.rfind(prefix, 0) == 0;
}

/// Compares in time independent of where the strings differ.
bool constant_time_equal(const std::string& a, const std::string& b) {
    if (a.size() != b.size()) return false;
    unsigned char diff = 0;
    for (size_t i = 0; i < a.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
    return diff == 0;
}

const char* default_code(int status) {
    switch (status) {
        case 400:
            return "bad_request";
        case 401:
            return "unauthorized";
        case 404:
            return "not_found";
        case 405:
            return "method_not_allowed";
        case 411:
            return "length_required";
        case 408:
            return "request_timeout";
        case 413:
            return "payload_too_large";
        case 414:
            return "uri_too_long";
        case 415:
            return "unsupported_media_type";
        case 416:
            return "range_not_satisfiable";
        case 429:
            return "too_many_requests";
        case 503:
            return "unavailable";
        case 507:
            return "storage_full";
        default:
            return status >= 500 ? "internal_error" : "error";
    }
}

}  // namespace

HttpServer::HttpServer(const ServerConfig& config, JobService& jobs, Metrics& metrics)
    : m_config(config), m_jobs(jobs), m_metrics(metrics) {
    // A thread per connection, started on demand: stalled clients cannot take every thread.
    const size_t core = size_t(std::max(4, config.http_threads));
    const size_t max = std::max(core, size_t(config.max_connections));
    m_http.new_task_queue = [core, max] { return new ElasticTaskQueue(core, max); };
    m_http.set_payload_max_length(config.max_body_bytes);
    // A client that stops sending (or reading) is dropped after this long.
    m_http.set_read_timeout(config.http_timeout_seconds, 0);
    m_http.set_write_timeout(config.http_timeout_seconds, 0);
    m_http.set_keep_alive_max_count(100);

    m_http.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
        m_metrics.http_requests++;
        const bool probe =
            req.path == "/healthz" || req.path == "/readyz" || req.path == "/metrics";
        if (m_shutting_down && !probe) {
            res.set_header("Retry-After", "5");
            send_error(res, 503, "shutting_down", "the server is shutting down");
            return httplib::Server::HandlerResponse::Handled;
        }
        if (!m_config.token.empty() && starts_with(req.path, "/v1")) {
            const std::string auth = req.get_header_value("Authorization");
            if (!starts_with(auth, "Bearer ") ||
                !constant_time_equal(auth.substr(7), m_config.token)) {
                res.set_header("WWW-Authenticate", "Bearer");
                send_error(res, 401, "unauthorized",
                           auth.empty() ? "missing bearer token" : "wrong bearer token");
                return httplib::Server::HandlerResponse::Handled;
            }
        }
        // cpp-httplib enforces --max-body only through Content-Length: a chunked or unframed
        // body would be read whole into memory. Bodies must announce their length (411), except
        // that a body-less POST .../:cancel (what `curl -X POST` sends) is handled right here,
        // since httplib would otherwise wait for a body until the read timeout.
        const bool may_have_body =
            req.method == "POST" || req.method == "PUT" || req.method == "PATCH";
        if (may_have_body && !req.has_header("Content-Length")) {
            static const std::regex cancel_path(R"(/v1/(jobs|comparisons)/(\d{1,18}):cancel)");
            std::smatch m;
            if (!req.has_header("Transfer-Encoding") &&
                std::regex_match(req.path, m, cancel_path)) {
                cancel_job(*this, std::stoll(m[2].str()), res,
                           m[1] == "jobs" ? kKindRender : kKindComparison);
                return httplib::Server::HandlerResponse::Handled;
            }
            res.set_header("Connection", "close");
            send_error(res, 411, "length_required",
                       "send the request body with a Content-Length header");
            return httplib::Server::HandlerResponse::Handled;
        }
        // httplib answers a body over --max-body only after reading and discarding all of it,
        // so "Content-Length: 10^12" held a thread for as long as the client kept sending.
        // Refuse it here, before the body is read, and close the connection.
        if (req.has_header("Content-Length")) {
            const std::string length = req.get_header_value("Content-Length");
            const bool digits =
                !length.empty() && length.find_first_not_of("0123456789") == std::string::npos;
            // More than 18 digits is more than any --max-body (and than stoull can hold).
            if (!digits || length.size() > 18 || std::stoull(length) > m_config.max_body_bytes) {
                res.set_header("Connection", "close");
                if (!digits)
                    send_error(res, 400, "bad_request", "Content-Length is not a byte count");
                else
                    send_error(res, 413, "payload_too_large",
                               "request body larger than this server accepts (" +
                                   std::to_string(m_config.max_body_bytes) + " bytes)");
                return httplib::Server::HandlerResponse::Handled;
            }
        }
        return httplib::Server::HandlerResponse::Unhandled;
    });
    // Errors httplib produces itself (404 for unknown routes, 413, 400 for malformed HTTP) get the
    // API's JSON shape too.
    m_http.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
        if (!res.body.empty()) return;
        std::string message = std::string("HTTP ") + std::to_string(res.status) + " (" +
                              default_code(res.status) + ")";
        if (res.status == 404) message = "no route for " + req.method + " " + req.path;
        if (res.status == 413) message = "request body larger than this server accepts";
        send_error(res, res.status, default_code(res.status), message);
    });
    m_http.set_exception_handler(
        [](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
            std::string what = "unknown error";
            try {
                if (ep) std::rethrow_exception(ep);
            } catch (const StoreUnavailable& e) {
                // Nothing was stored; the client may retry once the disk is fixed.
                spdlog::error("{} {}: job store: {}", req.method, req.path, e.what());
                res.set_header("Retry-After", "30");
                if (e.disk_full)
                    return send_error(res, 507, "storage_full",
                                      std::string("the job store is out of space: ") + e.what());
                return send_error(res, 503, "store_unavailable",
                                  std::string("the job store cannot be written: ") + e.what());
            } catch (const std::exception& e) {
                what = e.what();
            } catch (...) {
            }
            spdlog::error("{} {}: {}", req.method, req.path, what);
            send_error(res, 500, "internal_error", "internal error: " + what);
        });
    m_http.set_logger([](const httplib::Request& req, const httplib::Response& res) {
        spdlog::info("{} {} {} {}", req.remote_addr, req.method, req.path, res.status);
    });
    register_job_routes(*this);
    register_comparison_routes(*this);
    register_health_routes(*this);
    register_worker_routes(*this);
}

int HttpServer::bind() {
    // Debian's cpp-httplib sets SO_REUSEPORT on its listening socket, which let a second
    // `mist serve` bind the same port and take half of the connections; SO_REUSEADDR alone
    // still allows a restart while old connections sit in TIME_WAIT.
    m_http.set_socket_options([this](socket_t sock) {
        const int yes = 1;
        ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
        m_listen_socket = sock;
    });
    int port = m_config.port;
    if (port == 0) {
        port = m_http.bind_to_any_port(m_config.host);
    } else if (!m_http.bind_to_port(m_config.host, port)) {
        port = -1;
    }
    if (port <= 0)
        throw std::runtime_error("cannot listen on " + m_config.host + ":" +
                                 std::to_string(m_config.port) + " (is another server on it?)");
    // httplib listens with a backlog of 5 (CPPHTTPLIB_LISTEN_BACKLOG, compiled into the
    // library): a burst of new connections overflowed it and clients waited for SYN
    // retransmits. listen(2) again on the bound socket raises it.
    if (m_listen_socket >= 0) ::listen(m_listen_socket, SOMAXCONN);
    return port;
}

void HttpServer::serve() {
    m_http.listen_after_bind();
}

}  // namespace mist::server
