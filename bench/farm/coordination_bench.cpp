// mist_farm_bench STORE_URI WORKERS UNITS [FILM_BYTES]: how many units per second one store
// sustains when units render nothing. WORKERS threads, each with its own connection as a
// `mist worker` has, claim and commit UNITS units of one job with a FILM_BYTES payload (the
// film of a 64 px unit tile is 4096 x 28 = 114688 bytes, plus a 48-byte header). Prints one
// JSON line: workers, units, seconds, units_per_second, claim and commit milliseconds (mean).
#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "server/store/job_store.h"

using namespace mist::server;

int main(int argc, char** argv) {
    if (argc < 4) {
        std::fprintf(stderr, "usage: mist_farm_bench STORE_URI WORKERS UNITS [FILM_BYTES]\n");
        return 2;
    }
    const std::string uri = argv[1];
    const int workers = std::stoi(argv[2]);
    const int units = std::stoi(argv[3]);
    const size_t film_bytes = argc > 4 ? std::stoul(argv[4]) : 114736;
    const auto submit = open_pg_job_store(uri);
    JobRecord job;
    job.name = "coordination bench";
    job.spec = {{"bench", true}};
    std::vector<nlohmann::json> specs(size_t(units), nlohmann::json{{"empty", true}});
    bool existed = false;
    const int64_t id = submit->insert(job, specs, existed).id;

    std::vector<std::unique_ptr<JobStore>> stores;
    for (int w = 0; w < workers; ++w) stores.push_back(open_pg_job_store(uri));
    std::atomic<int64_t> claim_ns{0}, commit_ns{0}, done{0};
    const std::string film(film_bytes, '\x5a');
    using Clock = std::chrono::steady_clock;
    const auto ns = [](Clock::time_point a, Clock::time_point b) {
        return std::chrono::duration_cast<std::chrono::nanoseconds>(b - a).count();
    };
    const auto start = Clock::now();
    std::vector<std::thread> threads;
    for (int w = 0; w < workers; ++w)
        threads.emplace_back([&, w] {
            WorkerInfo info;
            info.name = "bench-" + std::to_string(w);
            for (;;) {
                const auto t0 = Clock::now();
                std::optional<ClaimedUnit> c = stores[size_t(w)]->claim(info, 30, 3);
                const auto t1 = Clock::now();
                if (!c) break;
                UnitOutput out;
                out.unit = c->lease.unit;
                out.film = film;
                stores[size_t(w)]->commit(c->lease, out);
                const auto t2 = Clock::now();
                claim_ns += ns(t0, t1);
                commit_ns += ns(t1, t2);
                done++;
            }
        });
    for (std::thread& t : threads) t.join();
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    const int64_t n = std::max<int64_t>(done.load(), 1);
    std::printf(
        "{\"workers\": %d, \"units\": %lld, \"film_bytes\": %zu, \"seconds\": %.3f, "
        "\"units_per_second\": %.1f, \"claim_ms\": %.3f, \"commit_ms\": %.3f}\n",
        workers, (long long)done.load(), film_bytes, seconds, double(done.load()) / seconds,
        double(claim_ns.load()) / double(n) / 1e6, double(commit_ns.load()) / double(n) / 1e6);
    submit->remove(id);
    return done.load() == units ? 0 : 1;
}
