// The real `mist serve` under load: thousands of mixed requests from many concurrent clients
// (probes, submissions, status, list, cancel, delete, image downloads and bad requests). Every
// answer is one the API promises for that request, the full queue answers 429 with Retry-After,
// no accepted job is lost, the server's memory does not grow with the number of requests, and
// /healthz keeps answering while renders use every core (its latency is printed, not asserted).
#include <gtest/gtest.h>

#include <cstdio>

#include <algorithm>
#include <atomic>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "tests/server/server_fixture.h"

namespace mist::test {
namespace {

struct Tally {
    std::mutex mutex;
    std::map<std::string, int> counts;  ///< "kind status" -> answers
    std::vector<std::string> unexpected;
    std::set<int64_t> accepted, deleted;
    int too_many = 0, too_many_without_retry_after = 0;

    void record(const std::string& kind, const Reply& r, std::initializer_list<int> allowed) {
        std::lock_guard lock(mutex);
        counts[kind + " " + std::to_string(r.status)]++;
        if (std::find(allowed.begin(), allowed.end(), r.status) == allowed.end() &&
            unexpected.size() < 20)
            unexpected.push_back(kind + ": " + r.describe());
    }
};

/// Request `i` of the mix, of kind `kind` (0..9); `own` is this client's newest accepted job.
void one_request(const MistServer& s, int kind, int i, int64_t& own, int64_t image_job, Tally& t) {
    const std::string own_path = "/v1/jobs/" + std::to_string(own);
    switch (kind) {
        case 0:
            return t.record("healthz", s.get("/healthz"), {200});
        case 1:
            return t.record("metrics", s.get("/metrics"), {200});
        case 2:
            return t.record("list", s.get("/v1/jobs?limit=20"), {200});
        case 3:
            return t.record("status", s.get("/v1/jobs/" + std::to_string(image_job)), {200});
        case 4: {
            const Reply r = s.get("/v1/jobs/" + std::to_string(image_job) +
                                  (i % 20 < 10 ? "/image.png" : "/image.exr"));
            t.record("image", r, {200});
            if (r.status == 200 && r.body.size() < 100) {
                t.record("image size", r, {});
            }
            return;
        }
        case 5: {
            json body = cornell_job(16, 16, 1 + i % 3, 1);
            body["name"] = "load-" + std::to_string(i);
            const Reply r = s.post_json("/v1/jobs", body);
            t.record("submit", r, {202, 429});
            std::lock_guard lock(t.mutex);
            if (r.status == 202) t.accepted.insert(own = job_id(r.json_body()));
            if (r.status == 429) {
                ++t.too_many;
                if (r.error_code() != "queue_full" || !r.has_header("Retry-After"))
                    ++t.too_many_without_retry_after;
            }
            return;
        }
        case 6:
            if (own == 0) return t.record("status", s.get("/healthz"), {200});
            return t.record("own status", s.get(own_path), {200, 404});
        case 7:
            if (own == 0) return t.record("metrics", s.get("/metrics"), {200});
            return t.record("cancel", s.post(own_path + ":cancel", "", ""), {200, 404, 409});
        case 8: {
            if (own == 0) return t.record("list", s.get("/v1/jobs?limit=5"), {200});
            const Reply r = s.del(own_path);
            t.record("delete", r, {204, 404, 409});
            if (r.status == 204) {
                std::lock_guard lock(t.mutex);
                t.deleted.insert(own);
            }
            return;
        }
        default:
            switch (i % 4) {
                case 0:
                    return t.record("malformed", s.post("/v1/jobs", "{\"scene\": [1,"), {400});
                case 1:
                    return t.record("unknown route", s.get("/v1/nothing/here"), {404});
                case 2:
                    return t.record("content type", s.post("/v1/jobs", "{}", "text/plain"), {415});
                default:
                    return t.record("invalid scene",
                                    s.post_json("/v1/jobs", {{"scene", {{"camera", 1}}}}), {422});
            }
    }
}

TEST(ServerLoad, MixedRequestsFromManyClientsKeepMemoryBounded) {
    MistServer server(fresh_test_dir() / "data",
                      {"--workers", "1", "--threads", "1", "--max-queue", "8"});
    server.start();
    const int64_t image_job = job_id(server.submit(cornell_job(32, 32, 4)));
    ASSERT_EQ(server.wait_finished(image_job)["status"], "succeeded");
    // The worker is busy with a long job for the first two rounds: the queue fills (429s).
    const int64_t blocker = job_id(server.submit(long_job()));
    server.wait_rendering(blocker);

    constexpr int kClients = 16, kRounds = 4, kPerRound = 1000;
    Tally tally;
    std::vector<int64_t> own(kClients, 0);
    std::vector<long> rss, hwm;
    for (int round = 0; round < kRounds; ++round) {
        if (round == 2) {
            ASSERT_EQ(server.post("/v1/jobs/" + std::to_string(blocker) + ":cancel", "", "").status,
                      200);
        }
        std::vector<std::thread> clients;
        for (int c = 0; c < kClients; ++c)
            clients.emplace_back([&, c] {
                // Each client walks through every kind, from its own starting point.
                for (int k = 0; k < kPerRound / kClients; ++k)
                    one_request(server, (k + c) % 10, round * kPerRound + k * kClients + c,
                                own[size_t(c)], image_job, tally);
            });
        for (auto& t : clients) t.join();
        rss.push_back(proc_status_value(server.pid(), "VmRSS").value_or(-1));
        hwm.push_back(proc_status_value(server.pid(), "VmHWM").value_or(-1));
        std::printf("[          ] after %d requests: VmRSS %ld KiB, VmHWM %ld KiB\n",
                    (round + 1) * kPerRound, rss.back(), hwm.back());
    }
    for (const auto& [k, n] : tally.counts) std::printf("[          ]   %-18s %d\n", k.c_str(), n);
    for (const std::string& u : tally.unexpected) ADD_FAILURE() << "unexpected answer: " << u;
    EXPECT_GT(tally.too_many, 0) << "the queue never filled";
    EXPECT_EQ(tally.too_many_without_retry_after, 0) << "429 without queue_full and Retry-After";

    // Memory does not grow with the request count: between the first and the last round (3000
    // requests, image downloads of ~20 KiB among them) RSS grows by less than 16 MiB, so a leak
    // of more than ~5 KiB a request would fail. Allocator caches make the first round the warm-up.
    // Under AddressSanitizer freed memory waits in ASan's quarantine (256 MiB by default)
    // before it is reused, so RSS grows by design there (measured: +288 MiB over 3000
    // requests); leaks are LeakSanitizer's job in that build, and the bound is checked in the
    // Release build. ThreadSanitizer's shadow memory grows too (+43 MiB measured).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    std::printf("VmRSS %ld -> %ld KiB (sanitizer build: quarantine and shadow, not asserted)\n",
                rss.front(), rss.back());
#else
    EXPECT_LT(rss.back() - rss.front(), 16 * 1024)
        << "VmRSS grew from " << rss.front() << " to " << rss.back() << " KiB";
#endif

