// The job API of the real `mist serve`, over HTTP: submit (.test and JSON scenes), poll, fetch
// the images and check their contents; idempotent retries; cancel; delete; previews.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <thread>

#include "renderer/film/image_io.h"
#include "tests/server/server_fixture.h"

namespace mist::test {
namespace {

namespace fs = std::filesystem;

ImageData decode(const std::string& bytes, const fs::path& file) {
    std::ofstream(file, std::ios::binary) << bytes;
    return read_image(file);
}

bool is_timestamp(const json& t) {
    static const std::regex rfc3339(R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z)");
    return t.is_string() && std::regex_match(t.get<std::string>(), rfc3339);
}

/// Everything a succeeded job's resource must say.
void expect_succeeded_resource(const json& j, int w, int h, int spp, const std::string& self) {
    EXPECT_EQ(j["status"], "succeeded") << j.dump();
    EXPECT_EQ(j["attempts"], 1);
    EXPECT_TRUE(j["error"].is_null()) << j.dump();
    EXPECT_EQ(j["progress"]["spp_done"], spp);
    EXPECT_EQ(j["progress"]["spp_total"], spp);
    EXPECT_DOUBLE_EQ(j["progress"]["fraction"].get<double>(), 1.0);
    for (const char* t : {"created_at", "started_at", "finished_at"})
        EXPECT_TRUE(is_timestamp(j[t])) << t << ": " << j[t];
    if (is_timestamp(j["created_at"]) && is_timestamp(j["started_at"]) &&
        is_timestamp(j["finished_at"])) {
        // Same fixed-width format: string order is time order.
        EXPECT_LE(j["created_at"].get<std::string>(), j["started_at"].get<std::string>());
        EXPECT_LE(j["started_at"].get<std::string>(), j["finished_at"].get<std::string>());
    }
    const json& s = j["stats"];
    ASSERT_TRUE(s.is_object()) << j.dump();
    for (const char* k :
         {"spp", "seconds", "rays", "samples", "samples_per_second", "rays_per_second",
          "mean_variance", "mean_relative_variance", "invalid_samples"})
        EXPECT_TRUE(s.contains(k)) << "stats." << k << " missing: " << s.dump();
    EXPECT_EQ(s.value("spp", -1), spp);
    EXPECT_EQ(s.value("samples", int64_t(-1)), int64_t(w) * h * spp);
    EXPECT_GT(s.value("rays", int64_t(0)), int64_t(w) * h * spp - 1);  // at least the camera rays
    EXPECT_GT(s.value("seconds", 0.0), 0.0);
    EXPECT_GE(s.value("mean_variance", -1.0), 0.0);
    if (s.contains("invalid_samples")) {
        for (const char* k : {"nan", "inf", "negative"})
            EXPECT_EQ(s["invalid_samples"].value(k, -1), 0) << k;
    }
    const json& links = j["links"];
    EXPECT_EQ(links.value("self", ""), self);
    EXPECT_EQ(links.value("events", ""), self + "/events");
    EXPECT_EQ(links.value("cancel", ""), self + ":cancel");
    EXPECT_EQ(links.value("image.exr", ""), self + "/image.exr");
    EXPECT_EQ(links.value("image.png", ""), self + "/image.png");
    EXPECT_EQ(links.value("preview.png", ""), self + "/preview.png");
    EXPECT_EQ(j["outputs"], json::array({"exr", "png"}));
    EXPECT_EQ(j["settings"].value("spp", -1), spp);
}

/// Fetches image.exr and image.png and checks them against each other; returns the EXR.
ImageData fetch_and_check_images(const MistServer& server, const json& job, int w, int h, int spp,
                                 const fs::path& dir) {
    const std::string self = job["links"]["self"];
    const Reply exr = server.get(job["links"]["image.exr"].get<std::string>());
    EXPECT_EQ(exr.status, 200) << exr.describe();
    EXPECT_EQ(exr.header("Content-Type"), "image/x-exr");
    const Reply png = server.get(job["links"]["image.png"].get<std::string>());
    EXPECT_EQ(png.status, 200) << png.describe();
    EXPECT_EQ(png.header("Content-Type"), "image/png");
    if (exr.status != 200 || png.status != 200) return {};
    const ImageData e = decode(exr.body, dir / "image.exr");
    const ImageData p = decode(png.body, dir / "image.png");
    EXPECT_EQ(e.width, w);
    EXPECT_EQ(e.height, h);
    EXPECT_EQ(p.width, w);
    EXPECT_EQ(p.height, h);
    for (const char* name : {"R", "G", "B", "variance.R", "variance.G", "variance.B", "samples"})
        EXPECT_GE(e.channel_index(name), 0) << "EXR channel " << name << " missing";
    EXPECT_GE(p.channels, 3);
    if (::testing::Test::HasFailure()) return e;

    const int R = e.channel_index("R"), G = e.channel_index("G"), B = e.channel_index("B");
    const int S = e.channel_index("samples");
    const int V[3] = {e.channel_index("variance.R"), e.channel_index("variance.G"),
                      e.channel_index("variance.B")};
    const float gamma = job["settings"].value("gamma", 2.2f);
    int non_finite = 0, wrong_samples = 0, negative = 0, png_mismatch = 0;
    std::string first_mismatch;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            for (int c = 0; c < e.channels; ++c) non_finite += !std::isfinite(e.at(x, y, c));
            wrong_samples += e.at(x, y, S) != float(spp);
            const int rgb[3] = {R, G, B};
            for (int c = 0; c < 3; ++c) {
                negative += e.at(x, y, rgb[c]) < 0 || e.at(x, y, V[c]) < 0;
                const int expected = to_8bit(e.at(x, y, rgb[c]), gamma);
                const int got = int(std::lround(p.at(x, y, c) * 255.0f));
                if (std::abs(expected - got) > 1) {
                    if (png_mismatch++ == 0)
                        first_mismatch = "(" + std::to_string(x) + "," + std::to_string(y) + "," +
                                         std::to_string(c) + "): png " + std::to_string(got) +
                                         ", exr maps to " + std::to_string(expected);
                }
            }
        }
    EXPECT_EQ(non_finite, 0);
    EXPECT_EQ(wrong_samples, 0) << "samples channel != spp";
    EXPECT_EQ(negative, 0);
    EXPECT_EQ(png_mismatch, 0) << first_mismatch;

