#pragma once
// Driving the real `mist serve` binary from tests: a child process on an ephemeral loopback
// port with a fresh --data folder, an HTTP client for it (cpp-httplib), raw-socket requests for
// what httplib's client will not send, a Prometheus text parser, and small scenes.
//
// Helpers throw std::runtime_error (with the server's log tail) when something does not happen
// in time; googletest reports an exception escaping a test body as that test's failure.
#include <httplib.h>
#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace mist::test {

using nlohmann::json;

/// A fresh (emptied) scratch folder for the running test: <test
/// output>/server/<Suite>.<Test>/<sub>.
std::filesystem::path fresh_test_dir(const std::string& sub = "");

/// One HTTP answer, copied out of httplib's Result so it can outlive the client.
struct Reply {
    int status = -1;    ///< -1: no answer (connection refused, reset, timed out)
    std::string error;  ///< httplib's error when status == -1
    std::string body;
    httplib::Headers headers;

    bool ok() const { return status >= 0; }
    std::string header(const std::string& name) const;
    bool has_header(const std::string& name) const { return headers.count(name) > 0; }
    /// The body as JSON; throws (with the body) when it is not JSON.
    json json_body() const;
    /// error.code of an error answer ("" when the body has none).
    std::string error_code() const;
    /// For failure messages: "status body".
    std::string describe() const;
};

struct PromText;
class PgServer;

/// The server suite runs against the embedded store, and again (ctest names `pg:...`, label
/// farm) with MIST_TEST_STORE=postgresql: each MistServer then has its own PostgreSQL server
/// and runs `mist serve --store` on it, its --data folder holding only images.
bool testing_postgresql_store();

class MistServer {
  public:
    /// `data_dir` is used as is (restarts pass the same one); `args` are extra `mist serve` flags.
    /// --port 0, --data and --scenes are always given. The binary is MIST_BINARY, or the
    /// environment's MIST_SERVE_BINARY when set.
    explicit MistServer(std::filesystem::path data_dir, std::vector<std::string> args = {});
    // (with testing_postgresql_store(), the first start() also starts its PostgreSQL server)
    ~MistServer();  ///< stops the process (SIGTERM, then SIGKILL): never leaves it behind
    MistServer(const MistServer&) = delete;
    MistServer& operator=(const MistServer&) = delete;

    /// Spawns the binary, reads "mist: listening on http://127.0.0.1:PORT" from its stdout and
    /// waits for /healthz. Throws on failure. A stopped server may be started again.
    void start();
    bool running() const { return m_pid > 0; }
    int port() const { return m_port; }
    pid_t pid() const { return m_pid; }
    const std::filesystem::path& data_dir() const { return m_data_dir; }

    /// SIGTERM and wait up to `timeout_s`. Returns the exit code, 128 + signal when a signal
    /// ended it, or -1 when it had to be SIGKILLed after the timeout.
    int terminate(double timeout_s = 10);
    /// SIGKILL and reap.
    void kill9();
    /// Seconds the last terminate() took until the process was gone.
    double last_stop_seconds() const { return m_last_stop_seconds; }

    /// --scenes for the next start() (default: the project's scenes/).
    void set_scenes_dir(std::filesystem::path dir) { m_scenes_dir = std::move(dir); }
    /// Sent with every request of this server's helpers (an Authorization header, say).
    void set_default_headers(httplib::Headers h) { m_default_headers = std::move(h); }
    /// Commands the next start() runs the binary under: `prefix` then mist's own argv (e.g.
    /// {"unshare", "-m", "--"}). Each must exec the next, so that pid() stays the server's.
    void set_launcher(std::vector<std::string> prefix) { m_launcher = std::move(prefix); }

    httplib::Client client(double read_timeout_s = 15) const;
    Reply get(const std::string& path, const httplib::Headers& headers = {},
              double timeout_s = 15) const;
    Reply post(const std::string& path, const std::string& body,
               const std::string& content_type = "application/json",
               const httplib::Headers& headers = {}) const;
    Reply post_json(const std::string& path, const json& body,
                    const httplib::Headers& headers = {}) const {
        return post(path, body.dump(), "application/json", headers);
    }
    Reply del(const std::string& path, const httplib::Headers& headers = {}) const;
    /// Sends `request` (a whole HTTP/1.1 request, headers and body) on a fresh socket and returns
    /// everything read until the server closes or `timeout_s` passes.
    /// `half_close`: shut the sending side down after the request (the end of a body without
    /// length).
    std::string raw(const std::string& request, double timeout_s = 5,
                    bool half_close = false) const;

