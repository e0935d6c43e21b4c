// Durability of the real `mist serve`: kill -9 with jobs queued and running, SIGTERM with a job
// running; after a restart on the same --data every accepted job finishes, finished results are
// intact and ids are never reused.
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <mutex>
#include <set>
#include <thread>

#include <sys/wait.h>

#include "renderer/film/image_io.h"
#include "tests/server/server_fixture.h"

namespace mist::test {
namespace {

namespace fs = std::filesystem;

int samples_channel_min(const MistServer& server, int64_t id, const fs::path& file) {
    const Reply r = server.get("/v1/jobs/" + std::to_string(id) + "/image.exr");
    if (r.status != 200) throw std::runtime_error("image.exr: " + r.describe());
    std::ofstream(file, std::ios::binary) << r.body;
    const ImageData img = read_image(file);
    const int s = img.channel_index("samples");
    if (s < 0) throw std::runtime_error("no samples channel");
    float lo = 1e30f;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) lo = std::min(lo, img.at(x, y, s));
    return int(lo);
}

TEST(ServerDurability, KillNineWithJobsQueuedAndRunningLosesNothing) {
    if (testing_postgresql_store())
        GTEST_SKIP()
            << "the embedded store's restart recovery and folder lock; on a farm, tests/farm/";
    const fs::path dir = fresh_test_dir();
    const std::vector<std::string> args = {"--workers", "1", "--threads", "1"};
    MistServer first(dir / "data", args);
    first.start();

    // A finished job before the crash (it also measures the render speed).
    const double sps = measure_samples_per_second(first);
    const std::vector<json> before = first.list_all();
    ASSERT_EQ(before.size(), 1u);
    const int64_t finished = job_id(before[0]);
    const json finished_before = first.job(finished);
    const Reply exr_before = first.get("/v1/jobs/" + std::to_string(finished) + "/image.exr");
    ASSERT_EQ(exr_before.status, 200);

    // One job running (a few seconds of work), three waiting behind it.
    const int spp = spp_for_seconds(2.5, sps);
    json medium = cornell_job(32, 32, spp);
    medium["name"] = "medium";
    const int64_t running = job_id(first.submit(medium));
    first.wait_rendering(running);
    std::vector<int64_t> queued;
    for (int i = 0; i < 3; ++i) {
        json tiny = cornell_job(16, 16, 2 + i);
        tiny["name"] = "tiny-" + std::to_string(i);
        queued.push_back(job_id(first.submit(tiny)));
    }
    // The last one was acknowledged just now: 202 means on disk.
    const json r = first.job(running);
    ASSERT_EQ(r["status"], "running") << "the medium job ended before the crash: " << r.dump();
    for (int64_t id : {queued[0], queued[1]}) EXPECT_EQ(first.job(id)["status"], "queued");
    first.kill9();
    EXPECT_FALSE(first.running());

    MistServer second(dir / "data", args);
    second.start();
    // Right after the restart every job is still known.
    EXPECT_EQ(second.list_all().size(), 5u);
    const json m = second.wait_status(running, "succeeded", 120);
    EXPECT_EQ(m["attempts"], 2) << "the interrupted job runs again";
    EXPECT_EQ(m["progress"]["spp_done"], spp);
    EXPECT_EQ(m["stats"]["spp"], spp);
    EXPECT_EQ(samples_channel_min(second, running, dir / "medium.exr"), spp)
        << "the re-run starts from scratch: every pixel has exactly spp samples";
    for (size_t i = 0; i < queued.size(); ++i) {
        const json q = second.wait_status(queued[i], "succeeded", 60);
        EXPECT_EQ(q["attempts"], 1);
        EXPECT_EQ(q["name"], "tiny-" + std::to_string(i));
        EXPECT_EQ(q["progress"]["spp_done"], 2 + int(i));
    }

    // The result finished before the crash is untouched.
    const json finished_after = second.job(finished);
    EXPECT_EQ(finished_after, finished_before);
    const Reply exr_after = second.get("/v1/jobs/" + std::to_string(finished) + "/image.exr");
    EXPECT_EQ(exr_after.status, 200);
    EXPECT_TRUE(exr_after.body == exr_before.body)
        << "image.exr of a finished job changed across the crash";

    // Ids are never reused, even the newest one deleted.
    int64_t max_id = 0;
    for (const json& j : second.list_all()) max_id = std::max(max_id, job_id(j));
    EXPECT_EQ(second.del("/v1/jobs/" + std::to_string(max_id)).status, 204);
    const int64_t fresh = job_id(second.submit(cornell_job(16, 16, 1)));
    EXPECT_GT(fresh, max_id);
    EXPECT_EQ(second.wait_finished(fresh)["status"], "succeeded");

    // This instance's counters: the recovered jobs count as finished here, not as submitted.
    const PromText p = second.metrics_when([](const PromText& m) {
        return m.value("mist_jobs_finished_total", {{"status", "succeeded"}}) >= 5.0;
    });
    EXPECT_EQ(p.value("mist_jobs_submitted_total"), 1.0);
    EXPECT_EQ(p.value("mist_jobs_finished_total", {{"status", "succeeded"}}), 5.0);
    EXPECT_EQ(second.terminate(), 0);
}

TEST(ServerDurability, SigtermStopsGracefullyAndTheRunningJobRunsAgain) {
    if (testing_postgresql_store())
        GTEST_SKIP()
            << "the embedded store's restart recovery and folder lock; on a farm, tests/farm/";
    const fs::path dir = fresh_test_dir();
    const std::vector<std::string> args = {"--workers", "1", "--threads", "1"};
    MistServer first(dir / "data", args);
    first.start();
    const double sps = measure_samples_per_second(first);
    const int spp = spp_for_seconds(2.0, sps);
    const int64_t running = job_id(first.submit(cornell_job(32, 32, spp)));
    first.wait_rendering(running);
    const int64_t queued = job_id(first.submit(cornell_job(16, 16, 3)));

    // Clients keep coming while the server stops: each gets an answer that means what it says
    // (202, or 503 shutting_down with Retry-After), or no connection at all.
    std::atomic<bool> stop{false};
    std::mutex mutex;
    std::vector<int64_t> accepted;
    std::vector<std::string> bad;
    int unavailable = 0;
    std::thread client([&] {
        for (int i = 0; i < 2000 && !stop; ++i) {
            const Reply r = first.post_json("/v1/jobs", cornell_job(16, 16, 1));
            std::lock_guard lock(mutex);
            if (r.status == 202)
                accepted.push_back(job_id(r.json_body()));
            else if (r.status == 503) {
                ++unavailable;
                if (r.error_code() != "shutting_down" || !r.has_header("Retry-After"))
                    bad.push_back(r.describe());
            } else if (r.status != -1)
                bad.push_back(r.describe());
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const int rc = first.terminate(10);
    stop = true;
    client.join();
    EXPECT_EQ(rc, 0) << "SIGTERM: exit status";
    EXPECT_LT(first.last_stop_seconds(), 5.0) << "SIGTERM took too long";
    for (const std::string& b : bad) ADD_FAILURE() << "answer during shutdown: " << b;
    std::printf("[          ] shutdown: %zu POSTs accepted, %d answered 503\n", accepted.size(),
                unavailable);

    MistServer second(dir / "data", args);
    second.start();
    const json m = second.wait_status(running, "succeeded", 120);
    EXPECT_EQ(m["attempts"], 2);
    EXPECT_EQ(m["progress"]["spp_done"], spp);
    EXPECT_EQ(second.wait_status(queued, "succeeded", 30)["attempts"], 1);
    for (int64_t id : accepted)
        EXPECT_EQ(second.wait_finished(id, 60)["status"], "succeeded") << id;
    EXPECT_EQ(second.get("/readyz").status, 200);
    EXPECT_EQ(second.terminate(), 0);
}

}  // namespace
}  // namespace mist::test

namespace mist::test {
namespace {

// Two servers on one data folder would each recover the other's running jobs as their own and
// render them twice; two on one port would split the connections (Debian's cpp-httplib sets
// SO_REUSEPORT: both bound, found by trying it). Both are refused at start, with a message.
TEST(ServerDurability, ASecondServerOnTheSameDataFolderOrPortRefusesToStart) {
    if (testing_postgresql_store())
        GTEST_SKIP()
            << "the embedded store's restart recovery and folder lock; on a farm, tests/farm/";
    const fs::path dir = fresh_test_dir();
    MistServer first(dir / "data");
    first.start();
    const int64_t id = job_id(first.submit(cornell_job(16, 16, 1)));
    ASSERT_EQ(first.wait_finished(id)["status"], "succeeded");

    MistServer same_data(dir / "data");
    EXPECT_THROW(same_data.start(), std::runtime_error);
    EXPECT_FALSE(same_data.running());
    EXPECT_NE(same_data.log_tail().find("in use by another mist serve"), std::string::npos)
        << same_data.log_tail();

    const fs::path log = dir / "same_port.log";
    const std::string cmd = "timeout 20 " + std::string(MIST_BINARY) +
                            " serve --host 127.0.0.1 --port " + std::to_string(first.port()) +
                            " --data '" + (dir / "other").string() + "' > '" + log.string() +
                            "' 2>&1";
    const int rc = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(rc)) << cmd;
    EXPECT_NE(WEXITSTATUS(rc), 0) << cmd;
    EXPECT_NE(WEXITSTATUS(rc), 124) << "the second server ran until the timeout: " << cmd;
    std::ifstream in(log);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("cannot listen on 127.0.0.1:" + std::to_string(first.port())),
              std::string::npos)
        << text;

    // The first one is undisturbed, and once it has stopped the folder is free again.
    EXPECT_EQ(first.job(id)["status"], "succeeded");
    EXPECT_EQ(first.terminate(), 0);
    MistServer after(dir / "data");
    after.start();
    EXPECT_EQ(after.job(id)["status"], "succeeded");
    EXPECT_EQ(after.terminate(), 0);
}

}  // namespace
}  // namespace mist::test
