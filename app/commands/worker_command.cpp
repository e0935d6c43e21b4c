// `mist worker --store postgresql://... [--threads N] [--name NAME] [--health-port P]`: a
// farm worker. It needs only the database: every job there carries its scene and settings. It
// claims work units, renders them and commits their films until SIGTERM / SIGINT, which gives
// back the unit in hand (it is rendered again by someone else) and exits 0.
#include <pthread.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <httplib.h>
#include <atomic>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <mutex>
#include <thread>

#include "app/commands/commands.h"
#include "formats/diagnostics.h"
#include "server/scene_cache.h"
#include "server/store/job_store.h"
#include "server/store/pg_connection.h"
#include "server/units/unit_worker.h"

namespace mist::cli {
namespace {

struct WorkerOptions {
    std::string store;
    std::string name;
    int threads = 0;
    int health_port = -1;
    double lease_seconds = 30;
    int max_attempts = 3;
};

std::string host_name() {
    char buf[256] = {};
    return gethostname(buf, sizeof buf - 1) == 0 ? std::string(buf) : std::string("localhost");
}

int run_worker(const WorkerOptions& opt) {
    spdlog::set_default_logger(spdlog::stderr_color_mt("mist"));
    spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);

    const std::string where = server::redact_store_uri(opt.store);
    if (opt.store.rfind("postgresql://", 0) != 0 && opt.store.rfind("postgres://", 0) != 0)
        throw InputError("--store " + where,
                         "a worker needs a PostgreSQL store URI (postgresql://...)");
    std::unique_ptr<server::JobStore> store;
    try {
        store = server::open_pg_job_store(opt.store);
    } catch (const server::PgError& e) {
        throw InputError("--store " + where, e.what());
    }

    server::UnitWorkerConfig wc;
    const std::string host = host_name();
    wc.info.name = opt.name.empty() ? host + ":" + std::to_string(::getpid()) : opt.name;
    wc.info.host = host;
    wc.info.threads = opt.threads;
    wc.info.version = MIST_VERSION;
    wc.info.build = server::worker_build(MIST_VERSION);
    wc.lease_seconds = opt.lease_seconds;
    wc.max_attempts = opt.max_attempts;
    wc.render_threads = opt.threads;
    server::SceneCache scenes(4);
    server::Metrics metrics;
    server::UnitWorker worker(*store, wc, scenes, &metrics);

    std::atomic<bool> stop{false};
    std::mutex mutex;
    std::condition_variable wake;
    // A worker's own probe: alive, and ready while it can reach the store.
    httplib::Server health;
    std::thread health_thread;
    if (opt.health_port >= 0) {
        health.Get("/healthz", [](const httplib::Request&, httplib::Response& res) {
            res.set_content("{\"status\":\"ok\"}", "application/json");
        });
        health.Get("/readyz", [&](const httplib::Request&, httplib::Response& res) {
            const bool ready = !stop && store->writable();
            res.status = ready ? 200 : 503;
            res.set_content(ready ? "{\"status\":\"ready\"}" : "{\"status\":\"not ready\"}",
                            "application/json");
        });
        health.Get("/metrics", [&](const httplib::Request&, httplib::Response& res) {
            res.set_content(metrics.render_worker(), "text/plain; version=0.0.4; charset=utf-8");
        });
        const int port =
            opt.health_port == 0
                ? health.bind_to_any_port("127.0.0.1")
                : (health.bind_to_port("0.0.0.0", opt.health_port) ? opt.health_port : -1);
        if (port < 0)
            throw InputError("--health-port " + std::to_string(opt.health_port),
                             "cannot listen on this port");
        std::printf("mist worker: health on http://127.0.0.1:%d\n", port);
        health_thread = std::thread([&] { health.listen_after_bind(); });
    }
    std::printf("mist worker %s: working for %s\n", wc.info.name.c_str(), where.c_str());
    std::fflush(stdout);
    spdlog::info("worker {} ({} threads, {}) on {}", wc.info.name, opt.threads, wc.info.build,
                 where);

    std::thread waiter([&] {
        int sig = 0;
        sigwait(&signals, &sig);
        spdlog::info("signal {}: stopping; the unit in hand is given back", sig);
        {
            std::lock_guard lock(mutex);
            stop = true;
        }
        wake.notify_all();
    });
    // The stop flag also cancels the render in hand (the unit's heartbeat looks at it).
    worker.run(stop, [&](double seconds) {
        std::unique_lock lock(mutex);
        wake.wait_for(lock, std::chrono::duration<double>(seconds), [&] { return stop.load(); });
    });
    if (!stop) pthread_kill(waiter.native_handle(), SIGTERM);
    waiter.join();
    if (health_thread.joinable()) {
        health.stop();
        health_thread.join();
    }
    spdlog::info("worker {} stopped", wc.info.name);
    return kOk;
}

}  // namespace

void add_worker_command(CLI::App& app, int& exit_code) {
    auto opt = std::make_shared<WorkerOptions>();
    CLI::App* cmd =
        app.add_subcommand("worker", "Render work units of a farm's jobs (PostgreSQL store)");
    cmd->add_option("--store", opt->store, "The farm's store: a libpq URI, postgresql://...")
        ->required();
    cmd->add_option("--threads", opt->threads, "Render threads (default: all cores)")
        ->check(CLI::Range(0, 4096));
    cmd->add_option("--name", opt->name, "Name in /v1/workers (default host:pid)");
    cmd->add_option("--health-port", opt->health_port,
                    "Serve /healthz, /readyz and /metrics on this port (0 = any free port, "
                    "printed)")
        ->check(CLI::Range(0, 65535));
    cmd->add_option("--lease", opt->lease_seconds,
                    "Seconds a claimed unit is held without a heartbeat (default 30)")
        ->check(CLI::Range(0.2, 3600.0));
    cmd->add_option("--max-attempts", opt->max_attempts,
                    "Times a unit may fail before its job fails (default 3)")
        ->check(CLI::Range(1, 100));
    cmd->callback([opt, &exit_code] { exit_code = run_guarded([&] { return run_worker(*opt); }); });
}

}  // namespace mist::cli