    // After success the preview is the final image.
    const Reply preview = server.get(self + "/preview.png");
    EXPECT_EQ(preview.status, 200) << preview.describe();
    EXPECT_EQ(preview.body, png.body) << "preview.png differs from image.png after success";
    return e;
}

TEST(ServerJobs, TestSceneAndJsonSceneRenderWithCorrectImages) {
    const fs::path dir = fresh_test_dir();
    MistServer server(dir / "data", {"--workers", "2", "--threads", "1"});
    server.start();

    // A .test scene: the Whitted ray tracer on a diffuse quad lit by a point light.
    const int spp_a = 4;
    const Reply ra = server.post_json(
        "/v1/jobs",
        {{"scene_text", quad_test_scene(spp_a)}, {"scene_format", "cse168"}, {"name", "quad"}});
    ASSERT_EQ(ra.status, 202) << ra.describe();
    const json a0 = ra.json_body();
    const int64_t a = job_id(a0);
    EXPECT_EQ(ra.header("Location"), "/v1/jobs/" + std::to_string(a));
    EXPECT_EQ(a0["name"], "quad");
    EXPECT_EQ(a0["progress"]["spp_total"], spp_a);
    EXPECT_TRUE(a0["status"] == "queued" || a0["status"] == "running" ||
                a0["status"] == "succeeded")
        << a0.dump();
    EXPECT_TRUE(is_timestamp(a0["created_at"]));

    // A mist JSON scene: the Cornell box, small.
    const int spp_b = 8;
    json body_b = cornell_job(32, 32, spp_b);
    body_b["name"] = "cornell";
    const int64_t b = job_id(server.submit(body_b));
    EXPECT_GT(b, a);

    const json ja = server.wait_status(a, "succeeded");
    const json jb = server.wait_status(b, "succeeded");
    expect_succeeded_resource(ja, 24, 16, spp_a, "/v1/jobs/" + std::to_string(a));
    expect_succeeded_resource(jb, 32, 32, spp_b, "/v1/jobs/" + std::to_string(b));
    EXPECT_EQ(ja["settings"].value("integrator", ""), "raytracer");
    EXPECT_EQ(jb["settings"].value("max_depth", 0), 3);

    // The resource at Location is the one polled.
    const Reply again = server.get(ra.header("Location"));
    ASSERT_EQ(again.status, 200);
    EXPECT_EQ(again.json_body()["status"], "succeeded");

    fs::create_directories(dir / "a");
    fs::create_directories(dir / "b");
    const ImageData ea = fetch_and_check_images(server, ja, 24, 16, spp_a, dir / "a");
    if (ea.width == 24) {
        // The quad's centre: ambient 0.05 + kd * (n.l = 1) from a unit point light; outside it,
        // black.
        const int R = ea.channel_index("R"), G = ea.channel_index("G"), B = ea.channel_index("B");
        EXPECT_NEAR(ea.at(12, 8, R), 0.75, 0.03);
        EXPECT_NEAR(ea.at(12, 8, G), 0.55, 0.03);
        EXPECT_NEAR(ea.at(12, 8, B), 0.35, 0.03);
        EXPECT_EQ(ea.at(0, 0, R), 0.0f);
        EXPECT_EQ(ea.at(23, 15, G), 0.0f);
    }
    const ImageData eb = fetch_and_check_images(server, jb, 32, 32, spp_b, dir / "b");
    if (eb.width == 32) {
        double sum = 0;
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 32; ++x) sum += eb.at(x, y, eb.channel_index("G"));
        EXPECT_GT(sum / (32 * 32), 0.01) << "the Cornell box rendered black";
    }
    EXPECT_EQ(server.terminate(), 0);
}