    // ---- jobs ----
    /// POST /v1/jobs expecting 202; returns the job resource. Throws otherwise.
    json submit(const json& body, const httplib::Headers& headers = {}) const;
    json job(int64_t id) const;  ///< GET /v1/jobs/{id}, expecting 200
    /// Polls GET /v1/jobs/{id} (every 20 ms) until `pred` holds; throws after `timeout_s`.
    json wait_job(int64_t id, const std::function<bool(const json&)>& pred, double timeout_s,
                  const std::string& what) const;
    json wait_status(int64_t id, const std::string& status, double timeout_s = 30) const;
    /// Until the job is finished (succeeded, failed or canceled).
    json wait_finished(int64_t id, double timeout_s = 30) const;
    /// Until it is running and at least one pass is done.
    json wait_rendering(int64_t id, double timeout_s = 20) const;
    /// Every job, following `next` links from GET /v1/jobs?limit=`page`[&status=].
    std::vector<json> list_all(int page = 50, const std::string& status = "") const;

    /// GET /metrics body; throws unless 200.
    std::string metrics_text() const;
    /// /metrics, parsed, once `settled` holds (or after `timeout_s`: the last one). A job's final
    /// status can be visible a moment before its counters move.
    PromText metrics_when(const std::function<bool(const PromText&)>& settled,
                          double timeout_s = 3) const;
    /// The last `max_bytes` of the server's log (stderr).
    std::string log_tail(size_t max_bytes = 6000) const;

  private:
    void reap(int status);
    std::filesystem::path m_data_dir;
    std::vector<std::string> m_args;
    std::filesystem::path m_scenes_dir;
    std::vector<std::string> m_launcher;
    httplib::Headers m_default_headers;
    pid_t m_pid = -1;
    int m_stdout_fd = -1;
    int m_port = 0;
    int m_starts = 0;
    double m_last_stop_seconds = 0;
    std::filesystem::path m_log;
    std::shared_ptr<PgServer> m_pg;  ///< testing_postgresql_store() only
};

/// The numeric id of a job resource ("id" is a decimal string).
int64_t job_id(const json& job);
bool is_finished_status(const std::string& s);

// ---- scenes ----
/// scenes/cornell_box.json at `w` x `h` (its own settings removed).
json cornell_scene(int w, int h);
/// {"scene": cornell(w, h), "settings": {"spp", "max_depth"}}.
json cornell_job(int w, int h, int spp, int max_depth = 3);
/// A job that renders for a long time (64x64, 65536 spp, unbounded depth): cancel or kill it.
json long_job();
/// A .test scene: a 24x16 camera looking at a diffuse quad (0.7, 0.5, 0.3; ambient 0.05) lit by a
/// point light on the view axis; the Whitted ray tracer, `spp` samples.
std::string quad_test_scene(int spp);

/// Camera samples per second of the Cornell job on `server` (renders a short calibration job).
double measure_samples_per_second(const MistServer& server);
/// spp of a 32x32 Cornell job (max_depth 3) that takes about `seconds` at `samples_per_second`.
int spp_for_seconds(double seconds, double samples_per_second);

// ---- Prometheus text format 0.0.4 ----
struct PromSample {
    std::string name;
    std::map<std::string, std::string> labels;
    double value = 0;
};
struct PromText {
    std::vector<PromSample> samples;
    std::map<std::string, std::string> types;  ///< family -> counter | gauge | histogram | ...
    std::map<std::string, std::string> helps;
    std::vector<std::string> errors;  ///< every format violation found, with line numbers
    /// The value of the series `name{labels}`; nullopt when absent.
    std::optional<double> value(const std::string& name,
                                const std::map<std::string, std::string>& labels = {}) const;
};
/// Parses and checks the exposition (syntax, HELP/TYPE, grouping, histogram consistency).
PromText parse_prometheus(const std::string& text);

/// Server-Sent Events split into (event, data) pairs; comments skipped.
std::vector<std::pair<std::string, std::string>> parse_sse(const std::string& stream);

/// A "<field>: <n> kB" line of /proc/<pid>/status (VmRSS, VmHWM, Threads...) as a number;
/// nullopt when the process or the field is not there.
std::optional<long> proc_status_value(pid_t pid, const std::string& field);

/// Seconds since an arbitrary epoch (steady clock).
double now_s();

}  // namespace mist::test
