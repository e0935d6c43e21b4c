#pragma once
// A real `mist worker` process for the farm tests: started with a store URI and flags, its log
// in a file, stopped with SIGTERM, killed with SIGKILL, frozen with SIGSTOP and thawed with
// SIGCONT. A launcher prefix runs it elsewhere (`ip netns exec NS` for a network partition).
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace mist::test {

class WorkerProcess {
  public:
    WorkerProcess(std::string store_uri, std::string name, std::vector<std::string> args,
                  std::filesystem::path log_dir);
    ~WorkerProcess();  ///< never leaves the process behind
    WorkerProcess(const WorkerProcess&) = delete;
    WorkerProcess& operator=(const WorkerProcess&) = delete;

    /// Spawns it and waits for its "working for" line. Throws on failure (with its log).
    void start();
    /// SIGTERM and wait (SIGKILL after `timeout_s`); the exit status, or 128 + signal.
    int terminate(double timeout_s = 10);
    void kill9();
    /// SIGSTOP; returns once every thread of it has stopped (or after 2 s), so that it sends
    /// nothing more after this returns.
    void freeze();
    void thaw();  ///< SIGCONT
    bool running() const { return m_pid > 0; }
    pid_t pid() const { return m_pid; }
    const std::string& name() const { return m_name; }
    void set_launcher(std::vector<std::string> prefix) { m_launcher = std::move(prefix); }
    std::string log_tail(size_t max_bytes = 6000) const;

  private:
    void reap();
    std::string m_uri, m_name;
    std::vector<std::string> m_args, m_launcher;
    std::filesystem::path m_log;
    pid_t m_pid = -1;
};

/// Runs `mist worker` with `args` to its end: exit status and everything it printed.
struct WorkerRun {
    int exit_code = -1;
    std::string output;
};
WorkerRun run_worker_once(const std::vector<std::string>& args, double timeout_s = 20);

}  // namespace mist::test
