#include "tests/server/server_fixture.h"
#include "tests/farm/support/pg_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "tests/support/test_paths.h"

namespace mist::test {
namespace fs = std::filesystem;

double now_s() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

namespace {

void sleep_ms(int ms) {
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
}

Reply to_reply(const httplib::Result& r) {
    Reply out;
    if (!r) {
        out.error = httplib::to_string(r.error());
        return out;
    }
    out.status = r->status;
    out.body = r->body;
    out.headers = r->headers;
    return out;
}

httplib::Headers merged(const httplib::Headers& a, const httplib::Headers& b) {
    httplib::Headers h = a;
    for (const auto& kv : b) h.insert(kv);
    return h;
}

}  // namespace

fs::path fresh_test_dir(const std::string& sub) {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::string name =
        info ? std::string(info->test_suite_name()) + "." + info->name() : "no-test";
    fs::path dir = output_dir() / "server" / name;
    if (!sub.empty()) dir /= sub;
    std::error_code ec;
    fs::remove_all(dir, ec);
    fs::create_directories(dir);
    return dir;
}

// ---------------------------------------------------------------- Reply

std::string Reply::header(const std::string& name) const {
    const auto it = headers.find(name);
    return it == headers.end() ? std::string() : it->second;
}

json Reply::json_body() const {
    json j = json::parse(body, nullptr, false);
    if (j.is_discarded()) throw std::runtime_error("answer is not JSON: " + describe());
    return j;
}

std::string Reply::error_code() const {
    const json j = json::parse(body, nullptr, false);
    if (j.is_object() && j.contains("error") && j["error"].is_object() &&
        j["error"].contains("code") && j["error"]["code"].is_string())
        return j["error"]["code"].get<std::string>();
    return "";
}

std::string Reply::describe() const {
    if (status < 0) return "no answer (" + error + ")";
    return std::to_string(status) + " " +
           (body.size() > 2000 ? body.substr(0, 2000) + "..." : body);
}

// ---------------------------------------------------------------- MistServer

bool testing_postgresql_store() {
    const char* store = std::getenv("MIST_TEST_STORE");
    return store && std::string(store) == "postgresql";
}

MistServer::MistServer(fs::path data_dir, std::vector<std::string> args)
    : m_data_dir(std::move(data_dir)),
      m_args(std::move(args)),
      m_scenes_dir(source_dir() / "scenes") {}

MistServer::~MistServer() {
    if (m_pid > 0) {
        if (::testing::Test::HasFailure())
            std::fprintf(stderr, "---- mist serve log (%s) ----\n%s\n", m_log.c_str(),
                         log_tail().c_str());
        terminate(5);
    } else if (::testing::Test::HasFailure() && !m_log.empty()) {
        std::fprintf(stderr, "---- mist serve log (%s) ----\n%s\n", m_log.c_str(),
                     log_tail().c_str());
    }
}

void MistServer::start() {
    if (m_pid > 0) throw std::runtime_error("server already running");
    fs::create_directories(m_data_dir);
    // One log per start, numbered across every server on this data folder (restarts included).
    do {
        m_log = m_data_dir.parent_path() /
                (m_data_dir.filename().string() + ".server-" + std::to_string(++m_starts) + ".log");
    } while (fs::exists(m_log));

    // MIST_SERVE_BINARY overrides the binary the tests were built for (a sanitizer build, say).
    const char* binary = std::getenv("MIST_SERVE_BINARY");
    std::vector<std::string> argv_s = {binary && *binary ? binary : MIST_BINARY,
                                       "serve",
                                       "--port",
                                       "0",
                                       "--data",
                                       m_data_dir.string(),
                                       "--scenes",
                                       m_scenes_dir.string()};
    if (testing_postgresql_store()) {
        if (!m_pg) {
            m_pg = std::make_shared<PgServer>();
            m_pg->start();
        }
        argv_s.insert(argv_s.end(), {"--store", m_pg->uri()});
    }
    argv_s.insert(argv_s.end(), m_args.begin(), m_args.end());
    argv_s.insert(argv_s.begin(), m_launcher.begin(), m_launcher.end());
    std::vector<char*> argv;
    for (std::string& s : argv_s) argv.push_back(s.data());
    argv.push_back(nullptr);

    int out[2];
    if (pipe2(out, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
    const int log_fd = ::open(m_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (log_fd < 0) throw std::runtime_error("cannot create " + m_log.string());
    const pid_t parent = getpid();
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error("fork failed");
    if (pid == 0) {
        // Only async-signal-safe calls from here to exec.
        prctl(PR_SET_PDEATHSIG, SIGKILL);  // if the test process dies, so does the server
        if (getppid() != parent) _exit(127);
        dup2(out[1], 1);
        dup2(log_fd, 2);
        execvp(argv[0], argv.data());  // a launcher is found on PATH
        _exit(127);
    }
    ::close(out[1]);
    ::close(log_fd);
    m_pid = pid;
    m_stdout_fd = out[0];

    // The first stdout line names the port.
    std::string line;
    const double deadline = now_s() + 30;
    while (line.find('\n') == std::string::npos) {
        const double left = deadline - now_s();
        if (left <= 0) {
            kill9();
            throw std::runtime_error(
                "mist serve printed no 'listening on' line within 30 s; log:\n" + log_tail());
        }
        pollfd p{m_stdout_fd, POLLIN, 0};
        const int n = ::poll(&p, 1, int(std::min(left, 0.5) * 1000));
        if (n > 0) {
            char buf[512];
            const ssize_t got = ::read(m_stdout_fd, buf, sizeof buf);
            if (got > 0)
                line.append(buf, size_t(got));
            else if (got == 0) {  // stdout closed: the process is ending
                int status = 0;
                waitpid(m_pid, &status, 0);
                reap(status);
                throw std::runtime_error("mist serve exited at start (status " +
                                         std::to_string(status) + "); stdout: '" + line +
                                         "'; log:\n" + log_tail());
            }
        }
    }
    static const std::regex listening(R"(mist: listening on http://127\.0\.0\.1:(\d+))");
    std::smatch m;
    if (!std::regex_search(line, m, listening)) {
        kill9();
        throw std::runtime_error("unexpected first stdout line: '" + line + "'");
    }
    m_port = std::stoi(m[1].str());
    if (m_port <= 0 || m_port > 65535) throw std::runtime_error("bad port in '" + line + "'");

    for (int i = 0; i < 200; ++i) {
        if (get("/healthz", {}, 2).status == 200) return;
        sleep_ms(25);
    }
    kill9();
    throw std::runtime_error("/healthz never answered 200; log:\n" + log_tail());
}

void MistServer::reap(int status) {
    (void)status;
    m_pid = -1;
    if (m_stdout_fd >= 0) ::close(m_stdout_fd);
    m_stdout_fd = -1;
}

int MistServer::terminate(double timeout_s) {
    if (m_pid <= 0) return -1;
    const double t0 = now_s();
    ::kill(m_pid, SIGTERM);
    int status = 0;
    while (true) {
        const pid_t r = waitpid(m_pid, &status, WNOHANG);
        if (r == m_pid) break;
        if (r < 0 && errno != EINTR) {
            reap(0);
            return -1;
        }
        if (now_s() - t0 > timeout_s) {
            ::kill(m_pid, SIGKILL);
            waitpid(m_pid, &status, 0);
            m_last_stop_seconds = now_s() - t0;
            reap(status);
            return -1;
        }
        sleep_ms(10);
    }
    m_last_stop_seconds = now_s() - t0;
    reap(status);
    if (WIFEXITED(status)) return WEXITSTATUS(status);
    if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
    return -1;
}

void MistServer::kill9() {
    if (m_pid <= 0) return;
    ::kill(m_pid, SIGKILL);
    int status = 0;
    waitpid(m_pid, &status, 0);
    reap(status);
}

std::string MistServer::log_tail(size_t max_bytes) const {
    std::ifstream f(m_log, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    std::string s = ss.str();
    return s.size() > max_bytes ? "..." + s.substr(s.size() - max_bytes) : s;
}

httplib::Client MistServer::client(double read_timeout_s) const {
    httplib::Client c("127.0.0.1", m_port);
    c.set_connection_timeout(5, 0);
    const auto usec = long(read_timeout_s * 1e6);
    c.set_read_timeout(usec / 1000000, usec % 1000000);
    c.set_write_timeout(10, 0);
    c.set_default_headers(m_default_headers);
    return c;
}

Reply MistServer::get(const std::string& path, const httplib::Headers& headers,
                      double timeout_s) const {
    httplib::Client c = client(timeout_s);
    return to_reply(c.Get(path, merged(m_default_headers, headers)));
}

Reply MistServer::post(const std::string& path, const std::string& body,
                       const std::string& content_type, const httplib::Headers& headers) const {
    httplib::Client c = client();
    return to_reply(c.Post(path, merged(m_default_headers, headers), body, content_type));
}

Reply MistServer::del(const std::string& path, const httplib::Headers& headers) const {
    httplib::Client c = client();
    return to_reply(c.Delete(path, merged(m_default_headers, headers)));
}

std::string MistServer::raw(const std::string& request, double timeout_s, bool half_close) const {
    const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) throw std::runtime_error("socket failed");
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(uint16_t(m_port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
        ::close(fd);
        throw std::runtime_error("connect failed");
    }
    size_t sent = 0;
    while (sent < request.size()) {
        const ssize_t n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
        if (n <= 0) break;
        sent += size_t(n);
    }
    if (half_close) ::shutdown(fd, SHUT_WR);
    std::string out;
    const double deadline = now_s() + timeout_s;
    while (now_s() < deadline) {
        pollfd p{fd, POLLIN, 0};
        if (::poll(&p, 1, 100) <= 0) continue;
        char buf[4096];
        const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
        if (n <= 0) break;
        out.append(buf, size_t(n));
    }
    ::close(fd);
    return out;
}

json MistServer::submit(const json& body, const httplib::Headers& headers) const {
    const Reply r = post_json("/v1/jobs", body, headers);
    if (r.status != 202)
        throw std::runtime_error("POST /v1/jobs: expected 202, got " + r.describe());
    return r.json_body();
}

json MistServer::job(int64_t id) const {
    const Reply r = get("/v1/jobs/" + std::to_string(id));
    if (r.status != 200)
        throw std::runtime_error("GET /v1/jobs/" + std::to_string(id) + ": " + r.describe());
    return r.json_body();
}

json MistServer::wait_job(int64_t id, const std::function<bool(const json&)>& pred,
                          double timeout_s, const std::string& what) const {
    const double deadline = now_s() + timeout_s;
    json last;
    while (true) {
        last = job(id);
        if (pred(last)) return last;
        if (now_s() > deadline) break;
        sleep_ms(20);
    }
    throw std::runtime_error("job " + std::to_string(id) + " not " + what + " within " +
                             std::to_string(timeout_s) + " s; last: " + last.dump() + "\nlog:\n" +
                             log_tail(3000));
}

json MistServer::wait_status(int64_t id, const std::string& status, double timeout_s) const {
    const json j = wait_job(
        id,
        [&](const json& j) {
            return j["status"] == status || is_finished_status(j["status"].get<std::string>());
        },
        timeout_s, status);
    if (j["status"] != status)
        throw std::runtime_error("job " + std::to_string(id) + " became " +
                                 j["status"].get<std::string>() + ", not " + status + ": " +
                                 j.dump());
    return j;
}

json MistServer::wait_finished(int64_t id, double timeout_s) const {
    return wait_job(
        id, [](const json& j) { return is_finished_status(j["status"].get<std::string>()); },
        timeout_s, "finished");
}

json MistServer::wait_rendering(int64_t id, double timeout_s) const {
    const json j = wait_job(
        id,
        [](const json& j) {
            return (j["status"] == "running" && j["progress"]["spp_done"].get<int64_t>() > 0) ||
                   is_finished_status(j["status"].get<std::string>());
        },
        timeout_s, "rendering");
    if (j["status"] != "running")
        throw std::runtime_error("job finished before it was seen rendering: " + j.dump());
    return j;
}

std::vector<json> MistServer::list_all(int page, const std::string& status) const {
    std::vector<json> out;
    std::string path =
        "/v1/jobs?limit=" + std::to_string(page) + (status.empty() ? "" : "&status=" + status);
    for (int pages = 0; pages < 10000; ++pages) {
        const Reply r = get(path);
        if (r.status != 200) throw std::runtime_error("GET " + path + ": " + r.describe());
        const json body = r.json_body();
        for (const json& j : body.at("jobs")) out.push_back(j);
        if (!body.contains("next") || body["next"].is_null()) return out;
        path = body["next"].get<std::string>();
    }
    throw std::runtime_error("GET /v1/jobs: endless `next` chain");
}

PromText MistServer::metrics_when(const std::function<bool(const PromText&)>& settled,
                                  double timeout_s) const {
    const double deadline = now_s() + timeout_s;
    while (true) {
        PromText m = parse_prometheus(metrics_text());
        if (settled(m) || now_s() > deadline) return m;
        sleep_ms(20);
    }
}

std::string MistServer::metrics_text() const {
    const Reply r = get("/metrics");
    if (r.status != 200) throw std::runtime_error("GET /metrics: " + r.describe());
    return r.body;
}

std::optional<long> proc_status_value(pid_t pid, const std::string& field) {
    std::ifstream f("/proc/" + std::to_string(pid) + "/status");
    std::string line;
    while (std::getline(f, line))
        if (line.rfind(field + ":", 0) == 0) return std::stol(line.substr(field.size() + 1));
    return std::nullopt;
}

// ---------------------------------------------------------------- jobs and scenes

int64_t job_id(const json& job) {
    if (!job.contains("id")) throw std::runtime_error("job resource without id: " + job.dump());
    const json& id = job["id"];
    if (id.is_string()) return std::stoll(id.get<std::string>());
    return id.get<int64_t>();
}

bool is_finished_status(const std::string& s) {
    return s == "succeeded" || s == "failed" || s == "canceled";
}

json cornell_scene(int w, int h) {
    std::ifstream f(source_dir() / "scenes" / "cornell_box.json");
    if (!f) throw std::runtime_error("cannot read scenes/cornell_box.json");
    json scene = json::parse(f);
    scene["camera"]["width"] = w;
    scene["camera"]["height"] = h;
    scene.erase("settings");
    scene.erase("$schema");
    return scene;
}

json cornell_job(int w, int h, int spp, int max_depth) {
    return {{"scene", cornell_scene(w, h)}, {"settings", {{"spp", spp}, {"max_depth", max_depth}}}};
}

json long_job() {
    json j = cornell_job(64, 64, 65536, -1);
    j["name"] = "long";
    return j;
}

std::string quad_test_scene(int spp) {
    return "# a diffuse quad facing the camera, lit by a point light next to the camera\n"
           "size 24 16\n"
           "camera 0 0 4 0 0 0 0 1 0 45\n"
           "integrator raytracer\n"
           "spp " +
           std::to_string(spp) +
           "\n"
           "maxdepth 2\n"
           "output quad.png\n"
           "point 0 0 3 1 1 1\n"
           "ambient 0.05 0.05 0.05\n"
           "diffuse 0.7 0.5 0.3\n"
           "specular 0 0 0\n"
           "maxverts 4\n"
           "vertex -1 -1 0\n"
           "vertex 1 -1 0\n"
           "vertex 1 1 0\n"
           "vertex -1 1 0\n"
           "tri 0 1 2\n"
           "tri 0 2 3\n";
}

double measure_samples_per_second(const MistServer& server) {
    const int spp = 64;
    json body = cornell_job(32, 32, spp);
    body["name"] = "calibration";
    const int64_t id = job_id(server.submit(body));
    const json done = server.wait_finished(id, 60);
    if (done["status"] != "succeeded")
        throw std::runtime_error("calibration job failed: " + done.dump());
    const double secs = std::max(done["stats"]["seconds"].get<double>(), 1e-4);
    return double(32 * 32 * spp) / secs;
}

int spp_for_seconds(double seconds, double samples_per_second) {
    const double spp = seconds * samples_per_second / (32.0 * 32.0);
    return int(std::clamp(spp, 16.0, 65536.0));
}

// ---------------------------------------------------------------- Prometheus

std::optional<double> PromText::value(const std::string& name,
                                      const std::map<std::string, std::string>& labels) const {
    for (const PromSample& s : samples)
        if (s.name == name && s.labels == labels) return s.value;
    return std::nullopt;
}

namespace {

bool parse_prom_value(const std::string& s, double& v) {
    if (s == "+Inf" || s == "Inf") return v = INFINITY, true;
    if (s == "-Inf") return v = -INFINITY, true;
    if (s == "NaN") return v = NAN, true;
    if (s.empty()) return false;
    char* end = nullptr;
    v = std::strtod(s.c_str(), &end);
    return end && *end == '\0' && !std::isnan(v) && !std::isinf(v);
}

std::string family_of(const std::string& name, const std::map<std::string, std::string>& types) {
    for (const char* suffix : {"_bucket", "_sum", "_count"}) {
        const std::string sfx = suffix;
        if (name.size() > sfx.size() &&
            name.compare(name.size() - sfx.size(), sfx.size(), sfx) == 0) {
            const std::string base = name.substr(0, name.size() - sfx.size());
            const auto it = types.find(base);
            if (it != types.end() && (it->second == "histogram" || it->second == "summary"))
                return base;
        }
    }
    return name;
}

}  // namespace

PromText parse_prometheus(const std::string& text) {
    PromText out;
    static const std::regex metric_name(R"([a-zA-Z_:][a-zA-Z0-9_:]*)");
    static const std::regex label_name(R"([a-zA-Z_][a-zA-Z0-9_]*)");
    static const std::set<std::string> kTypes = {"counter", "gauge", "histogram", "summary",
                                                 "untyped"};
    if (text.empty() || text.back() != '\n')
        out.errors.push_back("exposition does not end with a newline");

    std::set<std::string> seen_series;
    std::set<std::string>
        closed_families;  // families whose lines ended (a family must be contiguous)
    std::string current_family;
    std::istringstream in(text);
    std::string line;
    int lineno = 0;
    auto err = [&](const std::string& what) {
        out.errors.push_back("line " + std::to_string(lineno) + ": " + what + ": '" + line + "'");
    };
    auto enter_family = [&](const std::string& fam) {
        if (fam == current_family) return;
        if (closed_families.count(fam)) err("lines of family " + fam + " are not contiguous");
        if (!current_family.empty()) closed_families.insert(current_family);
        current_family = fam;
    };
    while (std::getline(in, line)) {
        ++lineno;
        if (line.empty()) continue;
        if (line[0] == '#') {
            std::istringstream ls(line);
            std::string hash, kind, name;
            ls >> hash >> kind >> name;
            if (hash != "#") {
                err("comment must start with '# '");
                continue;
            }
            if (kind != "HELP" && kind != "TYPE") continue;  // free comment
            if (!std::regex_match(name, metric_name)) {
                err("bad metric name in " + kind);
                continue;
            }
            enter_family(name);
            std::string rest;
            std::getline(ls, rest);
            if (!rest.empty() && rest[0] == ' ') rest.erase(0, 1);
            if (kind == "HELP") {
                if (out.helps.count(name)) err("second HELP for " + name);
                out.helps[name] = rest;
            } else {
                if (out.types.count(name)) err("second TYPE for " + name);
                if (!kTypes.count(rest)) err("unknown TYPE '" + rest + "'");
                for (const PromSample& s : out.samples)
                    if (family_of(s.name, out.types) == name || s.name == name)
                        err("TYPE after samples of " + name);
                out.types[name] = rest;
            }
            continue;
        }
        // name{labels} value [timestamp]
        PromSample s;
        size_t i = 0;
        while (i < line.size() && line[i] != '{' && line[i] != ' ') ++i;
        s.name = line.substr(0, i);
        if (!std::regex_match(s.name, metric_name)) {
            err("bad metric name");
            continue;
        }
        bool bad = false;
        if (i < line.size() && line[i] == '{') {
            ++i;
            while (!bad && i < line.size() && line[i] != '}') {
                size_t j = i;
                while (j < line.size() && line[j] != '=') ++j;
                const std::string lname = line.substr(i, j - i);
                if (!std::regex_match(lname, label_name) || j + 1 >= line.size() ||
                    line[j + 1] != '"') {
                    bad = true;
                    break;
                }
                std::string lvalue;
                size_t k = j + 2;
                for (; k < line.size() && line[k] != '"'; ++k) {
                    if (line[k] == '\\') {
                        if (k + 1 >= line.size()) break;
                        const char e = line[++k];
                        if (e == 'n')
                            lvalue += '\n';
                        else if (e == '\\' || e == '"')
                            lvalue += e;
                        else
                            bad = true;
                    } else {
                        lvalue += line[k];
                    }
                }
                if (k >= line.size()) {
                    bad = true;
                    break;
                }
                if (s.labels.count(lname)) bad = true;
                s.labels[lname] = lvalue;
                i = k + 1;
                if (i < line.size() && line[i] == ',') ++i;
            }
            if (bad || i >= line.size() || line[i] != '}') {
                err("bad label set");
                continue;
            }
            ++i;
        }
        if (i >= line.size() || line[i] != ' ') {
            err("no space before the value");
            continue;
        }
        std::istringstream vs(line.substr(i + 1));
        std::string value, timestamp, extra;
        vs >> value >> timestamp >> extra;
        if (!parse_prom_value(value, s.value)) {
            err("bad value");
            continue;
        }
        if (!extra.empty() ||
            (!timestamp.empty() && !std::regex_match(timestamp, std::regex(R"(-?\d+)")))) {
            err("trailing garbage");
            continue;
        }
        const std::string family = family_of(s.name, out.types);
        enter_family(family);
        std::string key = s.name + "{";
        for (const auto& [k, v] : s.labels) key += k + "=" + v + ",";
        if (!seen_series.insert(key).second) err("duplicate series");
        if (!out.types.count(family)) err("sample without a TYPE line for " + family);
        out.samples.push_back(std::move(s));
    }

    // Histograms: cumulative buckets ending in +Inf == _count, per label set (without le).
    for (const auto& [family, type] : out.types) {
        if (type != "histogram") continue;
        std::map<std::map<std::string, std::string>, std::vector<std::pair<double, double>>>
            buckets;
        for (const PromSample& s : out.samples) {
            if (s.name != family + "_bucket") continue;
            auto labels = s.labels;
            const auto le = labels.find("le");
            double bound = 0;
            if (le == labels.end() || !parse_prom_value(le->second, bound)) {
                out.errors.push_back(family + "_bucket without a valid le label");
                continue;
            }
            labels.erase("le");
            buckets[labels].push_back({bound, s.value});
        }
        if (buckets.empty()) out.errors.push_back("histogram " + family + " has no buckets");
        for (const auto& [labels, bs] : buckets) {
            for (size_t k = 1; k < bs.size(); ++k) {
                if (!(bs[k].first > bs[k - 1].first))
                    out.errors.push_back(family + ": le bounds not increasing");
                if (bs[k].second < bs[k - 1].second)
                    out.errors.push_back(family + ": buckets not cumulative");
            }
            const auto count = out.value(family + "_count", labels);
            const auto sum = out.value(family + "_sum", labels);
            if (!count || !sum) out.errors.push_back(family + ": _count or _sum missing");
            if (bs.empty() || !std::isinf(bs.back().first))
                out.errors.push_back(family + ": no +Inf bucket last");
            else if (count && bs.back().second != *count)
                out.errors.push_back(family + ": +Inf bucket != _count");
        }
    }
    for (const auto& [family, type] : out.types)
        if (type == "counter")
            for (const PromSample& s : out.samples)
                if (s.name == family && s.value < 0)
                    out.errors.push_back(family + " is a negative counter");
    return out;
}

std::vector<std::pair<std::string, std::string>> parse_sse(const std::string& stream) {
    std::vector<std::pair<std::string, std::string>> out;
    std::string event, data;
    bool any = false;
    std::istringstream in(stream);
    std::string line;
    while (std::getline(in, line)) {
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.empty()) {
            if (any) out.push_back({event.empty() ? "message" : event, data});
            event.clear();
            data.clear();
            any = false;
            continue;
        }
        if (line[0] == ':') continue;
        const auto colon = line.find(':');
        const std::string field = line.substr(0, colon);
        std::string value = colon == std::string::npos ? "" : line.substr(colon + 1);
        if (!value.empty() && value[0] == ' ') value.erase(0, 1);
        if (field == "event")
            event = value, any = true;
        else if (field == "data")
            data += (data.empty() ? "" : "\n") + value, any = true;
    }
    return out;
}

}  // namespace mist::test