    // Every accepted job that was not deleted is there, finished, and none failed.
    const double deadline = now_s() + 60;
    while (!server.list_all(100, "queued").empty() || !server.list_all(100, "running").empty()) {
        ASSERT_LT(now_s(), deadline) << "the queue did not drain";
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    std::map<int64_t, std::string> listed;
    for (const json& j : server.list_all(100)) listed[job_id(j)] = j["status"];
    for (int64_t id : tally.accepted) {
        if (tally.deleted.count(id)) {
            EXPECT_FALSE(listed.count(id)) << "deleted job " << id << " is listed";
            continue;
        }
        ASSERT_TRUE(listed.count(id)) << "accepted job " << id << " is lost";
        EXPECT_TRUE(listed[id] == "succeeded" || listed[id] == "canceled")
            << id << ": " << listed[id];
    }
    std::printf("[          ] %zu jobs accepted, %zu deleted, %d answered 429\n",
                tally.accepted.size(), tally.deleted.size(), tally.too_many);
    EXPECT_EQ(server.terminate(), 0);
}

TEST(ServerLoad, HealthzAnswersWhileRendersUseEveryCore) {
    MistServer server(fresh_test_dir() / "data", {"--workers", "2"});  // all cores per job
    server.start();
    auto healthz_latencies = [&](int n) {
        std::vector<double> ms;
        for (int i = 0; i < n; ++i) {
            const double t0 = now_s();
            const Reply r = server.get("/healthz", {}, 15);
            ms.push_back((now_s() - t0) * 1000);
            EXPECT_EQ(r.status, 200) << r.describe();
        }
        std::sort(ms.begin(), ms.end());
        return ms;
    };
    auto print = [](const char* what, const std::vector<double>& ms) {
        auto q = [&](double p) { return ms[std::min(ms.size() - 1, size_t(p * ms.size()))]; };
        std::printf(
            "[          ] /healthz %s: n %zu, p50 %.2f ms, p95 %.2f ms, p99 %.2f ms, "
            "max %.2f ms\n",
            what, ms.size(), q(0.5), q(0.95), q(0.99), ms.back());
    };
    print("idle", healthz_latencies(200));

    // Two workers take two units of the job at once, each on every core.
    const int64_t a = job_id(server.submit(long_job()));
    server.wait_rendering(a);
    server.metrics_when([](const PromText& m) {
        return m.value("mist_units", {{"state", "leased"}}) == 2.0;
    });
    std::atomic<bool> stop{false};
    std::atomic<int> other{0}, other_bad{0};
    std::vector<std::thread> busy;
    for (int c = 0; c < 4; ++c)
        busy.emplace_back([&, c] {
            while (!stop) {
                const Reply r =
                    c % 2 ? server.get("/v1/jobs/" + std::to_string(a)) : server.get("/metrics");
                ++other;
                other_bad += r.status != 200;
            }
        });
    const std::vector<double> loaded = healthz_latencies(300);
    stop = true;
    for (auto& t : busy) t.join();
    print("2 units on every core + 4 polling clients", loaded);
    std::printf("[          ] %d other requests meanwhile\n", other.load());
    EXPECT_EQ(other_bad, 0);
    EXPECT_EQ(server.post("/v1/jobs/" + std::to_string(a) + ":cancel", "", "").status, 200);
    EXPECT_EQ(server.terminate(), 0);
}

}  // namespace
}  // namespace mist::test