// settings.kernel = "wavefront" over HTTP: the job's stats say which kernel rendered (and why
// not the wavefront one, where it cannot), and its images are whole.
TEST(ServerJobs, WavefrontKernelJobSaysWhichKernelRendered) {
    const fs::path dir = fresh_test_dir();
    MistServer server(dir / "data", {"--workers", "1", "--threads", "2"});
    server.start();
    json body = cornell_job(32, 32, 8);
    body["settings"]["kernel"] = "wavefront";
    const int64_t id = job_id(server.submit(body));
    json with_aovs = body;  // technique AOVs, which the wavefront kernel writes
    with_aovs["settings"]["technique_aovs"] = true;
    const int64_t id_aovs = job_id(server.submit(with_aovs));
    const json j = server.wait_status(id, "succeeded");
    expect_succeeded_resource(j, 32, 32, 8, "/v1/jobs/" + std::to_string(id));
    EXPECT_EQ(j["settings"]["kernel"], "wavefront");
    const json& s = j["stats"];
    if (s["kernel"] == "wavefront") {
        EXPECT_TRUE(s["kernel_fallback"].is_null()) << s.dump();
    } else {  // only a CPU without AVX2 and FMA, or a build without the kernel, may say so
        EXPECT_EQ(s["kernel"], "specialized");
        EXPECT_NE(s.value("kernel_fallback", "").find("AVX2"), std::string::npos) << s.dump();
    }
    fs::create_directories(dir / "w");
    fetch_and_check_images(server, j, 32, 32, 8, dir / "w");
    const json js = server.wait_status(id_aovs, "succeeded");
    EXPECT_EQ(js["stats"]["kernel"], s["kernel"]) << js["stats"].dump();
    EXPECT_EQ(js["stats"]["kernel_fallback"], s["kernel_fallback"]) << js["stats"].dump();
    EXPECT_EQ(server.terminate(), 0);
}

