// `mist serve [--host H] [--port P] [--data DIR] [--store URI] [--scenes DIR] [--workers N]
//  [--threads N] [--max-queue N] [--token-file F] ...`: the render server with its embedded job
// store, or a farm's coordinator (and standby) on a PostgreSQL store.
// SIGTERM / SIGINT shut it down gracefully: new work gets 503, running renders stop at their
// next tile and stay queued for the next start, then the process exits 0.
#include <pthread.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <csignal>
#include <cstdio>
#include <fstream>
#include <optional>
#include <thread>

#include "app/commands/commands.h"
#include "formats/diagnostics.h"
#include "server/http_server.h"
#include "server/store/pg_connection.h"

namespace mist::cli {
namespace {

struct ServeOptions {
    server::ServerConfig config;
    std::string token_file;
};

std::string read_token(const std::string& path) {
    std::ifstream f(path);
    if (!f) throw InputError("--token-file " + path, "cannot read file");
    std::string token;
    std::getline(f, token);
    while (!token.empty() && (token.back() == '\r' || token.back() == ' ' || token.back() == '\t'))
        token.pop_back();
    if (token.size() < 16)
        throw InputError("--token-file " + path, "the token must be at least 16 characters");
    return token;
}

int run_serve(ServeOptions& opt) {
    // Logs go to stderr; stdout carries only the "listening on" line that scripts wait for.
    spdlog::set_default_logger(spdlog::stderr_color_mt("mist"));
    spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");
    if (!opt.token_file.empty()) opt.config.token = read_token(opt.token_file);

    // Signals go to one thread that waits for them; every other thread blocks them.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);

    const std::string& uri = opt.config.store_uri;
    if (!uri.empty() && uri.rfind("postgresql://", 0) != 0 && uri.rfind("postgres://", 0) != 0)
        throw InputError("--store " + server::redact_store_uri(uri),
                         "the store is a PostgreSQL URI (postgresql://...); leave it out for the "
                         "embedded store in --data");
    if (uri.empty() && opt.config.workers == 0)
        throw InputError("--workers 0", "only a farm's serve (--store) may run without workers");
    server::Metrics metrics;
    std::optional<server::JobService> jobs_holder;
    try {
        jobs_holder.emplace(opt.config, metrics);
    } catch (const server::PgError& e) {
        throw InputError("--store " + server::redact_store_uri(uri), e.what());
    }
    server::JobService& jobs = *jobs_holder;
    server::HttpServer http(opt.config, jobs, metrics);
    const int port = http.bind();
    jobs.start();
    if (uri.empty())
        std::printf("mist: listening on http://%s:%d (data %s)\n", opt.config.host.c_str(), port,
                    opt.config.data_dir.string().c_str());
    else
        std::printf("mist: listening on http://%s:%d (store %s)\n", opt.config.host.c_str(), port,
                    server::redact_store_uri(uri).c_str());
    std::fflush(stdout);
    spdlog::info("listening on {}:{}, {} worker(s), data in {}{}", opt.config.host, port,
                 opt.config.workers, opt.config.data_dir.string(),
                 uri.empty() ? "" : ", store " + server::redact_store_uri(uri));

    std::thread waiter([&] {
        int sig = 0;
        sigwait(&signals, &sig);
        spdlog::info("signal {}: shutting down", sig);
        http.begin_shutdown();
        jobs.stop();  // running renders stop at their next tile and stay queued
        http.stop();
    });
    http.serve();
    if (!http.shutting_down()) {  // the listener failed on its own: wake the waiter
        pthread_kill(waiter.native_handle(), SIGTERM);
    }
    waiter.join();
    spdlog::info("stopped");
    return kOk;
}

}  // namespace

void add_serve_command(CLI::App& app, int& exit_code) {
    auto opt = std::make_shared<ServeOptions>();
    server::ServerConfig& c = opt->config;
    CLI::App* cmd =
        app.add_subcommand("serve", "Run the render server (HTTP API, durable job queue)");
    cmd->add_option("--host", c.host, "Address to bind (default 127.0.0.1: loopback only)");
    cmd->add_option("--port", c.port, "Port (0 = any free port, printed at start)")
        ->check(CLI::Range(0, 65535));
    cmd->add_option("--data", c.data_dir, "Folder for the job store and images (default ./var)");
    cmd->add_option("--scenes", c.scenes_dir,
                    "Folder that OBJ references in submitted scenes resolve in (default ./scenes)");
    cmd->add_option("--store", c.store_uri,
                    "A farm's PostgreSQL store (postgresql://...); default: SQLite in --data");
    cmd->add_option("--workers", c.workers,
                    "In-process workers, units rendered at once (default 1; 0 with --store: "
                    "coordinate only)")
        ->check(CLI::Range(0, 256));
    cmd->add_option("--threads", c.render_threads, "Render threads per job (default: all cores)")
        ->check(CLI::Range(0, 4096));
    cmd->add_option("--max-queue", c.max_queue, "Jobs waiting at most; more get 429 (default 1000)")
        ->check(CLI::Range(1, 1000000));
    cmd->add_option("--token-file", opt->token_file,
                    "Require 'Authorization: Bearer <token>' on /v1 (token read from this file)");
    cmd->add_option("--max-body", c.max_body_bytes,
                    "Largest request body in bytes (default 64 MiB)")
        ->check(CLI::Range(1024, 1 << 30));
    cmd->add_option("--job-time-limit", c.job_time_limit_seconds,
                    "Seconds a job may render (default 3600)")
        ->check(CLI::Range(0.1, 1e7));
    cmd->add_option("--max-event-streams", c.max_event_streams,
                    "Concurrent /events streams (default 8)")
        ->check(CLI::Range(1, 1000));
    cmd->add_option("--http-threads", c.http_threads,
                    "HTTP threads started at once (default 16; more start on demand)")
        ->check(CLI::Range(4, 1024));
    cmd->add_option("--max-connections", c.max_connections,
                    "Connections served at once, a thread each (default 256); more wait")
        ->check(CLI::Range(4, 4096));
    cmd->add_option("--http-timeout", c.http_timeout_seconds,
                    "Seconds a client may stall a read or write before it is dropped (default 10)")
        ->check(CLI::Range(1, 3600));
    cmd->add_option("--unit-samples", c.unit_sizing.target_samples,
                    "Camera samples per work unit (default 4194304: seconds of work)")
        ->check(CLI::Range(int64_t(256), int64_t(1) << 40));
    cmd->add_option("--unit-tile", c.unit_sizing.tile,
                    "Side of a work unit's tile in pixels, a multiple of 16 (default 64)")
        ->check(CLI::Range(16, 8192));
    cmd->add_option("--max-attempts", c.max_attempts,
                    "Times a unit may fail or lose its worker before its job fails (default 3)")
        ->check(CLI::Range(1, 100));
    cmd->add_option("--max-spp", c.limits.max_spp, "Largest spp a job may ask for")
        ->check(CLI::Range(1, 1 << 24));
    cmd->add_option("--max-pixels", c.limits.max_pixels, "Largest width * height a job may ask for")
        ->check(CLI::Range(1LL, 1LL << 28));
    cmd->callback([opt, &exit_code] { exit_code = run_guarded([&] { return run_serve(*opt); }); });
}

}  // namespace mist::cli
