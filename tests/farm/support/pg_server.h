#pragma once
// A throwaway PostgreSQL server for one test: its own cluster (initdb) in a fresh folder under
// /tmp, its own Unix socket in that folder and its own TCP port, so it never meets the machine's
// cluster on 5432 or another test's server.
//
// PostgreSQL refuses to run as root: as root, the folder is given to the `postgres` system user
// and initdb, pg_ctl and so postgres run as that user (runuser -u postgres); otherwise they run
// as the current user. The binaries come from /usr/lib/postgresql/<version>/bin (the newest
// found) or `pg_config --bindir`.
//
// Authentication: trust on the Unix socket (socket_uri(), no password), scram-sha-256 over TCP
// (uri() carries the password), so that tests can exercise credentials. The server runs with
// fsync off, for speed: a commit still writes its WAL to the kernel before it returns, so it
// survives a crash of PostgreSQL (restart_immediate, kill_hard), though not one of the machine,
// which no test here causes.
//
// Helpers throw std::runtime_error, with the server log's tail, when something fails.
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace mist::test {

struct PgServerOptions {
    /// Addresses the server listens on over TCP (its listen_addresses); the first is uri()'s
    /// host. pg_hba.conf accepts scram-sha-256 from any address, so another one (in a network
    /// namespace, say) needs only to be listed here.
    std::vector<std::string> listen_addresses = {"127.0.0.1"};
    std::string database = "mist_test";  ///< made at the first start(); uri()'s dbname
};

class PgServer {
  public:
    explicit PgServer(PgServerOptions options = {});
    /// Stops the server (immediately: its data is thrown away) and removes the folder.
    ~PgServer();
    PgServer(const PgServer&) = delete;
    PgServer& operator=(const PgServer&) = delete;

    /// First call: makes the folder, runs initdb (superuser user(), password password()), starts
    /// the server on a free port (pg_ctl -w start) and creates database(). Later calls, after
    /// stop() or kill_hard(): starts the same cluster again on the same port.
    void start();
    /// pg_ctl stop -m fast: sessions are ended, the server shuts down cleanly.
    void stop();
    /// pg_ctl restart -m immediate: every backend dies without a clean shutdown (as in a crash),
    /// the server recovers from its WAL and accepts connections again before this returns.
    void restart_immediate();
    /// SIGKILL to the postmaster and every process it started; returns when all are gone.
    void kill_hard();
    bool running() const { return m_running; }

    /// postgresql://user:password@host:port/database over TCP (the password percent-encoded).
    std::string uri() const;
    /// uri() with `address` instead of the first listen address (another one of them, say).
    std::string uri_at(const std::string& address) const;
    /// The same without the password, for PGPASSWORD and password-file tests.
    std::string uri_without_password() const;
    /// Over the Unix socket in socket_dir(): postgresql:///database?host=DIR&port=PORT&user=USER.
    std::string socket_uri() const;
    int port() const { return m_port; }
    const std::string& host() const { return m_options.listen_addresses.front(); }
    const std::string& user() const { return m_user; }
    const std::string& password() const { return m_password; }
    const std::string& database() const { return m_options.database; }
    const std::filesystem::path& data_dir() const { return m_data_dir; }
    const std::filesystem::path& socket_dir() const { return m_dir; }
    /// The postmaster's process id while running.
    pid_t postmaster_pid() const;
    /// The last `max_bytes` of the server's log.
    std::string log_tail(size_t max_bytes = 4000) const;

  private:
    void init_cluster();
    void write_settings() const;
    void pg_ctl(const std::vector<std::string>& args) const;
    int run(const std::vector<std::string>& argv, std::string* output) const;

    PgServerOptions m_options;
    std::filesystem::path m_bin_dir;
    std::filesystem::path m_dir;  ///< the temp folder: socket, log, data/
    std::filesystem::path m_data_dir;
    std::filesystem::path m_log;
    std::string m_user = "mist_admin";
    std::string m_password;
    int m_port = 0;
    bool m_as_postgres = false;  ///< running as root: commands run as the postgres user
    bool m_running = false;
    bool m_initialised = false;
};

}  // namespace mist::test
