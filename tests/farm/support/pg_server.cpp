#include "tests/farm/support/pg_server.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <pwd.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "server/store/pg_connection.h"
#include "tests/support/process.h"

namespace mist::test {
namespace fs = std::filesystem;

namespace {

double now_s() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

// The newest /usr/lib/postgresql/<version>/bin (Debian's layout), else pg_config's.
fs::path find_bin_dir() {
    fs::path best;
    double best_version = -1;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator("/usr/lib/postgresql", ec)) {
        const fs::path bin = e.path() / "bin";
        if (!fs::exists(bin / "initdb") || !fs::exists(bin / "pg_ctl")) continue;
        const double version = std::atof(e.path().filename().c_str());
        if (version > best_version) best_version = version, best = bin;
    }
    if (!best.empty()) return best;
    RunResult r = run_command("pg_config --bindir");
    while (!r.output.empty() && std::isspace(static_cast<unsigned char>(r.output.back())))
        r.output.pop_back();
    if (r.exit_code == 0 && fs::exists(fs::path(r.output) / "initdb")) return r.output;
    throw std::runtime_error(
        "PgServer: no PostgreSQL server binaries (initdb, pg_ctl) in /usr/lib/postgresql/*/bin "
        "or pg_config --bindir: scripts/install-deps test installs them (postgresql)");
}

// A port nothing listens on now. The kernel hands out ephemeral ports in turn, so it is unlikely
// to be taken before the server binds it; start() retries with another port when it is.
int free_port() {
    const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd < 0) throw std::runtime_error("PgServer: socket: " + std::string(strerror(errno)));
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
        getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
        close(fd);
        throw std::runtime_error("PgServer: bind: " + std::string(strerror(errno)));
    }
    close(fd);
    return ntohs(a.sin_port);
}

std::string random_password() {
    static const char kChars[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789";
    std::random_device rd;
    std::string s;
    for (int i = 0; i < 24; ++i) s += kChars[rd() % (sizeof kChars - 1)];
    return s;
}

std::string percent_encode(const std::string& s) {
    static const char kHex[] = "0123456789ABCDEF";
    std::string out;
    for (unsigned char c : s) {
        if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~') {
            out += char(c);
        } else {
            out += '%';
            out += kHex[c >> 4];
            out += kHex[c & 15];
        }
    }
    return out;
}

std::string read_file(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

void append_file(const fs::path& p, const std::string& text) {
    std::ofstream out(p, std::ios::app);
    out << text;
    if (!out) throw std::runtime_error("PgServer: cannot append to " + p.string());
}

// Parent pid of `pid` from /proc/<pid>/stat ("pid (comm) state ppid ..."; comm may hold spaces).
pid_t parent_of(pid_t pid, char* state) {
    const std::string stat = read_file("/proc/" + std::to_string(pid) + "/stat");
    const size_t close = stat.rfind(')');
    if (close == std::string::npos) return -1;
    std::istringstream in(stat.substr(close + 1));
    char s = '?';
    pid_t ppid = -1;
    in >> s >> ppid;
    if (state) *state = s;
    return ppid;
}

std::vector<pid_t> children_of(pid_t parent) {
    std::vector<pid_t> out;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator("/proc", ec)) {
        const std::string name = e.path().filename();
        if (name.empty() || !std::all_of(name.begin(), name.end(), ::isdigit)) continue;
        const pid_t pid = std::stoi(name);
        if (parent_of(pid, nullptr) == parent) out.push_back(pid);
    }
    return out;
}

// Reaped, exited (a zombie someone else has to reap) or never there.
bool gone(pid_t pid) {
    if (pid <= 0) return true;  // waitpid would take any child
    int status = 0;
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) return true;
    char state = '?';
    if (parent_of(pid, &state) < 0) return true;
    return state == 'Z' && r < 0;
}

bool wait_gone(pid_t pid, double seconds) {
    const double deadline = now_s() + seconds;
    while (!gone(pid)) {
        if (now_s() > deadline) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
}

}  // namespace

PgServer::PgServer(PgServerOptions options) : m_options(std::move(options)) {
    if (m_options.listen_addresses.empty())
        throw std::runtime_error("PgServer: listen_addresses is empty");
}

