// Many clients at once against the real `mist serve`: no job lost, duplicated or mixed up, and
// cancellation racing the workers never leaves a job in two states.
#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "tests/server/server_fixture.h"

namespace mist::test {
namespace {

namespace fs = std::filesystem;

TEST(ServerConcurrency, HundredJobsFromEightClientsNoneLostOrDuplicated) {
    MistServer server(fresh_test_dir() / "data", {"--workers", "2", "--threads", "1"});
    server.start();
    constexpr int kJobs = 100, kClients = 8;
    struct Submission {
        int status = -1;
        int64_t id = 0;
        std::string location, describe;
    };
    std::vector<Submission> subs(kJobs);
    std::vector<std::thread> clients;
    for (int t = 0; t < kClients; ++t)
        clients.emplace_back([&, t] {
            for (int i = t; i < kJobs; i += kClients) {
                json body = cornell_job(16, 16, 1, 1 + i % 3);
                body["name"] = "job-" + std::to_string(i);
                const Reply r = server.post_json("/v1/jobs", body);
                Submission& s = subs[size_t(i)];
                s.status = r.status;
                s.location = r.header("Location");
                s.describe = r.describe();
                if (r.status == 202) {
                    const json j = json::parse(r.body, nullptr, false);
                    if (j.is_object() && j.contains("id")) s.id = job_id(j);
                }
            }
        });
    for (auto& c : clients) c.join();

    std::map<int64_t, int> by_id;  // id -> submission index
    for (int i = 0; i < kJobs; ++i) {
        const Submission& s = subs[size_t(i)];
        ASSERT_EQ(s.status, 202) << "job " << i << ": " << s.describe;
        EXPECT_EQ(s.location, "/v1/jobs/" + std::to_string(s.id));
        EXPECT_TRUE(by_id.emplace(s.id, i).second) << "id " << s.id << " given twice";
    }
    ASSERT_EQ(by_id.size(), size_t(kJobs));

    // All of them finish, and succeed.
    const double deadline = now_s() + 90;
    std::vector<json> succeeded;
    while (now_s() < deadline) {
        succeeded = server.list_all(100, "succeeded");
        if (succeeded.size() >= size_t(kJobs)) break;
        const std::vector<json> failed = server.list_all(100, "failed");
        ASSERT_TRUE(failed.empty()) << failed.front().dump();
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    ASSERT_EQ(succeeded.size(), size_t(kJobs)) << server.log_tail();

    // Paged listing (7 a page): every job exactly once, newest first, each with its own name.
    const std::vector<json> all = server.list_all(7);
    EXPECT_EQ(all.size(), size_t(kJobs));
    std::set<int64_t> listed;
    int64_t previous = INT64_MAX;
    for (const json& j : all) {
        const int64_t id = job_id(j);
        EXPECT_TRUE(listed.insert(id).second) << "listed twice: " << id;
        EXPECT_LT(id, previous) << "not newest first";
        previous = id;
        const auto it = by_id.find(id);
        ASSERT_NE(it, by_id.end()) << "listed a job nobody submitted: " << j.dump();
        EXPECT_EQ(j["name"], "job-" + std::to_string(it->second))
            << "job " << id << " holds another request";
        EXPECT_EQ(j["status"], "succeeded");
        EXPECT_EQ(j["attempts"], 1);
        EXPECT_EQ(j["settings"]["max_depth"], 1 + it->second % 3);
    }
    EXPECT_EQ(listed.size(), size_t(kJobs));

    const PromText m = server.metrics_when([&](const PromText& p) {
        return p.value("mist_jobs_finished_total", {{"status", "succeeded"}}) == double(kJobs);
    });
    EXPECT_TRUE(m.errors.empty()) << m.errors.front();
    EXPECT_EQ(m.value("mist_jobs_submitted_total"), double(kJobs));
    EXPECT_EQ(m.value("mist_jobs_finished_total", {{"status", "succeeded"}}), double(kJobs));
    EXPECT_EQ(m.value("mist_queue_depth"), 0.0);
    EXPECT_EQ(server.terminate(), 0);
}

// A cancel that answered "canceled" must stay canceled: the worker may not pick the job up and
// run it afterwards. Submissions from other clients keep the server's state lock busy, which is
// when a worker that already popped the job waits for it.
TEST(ServerConcurrency, CanceledJobsStayCanceledUnderLoad) {
    MistServer server(fresh_test_dir() / "data", {"--workers", "8", "--threads", "1"});
    server.start();
    constexpr int kCancelers = 6, kPerCanceler = 40, kLoaders = 2;
    std::mutex mutex;
    std::map<int64_t, std::string> cancel_answer;  // id -> status in the 200 answer
    std::vector<std::string> problems;
    std::atomic<bool> stop{false};
    std::vector<std::thread> threads;
    for (int t = 0; t < kCancelers; ++t)
        threads.emplace_back([&] {
            for (int i = 0; i < kPerCanceler; ++i) {
                const Reply r = server.post_json("/v1/jobs", cornell_job(16, 16, 1));
                if (r.status != 202) {
                    std::lock_guard lock(mutex);
                    problems.push_back("POST: " + r.describe());
                    continue;
                }
                const int64_t id = job_id(r.json_body());
                const Reply c = server.post("/v1/jobs/" + std::to_string(id) + ":cancel", "", "");
                std::lock_guard lock(mutex);
                if (c.status == 200)
                    cancel_answer[id] = c.json_body().value("status", "");
                else if (c.status != 409)
                    problems.push_back("cancel: " + c.describe());
            }
        });
    for (int t = 0; t < kLoaders; ++t)
        threads.emplace_back([&] {
            for (int i = 0; i < 100 && !stop; ++i)
                server.post_json("/v1/jobs", cornell_job(16, 16, 1));
        });
    for (int t = 0; t < kCancelers; ++t) threads[size_t(t)].join();
    stop = true;
    for (size_t t = kCancelers; t < threads.size(); ++t) threads[t].join();
    for (const std::string& p : problems) ADD_FAILURE() << p;

    // Let everything settle, then compare.
    const double deadline = now_s() + 60;
    while (now_s() < deadline &&
           (!server.list_all(500, "queued").empty() || !server.list_all(500, "running").empty()))
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
    int resurrected = 0;
    std::string example;
    for (const auto& [id, answered] : cancel_answer) {
        if (answered != "canceled") continue;
        const json j = server.job(id);
        if (j["status"] != "canceled") {
            if (resurrected++ == 0) example = j.dump();
        }
    }
    EXPECT_EQ(resurrected, 0) << "jobs answered 'canceled' that then ran anyway, e.g. " << example;

    // Each job is counted in exactly one final state.
    const std::vector<json> all = server.list_all(500);
    auto finished_total = [](const PromText& p) {
        double n = 0;
        for (const char* s : {"succeeded", "failed", "canceled"})
            n += p.value("mist_jobs_finished_total", {{"status", s}}).value_or(-1);
        return n;
    };
    const PromText m = server.metrics_when(
        [&](const PromText& p) { return finished_total(p) >= double(all.size()); });
    const double finished = finished_total(m);
    EXPECT_EQ(m.value("mist_jobs_submitted_total"), double(all.size()));
    EXPECT_EQ(finished, double(all.size())) << "finished counters do not add up to the jobs";
    size_t canceled = 0;
    for (const json& j : all) canceled += j["status"] == "canceled";
    EXPECT_EQ(m.value("mist_jobs_finished_total", {{"status", "canceled"}}), double(canceled));
}

}  // namespace
}  // namespace mist::test
