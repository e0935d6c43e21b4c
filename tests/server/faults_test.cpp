// Faults under the real `mist serve`: kill -9 at the moments it writes a job's results (found
// with inotify, so the window is hit every time, not by luck) and at random moments among many
// small jobs; a disk that fills up; a data folder that turns read-only. Accepted jobs are never
// lost or corrupted (each finishes with exactly the image an undisturbed server renders), errors
// are reported (a JSON 5xx, a failed job with a reason, a log line) and the server keeps serving.
//
// The disk faults need mounts: each server runs in a private mount namespace (unshare -m) where
// its folder is a small tmpfs or a bind mount the test remounts read-only (nsenter). Without
// root (CAP_SYS_ADMIN) those tests are skipped, and say so.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/inotify.h>
#include <unistd.h>

#include <fstream>
#include <random>
#include <thread>

#include "renderer/film/image_io.h"
#include "tests/server/server_fixture.h"

namespace mist::test {
namespace {

namespace fs = std::filesystem;

/// The job's image.exr and image.png as served, the EXR decoded.
struct Images {
    ImageData exr;
    std::string png;
};
Images fetch_images(const MistServer& s, int64_t id, const fs::path& scratch) {
    const std::string base = "/v1/jobs/" + std::to_string(id);
    const Reply exr = s.get(base + "/image.exr"), png = s.get(base + "/image.png");
    if (exr.status != 200 || png.status != 200)
        throw std::runtime_error("job " + std::to_string(id) + " images: " + exr.describe() +
                                 " / " + png.describe());
    const fs::path file = scratch / ("job-" + std::to_string(id) + ".exr");
    std::ofstream(file, std::ios::binary) << exr.body;
    return {read_image(file), png.body};
}

/// Bit for bit the same pixels in every channel, and the same PNG bytes.
void expect_same_images(const Images& got, const Images& want, const std::string& what) {
    SCOPED_TRACE(what);
    ASSERT_EQ(got.exr.channel_names, want.exr.channel_names);
    ASSERT_EQ(got.exr.width, want.exr.width);
    size_t differ = 0;
    for (size_t i = 0; i < want.exr.pixels.size(); ++i)
        differ += got.exr.pixels[i] != want.exr.pixels[i];
    EXPECT_EQ(differ, 0u) << "of " << want.exr.pixels.size() << " EXR values";
    EXPECT_TRUE(got.png == want.png) << "image.png differs";
}

/// Files (recursively) under `dir` whose name starts with ".tmp-": a write cut short.
int partial_writes(const fs::path& dir) {
    int n = 0;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::end(it);
         it.increment(ec))
        n += it->path().filename().string().rfind(".tmp-", 0) == 0;
    return n;
}

/// The server's log shows `text` within `timeout_s` (a job's status is stored before its
/// log line is written).
bool log_shows(const MistServer& s, const std::string& text, double timeout_s = 3) {
    const double deadline = now_s() + timeout_s;
    while (s.log_tail(200000).find(text) == std::string::npos) {
        if (now_s() > deadline) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return true;
}

/// Mount namespaces, tmpfs and bind mounts: root with CAP_SYS_ADMIN.
bool can_mount() {
    return geteuid() == 0 && std::system("unshare -m --propagation private true 2>/dev/null") == 0;
}

// Blocks until a file named `name` is created or renamed into `job_dir`, then kills the server at
// once. Returns false after `timeout_s` without it. The caller creates `job_dir` before the job
// is submitted: a watch added only once the server had made the folder could miss a fast job's
// first write (it did, under ASan on a loaded CI machine).
bool kill_when_written(MistServer& server, const fs::path& job_dir, const std::string& name,
                       double timeout_s) {
    const int fd = inotify_init1(IN_CLOEXEC | IN_NONBLOCK);
    if (fd < 0) throw std::runtime_error("inotify_init1 failed");
    if (inotify_add_watch(fd, job_dir.c_str(), IN_CREATE | IN_MOVED_TO) < 0) {
        ::close(fd);
        throw std::runtime_error("inotify_add_watch failed on " + job_dir.string());
    }
    const double deadline = now_s() + timeout_s;
    alignas(inotify_event) char buf[8192];
    while (now_s() < deadline) {
        const ssize_t n = ::read(fd, buf, sizeof buf);
        if (n <= 0) {
            std::this_thread::sleep_for(std::chrono::microseconds(200));
            continue;
        }
        for (ssize_t off = 0; off < n;) {
            const auto* e = reinterpret_cast<const inotify_event*>(buf + off);
            off += ssize_t(sizeof(inotify_event) + e->len);
            if (e->len && name == e->name) {
                server.kill9();
                ::close(fd);
                return true;
            }
        }
    }
    ::close(fd);
    return false;
}

TEST(ServerFaults, KillNineWhileResultsAreWrittenLosesAndCorruptsNothing) {
    if (testing_postgresql_store())
        GTEST_SKIP()
            << "the data folder's disk faults; on a farm, tests/farm/store_faults_test.cpp";
    const fs::path dir = fresh_test_dir();
    const std::vector<std::string> args = {"--workers", "1", "--threads", "1"};
    // 160x160: the EXR (mean, variance, samples) takes a few milliseconds to write.
    const json spec = cornell_job(160, 160, 1, 1);
    Images reference;
    {
        MistServer clean(dir / "clean", args);
        clean.start();
        const int64_t id = job_id(clean.submit(spec));
        ASSERT_EQ(clean.wait_finished(id)["status"], "succeeded");
        reference = fetch_images(clean, id, dir);
    }
    // Each window of the job's result writes, in order: the EXR being written, the EXR in place,
    // the PNG being written, the PNG in place, the preview replaced (the last step before the
    // store says succeeded).
    const std::vector<std::string> windows = {".tmp-image.exr", "image.exr", ".tmp-image.png",
                                              "image.png", "preview.png"};
    int mid_write = 0, rerun = 0;
    for (const std::string& window : windows) {
        SCOPED_TRACE("killed at " + window);
        const fs::path data = dir / ("data-" + window);
        // A fresh store numbers its first job 1; the watched folder exists before the job runs.
        fs::create_directories(data / "jobs" / "1");
        MistServer first(data, args);
        first.start();
        const int64_t id = job_id(first.submit(spec));
        ASSERT_EQ(id, 1);
        ASSERT_TRUE(kill_when_written(first, data / "jobs" / "1", window, 30))
            << window << " was never written";
        mid_write += partial_writes(data / "jobs") > 0;

        MistServer second(data, args);
        second.start();
        const json done = second.wait_finished(id, 60);
        ASSERT_EQ(done["status"], "succeeded") << done.dump();
        // Killed before the store said succeeded: its units are all committed, so the restart
        // merges them and writes the images again without rendering anything (the job does
        // not start again). The last windows are so close to the end that the store may say
        // succeeded before SIGKILL lands: then it stays done. A preview is also written while
        // the units render: killed then, the job starts again from its committed units.
        EXPECT_TRUE(done["attempts"] == 1 || (done["attempts"] == 2 && window == "preview.png"))
            << done.dump();
        rerun += second.log_tail(100000).find("was running at shutdown") != std::string::npos;
        expect_same_images(fetch_images(second, id, dir), reference, window);
        EXPECT_EQ(second.list_all().size(), 1u);
        EXPECT_EQ(second.terminate(), 0);
    }
    std::printf(
        "[          ] %zu kills at result writes: %d left a partial file, %d jobs merged "
        "again\n",
        windows.size(), mid_write, rerun);
}

TEST(ServerFaults, KillNineAtRandomMomentsAmongManySmallJobs) {
    if (testing_postgresql_store())
        GTEST_SKIP()
            << "the data folder's disk faults; on a farm, tests/farm/store_faults_test.cpp";
    const fs::path dir = fresh_test_dir();
    const std::vector<std::string> args = {"--workers", "2", "--threads", "1"};
    const std::vector<json> specs = {cornell_job(48, 48, 2, 2), cornell_job(64, 32, 1, 3),
                                     cornell_job(32, 64, 3, 1)};
    std::vector<Images> reference;
    {
        MistServer clean(dir / "clean", args);
        clean.start();
        for (const json& s : specs) {
            const int64_t id = job_id(clean.submit(s));
            ASSERT_EQ(clean.wait_finished(id)["status"], "succeeded");
            reference.push_back(fetch_images(clean, id, dir));
        }
    }
    std::mt19937 rng(20261213);                           // fixed: the same kill moments every run
    std::uniform_int_distribution<int> delay_ms(0, 150);  // within the batch's work
    std::map<int64_t, size_t> accepted;                   // id -> spec
    constexpr int kCycles = 8, kJobsPerCycle = 6;
    int partial = 0, recovered_running = 0;
    const fs::path data = dir / "data";
    for (int cycle = 0; cycle < kCycles; ++cycle) {
        MistServer server(data, args);
        server.start();
        for (int j = 0; j < kJobsPerCycle; ++j) {
            const size_t k = size_t(cycle * kJobsPerCycle + j) % specs.size();
            accepted[job_id(server.submit(specs[k]))] = k;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(rng)));
        server.kill9();
        partial += partial_writes(data / "jobs") > 0;
        // "was running at shutdown" lines of the next start count the renders cut short.
    }
    MistServer last(data, args);
    last.start();
    for (const auto& [id, k] : accepted) {
        const json done = last.wait_finished(id, 120);
        ASSERT_EQ(done["status"], "succeeded") << done.dump();
        recovered_running += done["attempts"].get<int>() > 1;
        expect_same_images(fetch_images(last, id, dir), reference[k], "job " + std::to_string(id));
    }
    EXPECT_EQ(last.list_all(100).size(), accepted.size()) << "a job appeared or vanished";
    std::printf(
        "[          ] %d kills, %zu jobs accepted, %d rendered more than once, %d kills "
        "left a partial file\n",
        kCycles, accepted.size(), recovered_running, partial);
    EXPECT_EQ(last.terminate(), 0);
}

TEST(ServerFaults, FullImageDiskFailsTheJobWithAReasonAndTheServerKeepsServing) {
    if (testing_postgresql_store())
        GTEST_SKIP()
            << "the data folder's disk faults; on a farm, tests/farm/store_faults_test.cpp";
    if (!can_mount()) GTEST_SKIP() << "needs root (CAP_SYS_ADMIN) for a private tmpfs";
    const fs::path dir = fresh_test_dir();
    MistServer server(dir / "data", {"--workers", "1", "--threads", "1"});
    // Images go to DATA/jobs: there, a 512 KiB tmpfs; the job store stays on the real disk.
    server.set_launcher({"unshare", "-m", "--propagation", "private", "sh", "-c",
                         "mkdir -p \"$0/jobs\" && mount -t tmpfs -o size=512k mist-full \"$0/jobs\""
                         " && exec \"$@\"",
                         (dir / "data").string()});
    server.start();
    const int64_t big = job_id(server.submit(cornell_job(256, 256, 4, 1)));  // EXR > 512 KiB
    const json failed = server.wait_finished(big, 60);
    EXPECT_EQ(failed["status"], "failed") << failed.dump();
    ASSERT_TRUE(failed["error"].is_object()) << failed.dump();
    // The reason names the file and says why (OpenImageIO's own message does not: errno does).
    EXPECT_EQ(failed["error"]["code"], "internal_error") << failed.dump();
    EXPECT_NE(failed["error"]["message"].get<std::string>().find("cannot write image"),
              std::string::npos)
        << failed.dump();
    EXPECT_NE(failed["error"]["message"].get<std::string>().find("No space left on device"),
              std::string::npos)
        << failed.dump();
    EXPECT_TRUE(log_shows(server, "job " + std::to_string(big) + ": failed"));
    EXPECT_EQ(server.get("/healthz").status, 200);
    EXPECT_EQ(server.get("/v1/jobs").status, 200);
    EXPECT_EQ(server.get("/v1/jobs/" + std::to_string(big) + "/image.exr").status, 409);

    // A small job right after succeeds: the failed write removed its partial file, so the
    // disk is not left full (it was, before write_image_atomically cleaned up).
    const int64_t small = job_id(server.submit(cornell_job(16, 16, 1)));
    const json after = server.wait_finished(small, 30);
    EXPECT_EQ(after["status"], "succeeded") << after.dump();
    EXPECT_EQ(server.del("/v1/jobs/" + std::to_string(big)).status, 204);
    const int64_t again = job_id(server.submit(cornell_job(16, 16, 2)));
    EXPECT_EQ(server.wait_finished(again, 30)["status"], "succeeded");
    EXPECT_EQ(server.get(std::string("/v1/jobs/") + std::to_string(again) + "/image.exr").status,
              200);
    EXPECT_EQ(server.terminate(), 0);
}

TEST(ServerFaults, FullStoreDiskRefusesNewJobsWith507AndRecovers) {
    if (testing_postgresql_store())
        GTEST_SKIP()
            << "the data folder's disk faults; on a farm, tests/farm/store_faults_test.cpp";
    if (!can_mount()) GTEST_SKIP() << "needs root (CAP_SYS_ADMIN) for a private tmpfs";
    const fs::path dir = fresh_test_dir();
    const fs::path data = dir / "data";
    MistServer server(data, {"--workers", "1", "--threads", "1"});
    // The whole data folder (job store included) on a 4 MiB tmpfs.
    server.set_launcher({"unshare", "-m", "--propagation", "private", "sh", "-c",
                         "mount -t tmpfs -o size=4m mist-full \"$0\" && exec \"$@\"",
                         data.string()});
    server.start();
    const int64_t before = job_id(server.submit(cornell_job(16, 16, 1)));
    ASSERT_EQ(server.wait_finished(before)["status"], "succeeded");

    // Fill the disk from outside, through the server's own view of its mounts.
    const fs::path filler =
        fs::path("/proc") / std::to_string(server.pid()) / "root" / data.relative_path() / "filler";
    {
        std::ofstream f(filler, std::ios::binary);
        const std::string block(64 << 10, 'x');
        for (int i = 0; i < 200 && f; ++i) f.write(block.data(), std::streamsize(block.size()));
    }
    int refused = 0, accepted_while_full = 0;
    std::vector<int64_t> accepted;
    for (int i = 0; i < 5; ++i) {
        const Reply r = server.post_json("/v1/jobs", cornell_job(16, 16, 1 + i));
        if (r.status == 202) {
            ++accepted_while_full;
            accepted.push_back(job_id(r.json_body()));
            continue;
        }
        ++refused;
        EXPECT_EQ(r.status, 507) << r.describe();
        EXPECT_EQ(r.error_code(), "storage_full") << r.describe();
        EXPECT_TRUE(r.has_header("Retry-After")) << r.describe();
    }
    EXPECT_GT(refused, 0) << "every submission was stored on a full disk";
    EXPECT_TRUE(log_shows(server, "job store"));
    EXPECT_EQ(server.get("/healthz").status, 200);
    EXPECT_EQ(server.get("/readyz").status, 503) << "ready with a store that cannot be written";
    EXPECT_EQ(server.job(before)["status"], "succeeded");
    EXPECT_EQ(server.get("/v1/jobs/" + std::to_string(before) + "/image.png").status, 200);

    fs::remove(filler);
    EXPECT_EQ(server.get("/readyz").status, 200);
    accepted.push_back(job_id(server.submit(cornell_job(16, 16, 3))));
    for (int64_t id : accepted) {
        const json j = server.wait_finished(id, 30);
        EXPECT_TRUE(j["status"] == "succeeded" || j["error"].is_object()) << j.dump();
    }
    EXPECT_EQ(server.wait_finished(accepted.back(), 30)["status"], "succeeded");
    std::printf("[          ] full store: %d refused, %d accepted while full\n", refused,
                accepted_while_full);
    EXPECT_EQ(server.terminate(), 0);
}

// A read-only remount of a folder with files open for writing fails (EBUSY), so the folder
// cannot turn read-only under a running server's job store. What can: its image folder (a
// read-only bind mount laid over DATA/jobs while it runs), and the whole folder at start.
TEST(ServerFaults, ReadOnlyDataFolderFailsJobsWithAReasonAndLosesNothing) {
    if (testing_postgresql_store())
        GTEST_SKIP()
            << "the data folder's disk faults; on a farm, tests/farm/store_faults_test.cpp";
    if (!can_mount()) GTEST_SKIP() << "needs root (CAP_SYS_ADMIN) for a read-only bind mount";
    const fs::path dir = fresh_test_dir();
    const fs::path data = dir / "data";
    const std::vector<std::string> args = {"--workers", "1", "--threads", "1"};
    MistServer server(data, args);
    server.set_launcher({"unshare", "-m", "--propagation", "private", "--"});
    server.start();
    const auto in_server_ns = [&](const std::string& what) {
        const std::string cmd = "nsenter -t " + std::to_string(server.pid()) + " -m " + what;
        ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    };
    const int64_t done = job_id(server.submit(cornell_job(16, 16, 1)));
    ASSERT_EQ(server.wait_finished(done)["status"], "succeeded");
    const double sps = measure_samples_per_second(server);
    const int64_t running = job_id(server.submit(cornell_job(32, 32, spp_for_seconds(1.0, sps))));
    server.wait_rendering(running);

    const std::string jobs = "'" + (data / "jobs").string() + "'";
    in_server_ns("mount --bind -o ro " + jobs + " " + jobs);
    const int64_t queued = job_id(server.submit(cornell_job(16, 16, 2)));
    for (int64_t id : {running, queued}) {
        const json j = server.wait_finished(id, 30);
        EXPECT_EQ(j["status"], "failed") << j.dump();
        ASSERT_TRUE(j["error"].is_object()) << j.dump();
        EXPECT_NE(j["error"]["message"].get<std::string>().find("jobs/" + std::to_string(id)),
                  std::string::npos)
            << j.dump();
        EXPECT_TRUE(log_shows(server, "job " + std::to_string(id) + ": failed"));
    }
    EXPECT_EQ(server.get("/healthz").status, 200);
    EXPECT_EQ(server.job(done)["status"], "succeeded");
    EXPECT_EQ(server.get("/v1/jobs/" + std::to_string(done) + "/image.exr").status, 200);

    in_server_ns("umount " + jobs);
    const int64_t after = job_id(server.submit(cornell_job(16, 16, 3)));
    EXPECT_EQ(server.wait_finished(after)["status"], "succeeded");
    EXPECT_EQ(server.terminate(), 0);

    // Started on a read-only folder: it refuses to start, with a message naming the store.
    MistServer readonly(data, args);
    readonly.set_launcher({"unshare", "-m", "--propagation", "private", "sh", "-c",
                           "mount --bind -o ro \"$0\" \"$0\" && exec \"$@\"", data.string()});
    EXPECT_THROW(readonly.start(), std::runtime_error);
    EXPECT_FALSE(readonly.running());
    EXPECT_NE(readonly.log_tail().find("jobs.sqlite"), std::string::npos) << readonly.log_tail();

    // Back on a writable folder: every accepted job is there, as it was.
    MistServer restarted(data, args);
    restarted.start();
    EXPECT_EQ(restarted.list_all().size(), 5u);
    EXPECT_EQ(restarted.job(running)["status"], "failed");
    EXPECT_EQ(restarted.job(after)["status"], "succeeded");
    EXPECT_EQ(restarted.terminate(), 0);
}

}  // namespace
}  // namespace mist::test