PgServer::~PgServer() {
    if (m_running) {
        // The data is thrown away: no clean shutdown needed.
        try {
            const pid_t pm = postmaster_pid();
            pg_ctl({"stop", "-m", "immediate"});
            wait_gone(pm, 10);
            m_running = false;
        } catch (const std::exception&) {
        }
        try {
            kill_hard();
        } catch (const std::exception&) {
        }
    }
    std::error_code ec;
    if (!m_dir.empty()) fs::remove_all(m_dir, ec);
}

std::string PgServer::uri() const {
    return uri_at(host());
}

std::string PgServer::uri_at(const std::string& address) const {
    const std::string h = address.find(':') != std::string::npos ? "[" + address + "]" : address;
    return "postgresql://" + percent_encode(m_user) + ":" + percent_encode(m_password) + "@" + h +
           ":" + std::to_string(m_port) + "/" + percent_encode(database());
}

std::string PgServer::uri_without_password() const {
    const std::string h = host().find(':') != std::string::npos ? "[" + host() + "]" : host();
    return "postgresql://" + percent_encode(m_user) + "@" + h + ":" + std::to_string(m_port) + "/" +
           percent_encode(database());
}

std::string PgServer::socket_uri() const {
    return "postgresql:///" + percent_encode(database()) + "?host=" + percent_encode(m_dir) +
           "&port=" + std::to_string(m_port) + "&user=" + percent_encode(m_user);
}

pid_t PgServer::postmaster_pid() const {
    std::ifstream in(m_data_dir / "postmaster.pid");
    pid_t pid = -1;
    in >> pid;
    return in ? pid : -1;
}

std::string PgServer::log_tail(size_t max_bytes) const {
    const std::string log = read_file(m_log);
    return log.size() > max_bytes ? log.substr(log.size() - max_bytes) : log;
}

