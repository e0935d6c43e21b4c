#include "tests/farm/support/worker_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace mist::test {
namespace {

double now_s() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

const char* mist_binary() {
    const char* binary = std::getenv("MIST_SERVE_BINARY");
    return binary && *binary ? binary : MIST_BINARY;
}

/// Every thread of `pid` is stopped (state T in /proc/PID/task/TID/stat).
bool all_threads_stopped(pid_t pid) {
    std::error_code ec;
    const std::filesystem::path tasks = "/proc/" + std::to_string(pid) + "/task";
    for (const auto& e : std::filesystem::directory_iterator(tasks, ec)) {
        std::ifstream f(e.path() / "stat");
        std::string stat;
        std::getline(f, stat);
        // pid (comm) state ...: comm may hold spaces and parentheses, the last ')' ends it.
        const size_t close = stat.rfind(')');
        if (close == std::string::npos || close + 2 >= stat.size()) continue;  // thread gone
        const char state = stat[close + 2];
        if (state != 'T' && state != 't') return false;
    }
    return !ec;
}

/// fork + exec of `argv`, stdout to a pipe (returned), stderr to `log_fd` (or the pipe).
pid_t spawn(std::vector<std::string> argv_s, int log_fd, int& stdout_fd) {
    std::vector<char*> argv;
    for (std::string& s : argv_s) argv.push_back(s.data());
    argv.push_back(nullptr);
    int out[2];
    if (pipe2(out, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
    const pid_t parent = getpid();
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error("fork failed");
    if (pid == 0) {
        prctl(PR_SET_PDEATHSIG, SIGKILL);  // if the test process dies, so does the worker
        if (getppid() != parent) _exit(127);
        dup2(out[1], 1);
        dup2(log_fd >= 0 ? log_fd : out[1], 2);
        execvp(argv[0], argv.data());
        _exit(127);
    }
    ::close(out[1]);
    stdout_fd = out[0];
    return pid;
}

}  // namespace

WorkerProcess::WorkerProcess(std::string store_uri, std::string name, std::vector<std::string> args,
                             std::filesystem::path log_dir)
    : m_uri(std::move(store_uri)),
      m_name(std::move(name)),
      m_args(std::move(args)),
      m_log(std::move(log_dir) / ("worker-" + m_name + ".log")) {}

WorkerProcess::~WorkerProcess() {
    if (m_pid > 0) {
        thaw();
        terminate(5);
    }
}

void WorkerProcess::start() {
    if (m_pid > 0) throw std::runtime_error("worker already running");
    std::filesystem::create_directories(m_log.parent_path());
    std::vector<std::string> argv = m_launcher;
    for (const std::string& a : {std::string(mist_binary()), std::string("worker"),
                                 std::string("--store"), m_uri, std::string("--name"), m_name})
        argv.push_back(a);
    argv.insert(argv.end(), m_args.begin(), m_args.end());
    const int log_fd = ::open(m_log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (log_fd < 0) throw std::runtime_error("cannot create " + m_log.string());
    int out = -1;
    m_pid = spawn(argv, log_fd, out);
    ::close(log_fd);
    std::string line;
    const double deadline = now_s() + 30;
    while (line.find("working for") == std::string::npos) {
        const double left = deadline - now_s();
        pollfd p{out, POLLIN, 0};
        if (left <= 0 || ::poll(&p, 1, int(std::min(left, 0.5) * 1000)) < 0) break;
        char buf[512];
        if (p.revents & (POLLIN | POLLHUP)) {
            const ssize_t got = ::read(out, buf, sizeof buf);
            if (got <= 0) break;
            line.append(buf, size_t(got));
        }
    }
    ::close(out);
    if (line.find("working for") == std::string::npos) {
        kill9();
        throw std::runtime_error("mist worker " + m_name + " did not start: '" + line +
                                 "'; log:\n" + log_tail());
    }
}

void WorkerProcess::reap() {
    m_pid = -1;
}

int WorkerProcess::terminate(double timeout_s) {
    if (m_pid <= 0) return -1;
    const double t0 = now_s();
    ::kill(m_pid, SIGTERM);
    int status = 0;
    while (waitpid(m_pid, &status, WNOHANG) != m_pid) {
        if (now_s() - t0 > timeout_s) {
            ::kill(m_pid, SIGKILL);
            waitpid(m_pid, &status, 0);
            reap();
            return -1;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    reap();
    if (WIFEXITED(status)) return WEXITSTATUS(status);
    if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
    return -1;
}

void WorkerProcess::kill9() {
    if (m_pid <= 0) return;
    ::kill(m_pid, SIGKILL);
    int status = 0;
    waitpid(m_pid, &status, 0);
    reap();
}

void WorkerProcess::freeze() {
    if (m_pid <= 0) return;
    ::kill(m_pid, SIGSTOP);
    // The signal stops each thread when it next runs: one busy on another core runs on a moment
    // after kill() returns.
    const double deadline = now_s() + 2;
    while (!all_threads_stopped(m_pid) && now_s() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

void WorkerProcess::thaw() {
    if (m_pid > 0) ::kill(m_pid, SIGCONT);
}

std::string WorkerProcess::log_tail(size_t max_bytes) const {
    std::ifstream f(m_log, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    std::string s = ss.str();
    return s.size() > max_bytes ? "..." + s.substr(s.size() - max_bytes) : s;
}

WorkerRun run_worker_once(const std::vector<std::string>& args, double timeout_s) {
    std::vector<std::string> argv = {mist_binary(), "worker"};
    argv.insert(argv.end(), args.begin(), args.end());
    int out = -1;
    const pid_t pid = spawn(argv, -1, out);
    WorkerRun r;
    const double deadline = now_s() + timeout_s;
    for (;;) {
        pollfd p{out, POLLIN, 0};
        const double left = deadline - now_s();
        if (left <= 0) {
            ::kill(pid, SIGKILL);
            break;
        }
        if (::poll(&p, 1, int(std::min(left, 0.5) * 1000)) <= 0) continue;
        char buf[4096];
        const ssize_t got = ::read(out, buf, sizeof buf);
        if (got <= 0) break;
        r.output.append(buf, size_t(got));
    }
    ::close(out);
    int status = 0;
    waitpid(pid, &status, 0);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return r;
}

}  // namespace mist::test