TEST(ServerJobs, ValidateChecksWithoutQueuing) {
    const fs::path dir = fresh_test_dir();
    MistServer server(dir / "data", {"--threads", "1"});
    server.start();
    const Reply ok = server.post_json("/v1/jobs:validate", cornell_job(40, 30, 2));
    ASSERT_EQ(ok.status, 200) << ok.describe();
    const json v = ok.json_body();
    EXPECT_EQ(v["valid"], true);
    EXPECT_EQ(v["summary"]["width"], 40);
    EXPECT_EQ(v["summary"]["height"], 30);
    EXPECT_EQ(v["summary"]["spheres"], 1);
    EXPECT_EQ(v["summary"]["lights"], 1);
    EXPECT_EQ(v["settings"]["spp"], 2);
    json bad = cornell_job(40, 30, 2);
    bad["settings"]["spp"] = 0;
    const Reply no = server.post_json("/v1/jobs:validate", bad);
    EXPECT_EQ(no.status, 422) << no.describe();
    EXPECT_TRUE(server.list_all().empty()) << "validate queued a job";
}

TEST(ServerJobs, IdempotencyKeyReturnsTheSameJobAndRejectsAnotherBody) {
    const fs::path dir = fresh_test_dir();
    MistServer server(dir / "data", {"--workers", "1", "--threads", "1"});
    server.start();
    const std::string body = cornell_job(16, 16, 1).dump();
    const httplib::Headers key = {{"Idempotency-Key", "retry-me-1"}};

    const Reply first = server.post("/v1/jobs", body, "application/json", key);
    ASSERT_EQ(first.status, 202) << first.describe();
    EXPECT_NE(first.header("Idempotent-Replayed"), "true");
    const int64_t id = job_id(first.json_body());

    const Reply replay = server.post("/v1/jobs", body, "application/json", key);
    ASSERT_EQ(replay.status, 202) << replay.describe();
    EXPECT_EQ(job_id(replay.json_body()), id);
    EXPECT_EQ(replay.header("Idempotent-Replayed"), "true");
    EXPECT_EQ(replay.header("Location"), first.header("Location"));

    // The replay after the job finished still answers the same job.
    server.wait_status(id, "succeeded");
    const Reply late = server.post("/v1/jobs", body, "application/json", key);
    ASSERT_EQ(late.status, 202) << late.describe();
    EXPECT_EQ(job_id(late.json_body()), id);
    EXPECT_EQ(late.json_body()["status"], "succeeded");

    const Reply conflict =
        server.post("/v1/jobs", cornell_job(16, 16, 2).dump(), "application/json", key);
    EXPECT_EQ(conflict.status, 422) << conflict.describe();
    EXPECT_EQ(conflict.error_code(), "idempotency_conflict");

    const Reply too_long = server.post("/v1/jobs", body, "application/json",
                                       {{"Idempotency-Key", std::string(201, 'k')}});
    EXPECT_EQ(too_long.status, 400) << too_long.describe();
    EXPECT_EQ(too_long.error_code(), "bad_request");

    // Another key is another job.
    const Reply other =
        server.post("/v1/jobs", body, "application/json", {{"Idempotency-Key", "retry-me-2"}});
    ASSERT_EQ(other.status, 202);
    EXPECT_NE(job_id(other.json_body()), id);

    // Eight clients retrying the same request at once make one job.
    const std::string race_body = cornell_job(16, 16, 1, 2).dump();
    std::vector<Reply> replies(8);
    std::vector<std::thread> threads;
    for (int t = 0; t < 8; ++t)
        threads.emplace_back([&, t] {
            replies[size_t(t)] = server.post("/v1/jobs", race_body, "application/json",
                                             {{"Idempotency-Key", "race"}});
        });
    for (auto& t : threads) t.join();
    std::set<int64_t> ids;
    int fresh = 0;
    for (const Reply& r : replies) {
        ASSERT_EQ(r.status, 202) << r.describe();
        ids.insert(job_id(r.json_body()));
        fresh += r.header("Idempotent-Replayed") != "true";
    }
    EXPECT_EQ(ids.size(), 1u);
    EXPECT_EQ(fresh, 1) << "exactly one of the racing POSTs creates the job";
    EXPECT_EQ(server.list_all().size(), 3u);
    const PromText m = parse_prometheus(server.metrics_text());
    EXPECT_EQ(m.value("mist_jobs_submitted_total"), 3.0) << "replays counted as submissions";
}

