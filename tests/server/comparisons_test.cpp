// /v1/comparisons on the real `mist serve`: a comparison runs on the job queue, serves its
// report and images, gives the numbers `mist compare` gives for the same inputs, rejects bad
// requests with JSON pointers, can be canceled, and survives kill -9.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include "tests/server/server_fixture.h"

namespace mist::test {
namespace {

namespace fs = std::filesystem;

json wait_comparison(const MistServer& server, int64_t id,
                     const std::function<bool(const json&)>& pred, double timeout_s) {
    const double end = now_s() + timeout_s;
    json last;
    while (now_s() < end) {
        const Reply r = server.get("/v1/comparisons/" + std::to_string(id));
        if (r.status == 200) {
            last = r.json_body();
            if (pred(last)) return last;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    throw std::runtime_error("comparison " + std::to_string(id) + " timed out: " + last.dump() +
                             "\n" + server.log_tail());
}

json wait_comparison_finished(const MistServer& server, int64_t id, double timeout_s = 60) {
    return wait_comparison(
        server, id, [](const json& j) { return is_finished_status(j["status"]); }, timeout_s);
}

/// The small Cornell box with its settings inside, so that the CLI reads the same file.
json tiny_scene() {
    json scene = cornell_scene(16, 16);
    scene["settings"] = {{"max_depth", 3}};
    return scene;
}

json tiny_comparison() {
    return {{"scene", tiny_scene()},           {"settings", {{"seed", 7}}},
            {"strategies", {"cosine", "mis"}}, {"budget", {{"spp", 8}}},
            {"reference", {{"spp", 32}}},      {"name", "tiny"}};
}

int64_t submit_comparison(const MistServer& server, const json& body) {
    const Reply r = server.post_json("/v1/comparisons", body);
    if (r.status != 202) throw std::runtime_error("POST /v1/comparisons: " + r.describe());
    const int64_t id = job_id(r.json_body());
    EXPECT_EQ(r.header("Location"), "/v1/comparisons/" + std::to_string(id));
    return id;
}

std::string read_file(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::ostringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

TEST(ServerComparisons, RunsServesOutputsAndMatchesTheCli) {
    const fs::path dir = fresh_test_dir();
    MistServer server(dir / "data", {"--workers", "1", "--threads", "2"});
    server.start();
    const int64_t id = submit_comparison(server, tiny_comparison());

    // Ids are shared with jobs, but a comparison is not a job.
    EXPECT_EQ(server.get("/v1/jobs/" + std::to_string(id)).status, 404);
    const json done = wait_comparison_finished(server, id);
    ASSERT_EQ(done["status"], "succeeded") << done.dump();
    EXPECT_EQ(done["kind"], "comparison");
    EXPECT_DOUBLE_EQ(done["progress"]["fraction"].get<double>(), 1.0);
    EXPECT_EQ(done["progress"]["total"], 32 + 2 * 8);
    ASSERT_EQ(done["strategies"].size(), 2u) << done.dump();
    for (const json& s : done["strategies"]) {
        EXPECT_GE(s["relmse"].get<double>(), 0.0) << s.dump();
        EXPECT_GE(s["consistency"].get<double>(), 0.0);
        EXPECT_LE(s["consistency"].get<double>(), 1.0);
        EXPECT_EQ(s["spp"], 8);
    }
    EXPECT_EQ(done["strategies"][0]["name"], "cosine");
    EXPECT_EQ(done["strategies"][1]["name"], "mis");
    EXPECT_EQ(server.get("/v1/jobs").json_body()["jobs"].size(), 0u)
        << "comparisons are listed as jobs";

    const std::string self = "/v1/comparisons/" + std::to_string(id);
    const std::map<std::string, std::string> files = {{"grid.png", "image/png"},
                                                      {"convergence.svg", "image/svg+xml"},
                                                      {"report.html", "text/html; charset=utf-8"},
                                                      {"report.json", "application/json"},
                                                      {"cosine.exr", "image/x-exr"},
                                                      {"cosine.png", "image/png"},
                                                      {"mis_error.png", "image/png"},
                                                      {"reference.exr", "image/x-exr"}};
    for (const auto& [file, type] : files) {
        const Reply r = server.get(self + "/" + file);
        EXPECT_EQ(r.status, 200) << file << ": " << r.describe();
        EXPECT_EQ(r.header("Content-Type"), type) << file;
        EXPECT_GT(r.body.size(), 20u) << file;
    }
    EXPECT_EQ(done["links"].value("grid.png", ""), self + "/grid.png");
    EXPECT_EQ(done["strategies"][0]["links"].value("exr", ""), self + "/cosine.exr");
    EXPECT_NE(server.get(self + "/convergence.svg").body.find("<svg"), std::string::npos);
    EXPECT_EQ(server.get(self + "/nosuch.png").status, 404);
    const json report = server.get(self + "/report.json").json_body();
    ASSERT_EQ(report["strategies"].size(), 2u);

    // The CLI on the same scene, seed and budget gives the same numbers.
    std::ofstream(dir / "scene.json") << tiny_scene().dump(2);
    const std::string cmd =
        std::string(MIST_BINARY) + " compare " + (dir / "scene.json").string() +
        " --strategies cosine,mis --spp 8 --reference-spp 32 --seed 7 --threads 2 -o " +
        (dir / "cli").string() + " > " + (dir / "cli.log").string() + " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << read_file(dir / "cli.log");
    const json cli = json::parse(read_file(dir / "cli" / "report.json"));
    ASSERT_EQ(cli["strategies"].size(), 2u);
    for (size_t i = 0; i < 2; ++i) {
        const json& a = report["strategies"][i];
        const json& b = cli["strategies"][i];
        EXPECT_EQ(a["name"], b["name"]);
        EXPECT_EQ(a["settings"], b["settings"]);
        for (const char* k :
             {"spp", "mse", "relmse", "smape", "mean_variance", "consistency", "biased"})
            EXPECT_EQ(a[k], b[k]) << a["name"] << "." << k;
    }
    EXPECT_EQ(report["reference"]["settings"], cli["reference"]["settings"]);
}

TEST(ServerComparisons, ListedAndStreamedLikeJobs) {
    MistServer server(fresh_test_dir() / "data", {"--workers", "1", "--threads", "2"});
    server.start();
    const int64_t job = job_id(server.submit(cornell_job(8, 8, 2)));
    json body = tiny_comparison();
    const int64_t first = submit_comparison(server, body);
    body["name"] = "second";
    const int64_t second = submit_comparison(server, body);

    // The event stream of the second runs until it has finished: status events from queued to
    // succeeded, progress that never goes back, and data that is the comparison resource.
    httplib::Client c = server.client(60);
    std::string stream;
    const auto res = c.Get("/v1/comparisons/" + std::to_string(second) + "/events",
                           [&](const char* d, size_t n) {
                               stream.append(d, n);
                               return true;
                           });
    ASSERT_TRUE(res) << httplib::to_string(res.error());
    EXPECT_EQ(res->status, 200);
    EXPECT_EQ(res->get_header_value("Content-Type").rfind("text/event-stream", 0), 0u);
    std::string last_status;
    int64_t last_done = -1;
    int progress_events = 0;
    for (const auto& [event, data] : parse_sse(stream)) {
        const json d = json::parse(data);
        if (event == "status") {
            EXPECT_EQ(job_id(d), second);
            EXPECT_EQ(d["kind"], "comparison");
            last_status = d["status"];
        } else if (event == "progress") {
            ++progress_events;
            EXPECT_GE(d["done"].get<int64_t>(), last_done) << stream;
            last_done = d["done"];
        } else {
            ADD_FAILURE() << "unexpected event " << event;
        }
    }
    EXPECT_EQ(last_status, "succeeded") << stream;
    EXPECT_EQ(last_done, 32 + 2 * 8);
    EXPECT_GE(progress_events, 2) << stream;
    EXPECT_EQ(server.get("/v1/comparisons/" + std::to_string(job) + "/events").status, 404)
        << "a job's events are not a comparison's";

    // Listing: comparisons only, newest first, paged, filtered by status.
    wait_comparison_finished(server, first);
    const json all = server.get("/v1/comparisons").json_body();
    ASSERT_EQ(all["comparisons"].size(), 2u) << all.dump();
    EXPECT_EQ(job_id(all["comparisons"][0]), second);
    EXPECT_EQ(job_id(all["comparisons"][1]), first);
    EXPECT_EQ(all["comparisons"][0]["strategies"][1]["name"], "mis");
    const json page = server.get("/v1/comparisons?limit=1").json_body();
    ASSERT_EQ(page["comparisons"].size(), 1u);
    EXPECT_EQ(page["next"], "/v1/comparisons?limit=1&before=" + std::to_string(second));
    const json rest = server.get(page["next"].get<std::string>()).json_body();
    ASSERT_EQ(rest["comparisons"].size(), 1u);
    EXPECT_EQ(job_id(rest["comparisons"][0]), first);
    EXPECT_EQ(server.get("/v1/comparisons?status=queued").json_body()["comparisons"].size(), 0u);
    EXPECT_EQ(server.get("/v1/comparisons?status=nope").status, 400);
    EXPECT_EQ(server.get("/v1/comparisons?limit=0").status, 400);
    EXPECT_EQ(server.get("/v1/jobs").json_body()["jobs"].size(), 1u);
}

TEST(ServerComparisons, InvalidRequestsAreLocated) {
    const fs::path dir = fresh_test_dir();
    MistServer server(dir / "data", {"--workers", "1"});
    server.start();
    auto expect_error = [&](json body, const std::string& path, const std::string& fragment) {
        const Reply r = server.post_json("/v1/comparisons", body);
        EXPECT_EQ(r.status, 422) << r.describe();
        if (r.status != 422) return;
        const json e = r.json_body()["error"];
        EXPECT_EQ(e.value("path", ""), path) << r.describe();
        EXPECT_NE(e.value("message", "").find(fragment), std::string::npos) << r.describe();
    };
    json body = tiny_comparison();
    body["strategies"] = {"cosine", "mis", "mis2"};
    expect_error(body, "/strategies/2", "unknown strategy 'mis2'; did you mean 'mis'?");
    body = tiny_comparison();
    body["strategies"] = {"cosine", {{"name", "deep"}, {"settings", {{"nee", "sometimes"}}}}};
    expect_error(body, "/strategies/1/settings/nee", "");
    body["strategies"] = json::array();
    expect_error(body, "/strategies", "non-empty");
    body = tiny_comparison();
    body["budget"] = {{"spp", 8}, {"seconds", 1}};
    expect_error(body, "/budget", "give exactly one of spp or seconds");
    body = tiny_comparison();
    body["reference"] = {{"job", "999"}};
    expect_error(body, "/reference/job", "not a render job");
    body = tiny_comparison();
    body.erase("scene");
    expect_error(body, "/scene", "exactly one of scene");
    EXPECT_EQ(server.post("/v1/comparisons", "{", "application/json").status, 400);
    // A render job's id is not a comparison.
    const int64_t job = job_id(server.submit(cornell_job(16, 16, 1)));
    EXPECT_EQ(server.get("/v1/comparisons/" + std::to_string(job)).status, 404);
    EXPECT_EQ(server.post("/v1/comparisons/" + std::to_string(job) + ":cancel", "").status, 404);
}

TEST(ServerComparisons, ReferenceFromARenderJobAndCustomStrategy) {
    const fs::path dir = fresh_test_dir();
    MistServer server(dir / "data", {"--workers", "1", "--threads", "2"});
    server.start();
    json render = cornell_job(16, 16, 32);
    const int64_t ref = job_id(server.submit(render));
    ASSERT_EQ(server.wait_finished(ref)["status"], "succeeded");
    json body = tiny_comparison();
    body["reference"] = {{"job", std::to_string(ref)}};
    body["strategies"] = {"nee",
                          {{"name", "deep mis"}, {"settings", {{"nee", "mis"}, {"max_depth", 4}}}}};
    const int64_t id = submit_comparison(server, body);
    const json done = wait_comparison_finished(server, id);
    ASSERT_EQ(done["status"], "succeeded") << done.dump();
    EXPECT_FALSE(done.contains("stats")) << "the resource has no raw stats";
    const json report =
        server.get("/v1/comparisons/" + std::to_string(id) + "/report.json").json_body();
    EXPECT_EQ(report["reference"]["source"], "file");
    EXPECT_EQ(report["strategies"][1]["name"], "deep mis");
    EXPECT_EQ(report["strategies"][1]["settings"]["max_depth"], 4);
    EXPECT_EQ(server.get("/v1/comparisons/" + std::to_string(id) + "/deep_mis.exr").status, 200);

    // A reference of another size is refused up front.
    json small = cornell_job(8, 8, 4);
    const int64_t other = job_id(server.submit(small));
    ASSERT_EQ(server.wait_finished(other)["status"], "succeeded");
    body["reference"] = {{"job", other}};
    const Reply r = server.post_json("/v1/comparisons", body);
    EXPECT_EQ(r.status, 422) << r.describe();
}

json long_comparison(int spp) {
    json scene = cornell_scene(32, 32);
    scene["settings"] = {{"max_depth", 3}};
    return {{"scene", scene}, {"strategies", {"cosine"}}, {"budget", {{"spp", spp}}}};
}

TEST(ServerComparisons, CancelWhileRunning) {
    const fs::path dir = fresh_test_dir();
    MistServer server(dir / "data", {"--workers", "1", "--threads", "1"});
    server.start();
    const int64_t id = submit_comparison(server, long_comparison(65536));
    wait_comparison(
        server, id, [](const json& j) { return j["progress"]["done"].get<int64_t>() > 0; }, 20);
    const Reply c = server.post("/v1/comparisons/" + std::to_string(id) + ":cancel", "");
    ASSERT_EQ(c.status, 200) << c.describe();
    const json done = wait_comparison_finished(server, id, 10);
    EXPECT_EQ(done["status"], "canceled");
    EXPECT_EQ(server.get("/v1/comparisons/" + std::to_string(id) + "/report.json").status, 409);
    EXPECT_EQ(server.del("/v1/comparisons/" + std::to_string(id)).status, 204);
    EXPECT_EQ(server.get("/v1/comparisons/" + std::to_string(id)).status, 404);
}

// A shutdown checkpoints a running comparison: after the restart it goes on from there (the
// reference and the strategy's completed passes are not rendered again), and its checkpoint
// files are gone once it has succeeded.
TEST(ServerComparisons, ResumesFromItsCheckpointsAfterAShutdown) {
    if (testing_postgresql_store())
        GTEST_SKIP() << "a restart on the same data folder; on a farm, another serve takes over "
                        "(tests/farm/)";
    const fs::path dir = fresh_test_dir();
    MistServer server(dir / "data", {"--workers", "1", "--threads", "1"});
    server.start();
    const int spp = spp_for_seconds(1.0, measure_samples_per_second(server));
    json body = long_comparison(spp);
    body["reference"] = {{"spp", spp}};
    const int64_t id = submit_comparison(server, body);
    // Progress counts the reference's spp first: beyond them, the strategy is rendering.
    wait_comparison(
        server, id, [&](const json& j) { return j["progress"]["done"].get<int64_t>() > spp; }, 30);
    EXPECT_EQ(server.terminate(), 0);
    const fs::path checkpoints = dir / "data" / "jobs" / std::to_string(id) / "checkpoints";
    EXPECT_TRUE(fs::exists(checkpoints / "stage-0.json"));
    EXPECT_TRUE(fs::exists(checkpoints / "stage-1.json"));

    server.start();
    const json done = wait_comparison_finished(server, id, 60);
    EXPECT_EQ(done["status"], "succeeded") << done.dump();
    EXPECT_EQ(done["attempts"], 2);
    EXPECT_EQ(done["strategies"][0]["spp"], spp);
    EXPECT_NE(server.log_tail(100000).find("comparison resumed 2 stage(s) from checkpoints"),
              std::string::npos)
        << server.log_tail();
    EXPECT_FALSE(fs::exists(checkpoints));
    EXPECT_EQ(server.get("/v1/comparisons/" + std::to_string(id) + "/report.json").status, 200);
}

// A comparison that fails after a restart (here: its reference job's image is gone) will not go
// on: its checkpoints go with it instead of staying on disk until the job is deleted.
TEST(ServerComparisons, FailingAfterARestartDropsItsCheckpoints) {
    if (testing_postgresql_store())
        GTEST_SKIP() << "a restart on the same data folder; on a farm, another serve takes over "
                        "(tests/farm/)";
    const fs::path dir = fresh_test_dir();
    MistServer server(dir / "data", {"--workers", "1", "--threads", "1"});
    server.start();
    const int64_t ref = job_id(server.submit(cornell_job(32, 32, 4, 3)));
    ASSERT_EQ(server.wait_finished(ref)["status"], "succeeded");
    json body = long_comparison(65536);
    body["reference"] = {{"job", ref}};
    const int64_t id = submit_comparison(server, body);
    wait_comparison(
        server, id, [](const json& j) { return j["progress"]["done"].get<int64_t>() > 0; }, 20);
    EXPECT_EQ(server.terminate(), 0);
    const fs::path checkpoints = dir / "data" / "jobs" / std::to_string(id) / "checkpoints";
    ASSERT_TRUE(fs::exists(checkpoints / "stage-0.json"));
    ASSERT_TRUE(fs::remove(dir / "data" / "jobs" / std::to_string(ref) / "image.exr"));

    server.start();
    const json done = wait_comparison_finished(server, id, 30);
    EXPECT_EQ(done["status"], "failed") << done.dump();
    EXPECT_EQ(done.dump().find(dir.string()), std::string::npos) << "no server paths in the error";
    EXPECT_NE(done.dump().find("/reference/job: job " + std::to_string(ref) + " has no image.exr"),
              std::string::npos)
        << done.dump();
    EXPECT_FALSE(fs::exists(checkpoints));
}

TEST(ServerComparisons, FinishesAfterKill9AndRestart) {
    if (testing_postgresql_store())
        GTEST_SKIP() << "a restart on the same data folder; on a farm, another serve takes over "
                        "(tests/farm/)";
    const fs::path dir = fresh_test_dir();
    MistServer server(dir / "data", {"--workers", "1", "--threads", "1"});
    server.start();
    const int spp = spp_for_seconds(1.5, measure_samples_per_second(server));
    const int64_t id = submit_comparison(server, long_comparison(spp));
    wait_comparison(
        server, id, [](const json& j) { return j["progress"]["done"].get<int64_t>() > 0; }, 20);
    server.kill9();
    server.start();
    const json done = wait_comparison_finished(server, id, 60);
    EXPECT_EQ(done["status"], "succeeded") << done.dump();
    EXPECT_EQ(done["attempts"], 2);
    EXPECT_EQ(done["strategies"][0]["spp"], spp);
    EXPECT_EQ(server.get("/v1/comparisons/" + std::to_string(id) + "/grid.png").status, 200);
}

}  // namespace
}  // namespace mist::test
