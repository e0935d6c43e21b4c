// A farm's files live in its database: every `mist serve` on it answers for every job's images,
// previews and comparison outputs, whichever serve merged or wrote them, and a delete through
// any serve removes them for all.
#include <gtest/gtest.h>

#include <thread>

#include "server/store/pg_connection.h"
#include "tests/farm/support/farm.h"

namespace mist::test {
namespace {

namespace fs = std::filesystem;

std::string job_path(int64_t id) {
    return "/v1/jobs/" + std::to_string(id);
}

int64_t stored_files(Farm& farm, int64_t id) {
    server::PgConnection c = server::PgConnection::connect(farm.pg().uri(), 5);
    return c.exec_params("SELECT COUNT(*) FROM mist_files WHERE job_id = $1", {id}).int64(0, 0);
}

/// The body of `path` from `server`, which must answer 200.
std::string fetch(const MistServer& server, const std::string& path) {
    const Reply r = server.get(path);
    if (r.status != 200) throw std::runtime_error("GET " + path + ": " + r.describe());
    return r.body;
}

// A render coordinated by one serve: the standby (which merged nothing) serves the preview while
// units still come in, then the same bytes as the coordinator for every image.
TEST(FarmFiles, TheStandbyServesTheSameImagesAndPreviewsAsTheCoordinator) {
    Farm farm("files-render");
    MistServer& coordinator = farm.add_serve(kSlowUnits);
    coordinator.start();
    MistServer& standby = farm.add_serve(kSlowUnits);
    standby.start();
    ASSERT_EQ(coordinator.get("/readyz").json_body().value("role", ""), "coordinator");
    ASSERT_EQ(standby.get("/readyz").json_body().value("role", ""), "standby");
    farm.add_worker("a");
    // 64 x 64 at 2048 spp of unbounded paths: 16 units of a fraction of a second each.
    const int64_t id = job_id(coordinator.submit(cornell_job(64, 64, 2048, -1)));
    const std::string self = job_path(id);

    // A preview, fetched from the standby between two looks that find the job running.
    bool preview_while_running = false;
    for (const double end = now_s() + 30; !preview_while_running && now_s() < end;) {
        if (standby.job(id)["status"] == "succeeded") break;
        const Reply r = standby.get(self + "/preview.png");
        if (r.status == 200) {
            EXPECT_EQ(r.header("Content-Type"), "image/png");
            EXPECT_EQ(r.body.substr(1, 3), "PNG") << "not a PNG";
            preview_while_running = standby.job(id)["status"] == "running";
        } else {
            EXPECT_EQ(r.status, 404) << r.describe();
            EXPECT_EQ(r.error_code(), "not_ready") << r.describe();
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    EXPECT_TRUE(preview_while_running) << "no preview from the standby while the job ran";
    EXPECT_EQ(standby.get(self + "/image.exr").status, 409) << "an image before it succeeded";

    ASSERT_EQ(standby.wait_finished(id, 60)["status"], "succeeded");
    for (const char* file : {"image.exr", "image.png", "preview.png"}) {
        const std::string from_coordinator = fetch(coordinator, self + "/" + file);
        EXPECT_FALSE(from_coordinator.empty()) << file;
        EXPECT_TRUE(fetch(standby, self + "/" + file) == from_coordinator) << file << " differs";
    }
    EXPECT_TRUE(fetch(standby, self + "/preview.png") == fetch(standby, self + "/image.png"))
        << "the final image did not replace the preview";
    const ImageData image = job_image(standby, id, farm.dir());
    EXPECT_EQ(image.width, 64);
    EXPECT_GE(image.channel_index("samples"), 0);
    // Nothing is served from a data folder: the images are in the store alone.
    for (MistServer* s : {&coordinator, &standby})
        EXPECT_FALSE(fs::exists(s->data_dir() / "jobs" / std::to_string(id) / "image.exr"));
    EXPECT_EQ(stored_files(farm, id), 3);

    EXPECT_EQ(standby.del(self).status, 204);
    for (MistServer* s : {&coordinator, &standby}) {
        EXPECT_EQ(s->get(self).status, 404);
        for (const char* file : {"image.exr", "image.png", "preview.png"})
            EXPECT_EQ(s->get(self + "/" + file).status, 404) << file;
    }
    EXPECT_EQ(stored_files(farm, id), 0);
}

// Comparisons run on a serve's in-process workers (they need a data folder): here on the
// standby, with its reference the image of a render job that the coordinator merged. The
// coordinator serves every output, byte for byte what the standby serves.
TEST(FarmFiles, AComparisonRunByOneServeIsServedByTheOther) {
    Farm farm("files-comparison");
    MistServer& coordinator = farm.add_serve();
    coordinator.start();
    MistServer& runner = farm.add_serve({"--workers", "1", "--threads", "2"});
    runner.start();
    ASSERT_EQ(coordinator.get("/readyz").json_body().value("role", ""), "coordinator");
    const int64_t ref = job_id(coordinator.submit(cornell_job(16, 16, 32)));
    ASSERT_EQ(coordinator.wait_finished(ref, 30)["status"], "succeeded");

    json scene = cornell_scene(16, 16);
    scene["settings"] = {{"max_depth", 3}};
    const json body = {{"scene", scene},
                       {"settings", {{"seed", 7}}},
                       {"strategies", {"cosine", "mis"}},
                       {"budget", {{"spp", 8}}},
                       {"reference", {{"job", std::to_string(ref)}}}};
    const Reply submitted = coordinator.post_json("/v1/comparisons", body);
    ASSERT_EQ(submitted.status, 202) << submitted.describe();
    const int64_t id = job_id(submitted.json_body());
    const std::string self = "/v1/comparisons/" + std::to_string(id);
    json done;
    for (const double end = now_s() + 30; now_s() < end;) {
        done = coordinator.get(self).json_body();
        if (is_finished_status(done.value("status", ""))) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_EQ(done["status"], "succeeded") << done.dump() << runner.log_tail();

    EXPECT_EQ(coordinator.get(self + "/report.json").json_body()["reference"]["source"], "file");
    for (const char* file :
         {"grid.png", "report.html", "report.json", "convergence.svg", "cosine.exr", "cosine.png",
          "mis.exr", "mis_error.png", "reference.exr"}) {
        const std::string served = fetch(coordinator, self + "/" + file);
        EXPECT_GT(served.size(), 20u) << file;
        EXPECT_TRUE(fetch(runner, self + "/" + file) == served) << file << " differs";
    }
    EXPECT_EQ(coordinator.get(self + "/nosuch.png").status, 404);
    // The runner's folder held them only until they were stored.
    EXPECT_FALSE(fs::exists(runner.data_dir() / "jobs" / std::to_string(id) / "outputs"));

    EXPECT_EQ(runner.del(self).status, 204);
    for (MistServer* s : {&coordinator, &runner}) {
        EXPECT_EQ(s->get(self).status, 404);
        EXPECT_EQ(s->get(self + "/grid.png").status, 404);
    }
    EXPECT_EQ(stored_files(farm, id), 0);
}

}  // namespace
}  // namespace mist::test