TEST(ServerJobs, CancelQueuedRunningAndFinishedJobs) {
    const fs::path dir = fresh_test_dir();
    MistServer server(dir / "data", {"--workers", "1", "--threads", "1"});
    server.start();

    const int64_t done = job_id(server.submit(cornell_job(16, 16, 1)));
    server.wait_status(done, "succeeded");

    const int64_t running = job_id(server.submit(long_job()));
    server.wait_rendering(running);
    const int64_t queued = job_id(server.submit(cornell_job(16, 16, 2)));
    EXPECT_EQ(server.job(queued)["status"], "queued");

    // Queued: canceled at once (httplib's Post with an empty body).
    double t0 = now_s();
    Reply r = server.post("/v1/jobs/" + std::to_string(queued) + ":cancel", "", "");
    EXPECT_LT(now_s() - t0, 1.0);
    ASSERT_EQ(r.status, 200) << r.describe();
    EXPECT_EQ(r.json_body()["status"], "canceled");
    json q = server.job(queued);
    EXPECT_EQ(q["status"], "canceled");
    EXPECT_EQ(q["attempts"], 0) << "a job canceled while queued never ran";
    EXPECT_TRUE(q["started_at"].is_null());
    EXPECT_FALSE(q["finished_at"].is_null());
    EXPECT_EQ(q["error"].value("code", ""), "canceled");

    // Running: `curl -X POST` sends no Content-Length at all.
    t0 = now_s();
    const std::string raw = server.raw(
        "POST /v1/jobs/" + std::to_string(running) +
        ":cancel HTTP/1.1\r\nHost: 127.0.0.1\r\nAccept: */*\r\nConnection: close\r\n\r\n");
    const double cancel_s = now_s() - t0;
    ASSERT_EQ(raw.rfind("HTTP/1.1 200", 0), 0u) << raw;
    EXPECT_NE(raw.find("\"canceled\""), std::string::npos) << raw;
    EXPECT_LT(cancel_s, 2.0);
    json c = server.wait_job(
        running, [](const json& j) { return j["status"] != "running"; }, 2, "stopped");
    EXPECT_EQ(c["status"], "canceled");
    EXPECT_LT(c["progress"]["spp_done"].get<int64_t>(), c["progress"]["spp_total"].get<int64_t>());
    EXPECT_LT(c["progress"]["fraction"].get<double>(), 1.0);
    EXPECT_EQ(c["error"].value("code", ""), "canceled");

    // A second running job, canceled through httplib's empty-body POST.
    const int64_t running2 = job_id(server.submit(long_job()));
    server.wait_rendering(running2);
    t0 = now_s();
    r = server.post("/v1/jobs/" + std::to_string(running2) + ":cancel", "", "");
    EXPECT_LT(now_s() - t0, 2.0);
    ASSERT_EQ(r.status, 200) << r.describe();
    EXPECT_EQ(server.wait_finished(running2, 2)["status"], "canceled");

    // Finished jobs cannot be canceled; unknown ones are not found (with and without a body).
    for (int64_t id : {done, queued, running}) {
        r = server.post("/v1/jobs/" + std::to_string(id) + ":cancel", "", "");
        EXPECT_EQ(r.status, 409) << id << ": " << r.describe();
        EXPECT_EQ(r.error_code(), "conflict");
    }
    const std::string raw409 =
        server.raw("POST /v1/jobs/" + std::to_string(done) +
                   ":cancel HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
    EXPECT_EQ(raw409.rfind("HTTP/1.1 409", 0), 0u) << raw409;
    EXPECT_EQ(server.post("/v1/jobs/987654:cancel", "", "").status, 404);
    const std::string raw404 = server.raw(
        "POST /v1/jobs/987654:cancel HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
    EXPECT_EQ(raw404.rfind("HTTP/1.1 404", 0), 0u) << raw404;

    // The worker is free again.
    const int64_t after = job_id(server.submit(cornell_job(16, 16, 1)));
    EXPECT_EQ(server.wait_finished(after, 20)["status"], "succeeded");
    EXPECT_EQ(server.job(done)["status"], "succeeded");
    EXPECT_EQ(server.terminate(), 0);
}

TEST(ServerJobs, DeleteFinishedJobsOnlyAndNeverReuseIds) {
    const fs::path dir = fresh_test_dir();
    MistServer server(dir / "data", {"--workers", "1", "--threads", "1"});
    server.start();
    const int64_t a = job_id(server.submit(cornell_job(16, 16, 1)));
    const int64_t b = job_id(server.submit(cornell_job(16, 16, 1)));
    server.wait_status(a, "succeeded");
    server.wait_status(b, "succeeded");
    // On the PostgreSQL store the images live in the database (tests/farm/ checks them there).
    const bool folder = !testing_postgresql_store();
    const fs::path b_dir = dir / "data" / "jobs" / std::to_string(b);
    if (folder) {
        EXPECT_TRUE(fs::exists(b_dir / "image.exr"))
            << "images are not where the server keeps them";
    }

    Reply r = server.del("/v1/jobs/" + std::to_string(b));
    EXPECT_EQ(r.status, 204) << r.describe();
    EXPECT_TRUE(r.body.empty());
    EXPECT_EQ(server.get("/v1/jobs/" + std::to_string(b)).status, 404);
    EXPECT_EQ(server.get("/v1/jobs/" + std::to_string(b) + "/image.exr").status, 404);
    EXPECT_EQ(server.del("/v1/jobs/" + std::to_string(b)).status, 404);
    if (folder) {
        EXPECT_FALSE(fs::exists(b_dir)) << "files of a deleted job are left behind";
    }
    EXPECT_EQ(server.get("/v1/jobs/" + std::to_string(a)).status, 200)
        << "deleting one job touched another";

    // The newest id was deleted: the next job still gets a new one.
    const int64_t running = job_id(server.submit(long_job()));
    EXPECT_GT(running, b) << "id of a deleted job reused";
    server.wait_rendering(running);
    const int64_t queued = job_id(server.submit(cornell_job(16, 16, 1)));
    r = server.del("/v1/jobs/" + std::to_string(running));
    EXPECT_EQ(r.status, 409) << r.describe();
    EXPECT_EQ(r.error_code(), "conflict");
    r = server.del("/v1/jobs/" + std::to_string(queued));
    EXPECT_EQ(r.status, 409) << r.describe();
    EXPECT_EQ(server.job(running)["status"], "running") << "a refused DELETE stopped the job";

    EXPECT_EQ(server.post("/v1/jobs/" + std::to_string(running) + ":cancel", "", "").status, 200);
    server.wait_finished(queued, 20);
    EXPECT_EQ(server.del("/v1/jobs/" + std::to_string(running)).status, 204);
    EXPECT_EQ(server.del("/v1/jobs/" + std::to_string(queued)).status, 204);
    std::vector<json> left = server.list_all();
    ASSERT_EQ(left.size(), 1u);
    EXPECT_EQ(job_id(left[0]), a);
}

TEST(ServerJobs, QueueRunsHigherPriorityFirstThenInSubmissionOrder) {
    MistServer server(fresh_test_dir() / "data", {"--workers", "1", "--threads", "1"});
    server.start();
    const int64_t blocker = job_id(server.submit(long_job()));
    server.wait_rendering(blocker);
    std::vector<std::pair<int64_t, int>> jobs;  // id, priority, in submission order
    for (int priority : {0, -5, 10, 0, 10}) {
        json body = cornell_job(16, 16, 1);
        body["priority"] = priority;
        const json j = server.submit(body);
        EXPECT_EQ(j["priority"], priority);
        jobs.push_back({job_id(j), priority});
    }
    EXPECT_EQ(server.post("/v1/jobs/" + std::to_string(blocker) + ":cancel", "", "").status, 200);
    std::map<int64_t, json> done;
    for (const auto& [id, priority] : jobs) done[id] = server.wait_status(id, "succeeded");
    // Expected: priority 10 (in submission order), then 0, then -5. One worker: each starts after
    // the one before it finished.
    const std::vector<int64_t> expected = {jobs[2].first, jobs[4].first, jobs[0].first,
                                           jobs[3].first, jobs[1].first};
    for (size_t i = 1; i < expected.size(); ++i) {
        const json& before = done[expected[i - 1]];
        const json& after = done[expected[i]];
        EXPECT_LE(before["finished_at"].get<std::string>(), after["started_at"].get<std::string>())
            << "job " << expected[i] << " (priority " << after["priority"]
            << ") started before job " << expected[i - 1] << " (priority " << before["priority"]
            << ") finished";
    }
}

TEST(ServerJobs, PreviewWhileRunningFinalImagesOnlyAfterSuccess) {
    const fs::path dir = fresh_test_dir();
    MistServer server(dir / "data", {"--workers", "1", "--threads", "1"});
    server.start();
    const int64_t id = job_id(server.submit(long_job()));
    const std::string self = "/v1/jobs/" + std::to_string(id);

    // Before the first preview is written: 404 not_ready (or already a preview).
    Reply p = server.get(self + "/preview.png");
    if (p.status != 200) {
        EXPECT_EQ(p.status, 404) << p.describe();
        EXPECT_EQ(p.error_code(), "not_ready");
    }
    const double deadline = now_s() + 10;
    while (p.status != 200 && now_s() < deadline) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        p = server.get(self + "/preview.png");
    }
    ASSERT_EQ(p.status, 200) << "no preview within 10 s: " << p.describe();
    EXPECT_EQ(p.header("Content-Type"), "image/png");
    const ImageData img = decode(p.body, dir / "preview.png");
    EXPECT_EQ(img.width, 64);
    EXPECT_EQ(img.height, 64);
    const json j = server.job(id);
    EXPECT_EQ(j["status"], "running");
    EXPECT_GT(j["progress"]["spp_done"].get<int64_t>(), 0);
    EXPECT_GT(j["progress"]["fraction"].get<double>(), 0.0);
    EXPECT_LT(j["progress"]["fraction"].get<double>(), 1.0);

    for (const char* f : {"/image.png", "/image.exr"}) {
        const Reply r = server.get(self + f);
        EXPECT_EQ(r.status, 409) << f << ": " << r.describe();
        EXPECT_EQ(r.error_code(), "not_ready") << f;
    }
    EXPECT_EQ(server.post(self + ":cancel", "", "").status, 200);
    server.wait_finished(id, 3);
    const Reply after = server.get(self + "/image.png");
    EXPECT_EQ(after.status, 409) << "a canceled job has no final image: " << after.describe();
}

}  // namespace
}  // namespace mist::test