int PgServer::run(const std::vector<std::string>& argv, std::string* output) const {
    std::vector<std::string> full;
    if (m_as_postgres) full = {"runuser", "-u", "postgres", "--"};
    full.insert(full.end(), argv.begin(), argv.end());
    std::vector<char*> cargv;
    for (auto& a : full) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    const std::string exec_failed = "PgServer: cannot run " + full.front() + "\n";
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("PgServer: pipe failed");
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error("PgServer: fork failed");
    if (pid == 0) {
        // Only async-signal-safe calls from here to exec.
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        const int devnull = open("/dev/null", O_RDONLY);
        dup2(devnull, 0);
        dup2(fds[1], 1);
        dup2(fds[1], 2);
        close_range(3, ~0U, 0);  // none of the test's descriptors reach pg_ctl or the server
        // The postgres user may not reach the caller's working folder.
        if (chdir(m_dir.c_str()) != 0) _exit(126);
        execvp(cargv[0], cargv.data());
        (void)!write(2, exec_failed.data(), exec_failed.size());
        _exit(127);
    }
    close(fds[1]);
    std::string out;
    char buf[4096];
    ssize_t n;
    while ((n = read(fds[0], buf, sizeof buf)) > 0 || (n < 0 && errno == EINTR))
        if (n > 0) out.append(buf, size_t(n));
    close(fds[0]);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (output) *output = out;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

void PgServer::pg_ctl(const std::vector<std::string>& args) const {
    const std::string pg_ctl = m_bin_dir / "pg_ctl";
    std::vector<std::string> argv = {pg_ctl, "-D", m_data_dir, "-l", m_log, "-w", "-t", "30"};
    argv.insert(argv.end(), args.begin(), args.end());
    std::string out;
    if (run(argv, &out) != 0)
        throw std::runtime_error("PgServer: pg_ctl " + args.front() + " failed:\n" + out +
                                 "\n---- server log (tail) ----\n" + log_tail());
}

void PgServer::init_cluster() {
    m_bin_dir = find_bin_dir();
    // Under /tmp, not the build tree: a Unix socket's path must fit in 107 bytes.
    char tmpl[] = "/tmp/mist-pg.XXXXXX";
    if (!mkdtemp(tmpl))
        throw std::runtime_error("PgServer: mkdtemp: " + std::string(strerror(errno)));
    m_dir = tmpl;
    m_data_dir = m_dir / "data";
    m_log = m_dir / "server.log";
    m_password = random_password();
    m_as_postgres = geteuid() == 0;
    const fs::path pwfile = m_dir / "pwfile";
    {
        std::ofstream out(pwfile);
        out << m_password << "\n";
    }
    chmod(pwfile.c_str(), 0600);
    if (m_as_postgres) {
        const passwd* pw = getpwnam("postgres");
        if (!pw)
            throw std::runtime_error(
                "PgServer: running as root needs the postgres system user, which PostgreSQL "
                "refuses to run without (scripts/install-deps test installs postgresql)");
        for (const fs::path& p : {m_dir, pwfile})
            if (chown(p.c_str(), pw->pw_uid, pw->pw_gid) != 0)
                throw std::runtime_error("PgServer: chown " + p.string() + ": " + strerror(errno));
    }
    std::string out;
    // --no-sync: nothing here needs the new cluster on disk before it starts.
    const int rc =
        run({(m_bin_dir / "initdb").string(), "-D", m_data_dir.string(), "-U", m_user,
             "--pwfile=" + pwfile.string(), "--auth-local=trust", "--auth-host=scram-sha-256",
             "--no-locale", "--encoding=UTF8", "--no-sync", "--no-instructions"},
            &out);
    fs::remove(pwfile);
    if (rc != 0)
        throw std::runtime_error("PgServer: initdb failed (exit " + std::to_string(rc) + "):\n" +
                                 out);
    // initdb allows TCP from 127.0.0.1 and ::1 only; other listen_addresses need these.
    append_file(m_data_dir / "pg_hba.conf",
                "\n# mist PgServer: TCP from any address, with the password\n"
                "host all all 0.0.0.0/0 scram-sha-256\n"
                "host all all ::/0 scram-sha-256\n");
    // The postmaster outlives pg_ctl and would be adopted by init, which need not reap it; a
    // zombie postmaster's pid reads as running and blocks the next start. As a subreaper this
    // process adopts it and reaps it in gone().
    prctl(PR_SET_CHILD_SUBREAPER, 1);
    m_initialised = true;
}

void PgServer::write_settings() const {
    std::string listen;
    for (const std::string& a : m_options.listen_addresses)
        listen += (listen.empty() ? "" : ",") + a;
    // Appended, so that the last value of each setting (the latest port) wins.
    std::ostringstream conf;
    conf << "\n# mist PgServer (tests/farm/support/pg_server.cpp)\n"
         << "port = " << m_port << "\n"
         << "listen_addresses = '" << listen << "'\n"
         << "unix_socket_directories = '" << m_dir.string() << "'\n"
         << "fsync = off\n"
         << "shared_buffers = 16MB\n";
    append_file(m_data_dir / "postgresql.conf", conf.str());
}

void PgServer::start() {
    if (m_running) return;
    const bool first = !m_initialised;
    if (first) {
        init_cluster();
        for (int attempt = 1;; ++attempt) {
            m_port = free_port();
            write_settings();
            try {
                pg_ctl({"start"});
                break;
            } catch (const std::runtime_error&) {
                const std::string log = log_tail(2000);
                const bool port_taken = log.find("could not bind") != std::string::npos ||
                                        log.find("already in use") != std::string::npos;
                if (!port_taken || attempt == 3) throw;
            }
        }
    } else {
        pg_ctl({"start"});
    }
    m_running = true;
    if (first) {
        const std::string admin_uri = "postgresql:///postgres?host=" + percent_encode(m_dir) +
                                      "&port=" + std::to_string(m_port) +
                                      "&user=" + percent_encode(m_user);
        server::PgConnection admin = server::PgConnection::connect(admin_uri, 10);
        std::string quoted = "\"";
        for (char c : database()) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
        admin.exec("CREATE DATABASE " + quoted + "\"");
    }
}

void PgServer::stop() {
    if (!m_running) return;
    const pid_t pm = postmaster_pid();
    pg_ctl({"stop", "-m", "fast"});
    m_running = false;
    wait_gone(pm, 10);
}

void PgServer::restart_immediate() {
    if (!m_running) throw std::runtime_error("PgServer: restart_immediate while stopped");
    const pid_t old_pm = postmaster_pid();
    pg_ctl({"restart", "-m", "immediate"});
    wait_gone(old_pm, 10);  // reaps it: pg_ctl has seen it go
}

void PgServer::kill_hard() {
    if (!m_running) return;
    const pid_t pm = postmaster_pid();
    if (pm <= 0) throw std::runtime_error("PgServer: kill_hard: no postmaster.pid");
    std::vector<pid_t> all = children_of(pm);
    all.push_back(pm);
    for (pid_t p : all) kill(p, SIGKILL);
    m_running = false;
    for (pid_t p : all)
        if (!wait_gone(p, 10))
            throw std::runtime_error("PgServer: process " + std::to_string(p) +
                                     " survived SIGKILL for 10 s");
}

}  // namespace mist::test
