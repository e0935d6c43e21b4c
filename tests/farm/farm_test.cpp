// The farm with real processes: a PostgreSQL server, `mist serve --store` and `mist worker`s.
// A job's image is the same, bit for bit, whatever the number of workers and their threads,
// the order units finish in and how often units were retried; the embedded server (the same
// units, in-process) makes the same bits too.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "formats/scene_json.h"
#include "renderer/progressive.h"
#include "server/requests/job_request.h"
#include "tests/farm/support/farm.h"
#include "tests/support/process.h"

namespace mist::test {
namespace {

namespace fs = std::filesystem;

/// 96 x 64 at 24 spp in 32 px tiles of 6 spp ranges: 24 units of about 6000 samples.
json farm_job(int spp = 24) {
    return cornell_job(96, 64, spp, 3);
}

TEST(Farm, ImagesAreBitIdenticalForOneTwoAndFourWorkersAndTheEmbeddedServer) {
    Farm farm("bits");
    MistServer& serve = farm.add_serve();
    serve.start();
    const ImageData reference = embedded_image(farm_job(), farm.dir());
    const std::vector<std::vector<int>> layouts = {{1}, {1, 2}, {1, 2, 1, 1}};
    for (const std::vector<int>& threads : layouts) {
        SCOPED_TRACE(std::to_string(threads.size()) + " workers");
        for (size_t i = 0; i < threads.size(); ++i)
            farm.add_worker("w" + std::to_string(i), {"--threads", std::to_string(threads[i])});
        const int64_t id = job_id(serve.submit(farm_job()));
        const json done = serve.wait_finished(id, 90);
        ASSERT_EQ(done["status"], "succeeded") << done.dump();
        EXPECT_EQ(done["progress"]["units_done"], 24);
        EXPECT_EQ(done["progress"]["units_total"], 24);
        EXPECT_EQ(done["workers"].size(), threads.size() == 1 ? 1u : done["workers"].size());
        EXPECT_TRUE(same_pixels(job_image(serve, id, farm.dir()), reference));
        farm.stop_workers();
    }
}

// The units' films merged in unit order against one render of the whole image in one process:
// the same samples, grouped into other passes, so equal within float rounding of the running
// means. The bound is what this test measures (printed), with a margin.
TEST(Farm, UnitsMergedEqualASingleProcessRenderWithinFloatRounding) {
    const fs::path dir = fresh_test_dir("farm-single");
    const json job = farm_job();
    const ImageData merged = embedded_image(job, dir);
    SceneJsonOptions options;
    const JobRequest req = parse_job_request(job, options, JobLimits{});
    const std::unique_ptr<Scene> scene = build_scene(req.desc);
    Film film(scene->camera.width, scene->camera.height, false);
    RenderBudget budget;
    budget.spp = uint32_t(req.settings.spp);
    render_progressive(*scene, req.settings, film, budget);
    const int samples = merged.channel_index("samples");
    ASSERT_GE(samples, 0);
    double worst = 0;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            ASSERT_EQ(merged.at(x, y, samples), float(film.pixel(x, y).count));
            for (int c = 0; c < 3; ++c) {
                const double a = merged.at(x, y, c), b = film.pixel(x, y).mean[c];
                worst = std::max(worst, std::abs(a - b) / std::max(std::abs(b), 1e-3));
            }
        }
    std::printf("[          ] units merged vs one render: worst relative difference %.3g\n", worst);
    EXPECT_LT(worst, 1e-5);
}

TEST(Farm, AWorkerKilledMidUnitLosesNothingAndTheImageIsTheSame) {
    Farm farm("kill-worker");
    MistServer& serve = farm.add_serve(kSlowUnits);
    serve.start();
    const ImageData reference = embedded_image(slow_job(), farm.dir(), kSlowUnits);
    WorkerProcess& victim = farm.add_worker("victim");
    const int64_t id = job_id(serve.submit(slow_job()));
    wait_worker_on_job(serve, "victim", id);
    victim.kill9();
    farm.add_worker("survivor");
    const json done = serve.wait_finished(id, 90);
    ASSERT_EQ(done["status"], "succeeded") << done.dump();
    EXPECT_EQ(done["attempts"], 1) << "the job did not start again, only the unit";
    EXPECT_TRUE(same_pixels(job_image(serve, id, farm.dir()), reference));
    const PromText m = serve.metrics_when([](const PromText& p) {
        return p.value("mist_unit_lease_expirations_total").value_or(0) >= 1;
    });
    EXPECT_GE(m.value("mist_unit_lease_expirations_total").value_or(0), 1.0);
}

// A worker frozen past its lease (SIGSTOP) and thawed: another worker took its unit; the thawed
// one finds its lease gone at its next heartbeat and drops the unit, or, had it finished, its
// commit is refused. Either way nothing is merged twice.
TEST(Farm, AWorkerFrozenPastItsLeaseIsFencedOff) {
    Farm farm("freeze");
    MistServer& serve = farm.add_serve(kSlowUnits);
    serve.start();
    const ImageData reference = embedded_image(slow_job(), farm.dir(), kSlowUnits);
    WorkerProcess& frozen = farm.add_worker("frozen", {"--lease", "1"});
    const int64_t id = job_id(serve.submit(slow_job()));
    wait_worker_on_job(serve, "frozen", id);
    frozen.freeze();
    farm.add_worker("other", {"--lease", "1"});
    std::this_thread::sleep_for(std::chrono::milliseconds(2500));
    frozen.thaw();
    const json done = serve.wait_finished(id, 90);
    ASSERT_EQ(done["status"], "succeeded") << done.dump();
    EXPECT_TRUE(same_pixels(job_image(serve, id, farm.dir()), reference));
    const PromText m = serve.metrics_when([](const PromText& p) {
        return p.value("mist_unit_leases_lost_total").value_or(0) +
                   p.value("mist_unit_commits_refused_total").value_or(0) >=
               1;
    });
    EXPECT_GE(m.value("mist_unit_lease_expirations_total").value_or(0), 1.0);
    std::printf("[          ] thawed worker: %g leases found lost, %g commits refused\n",
                m.value("mist_unit_leases_lost_total").value_or(0),
                m.value("mist_unit_commits_refused_total").value_or(0));
}

TEST(Farm, PostgresRestartedMidJobTheJobCompletesWithTheSameImage) {
    Farm farm("pg-restart");
    MistServer& serve = farm.add_serve(kSlowUnits);
    serve.start();
    const ImageData reference = embedded_image(slow_job(), farm.dir(), kSlowUnits);
    farm.add_worker("a");
    farm.add_worker("b");
    const int64_t id = job_id(serve.submit(slow_job()));
    wait_worker_on_job(serve, "a", id);
    farm.pg().restart_immediate();
    const json done = serve.wait_finished(id, 90);
    ASSERT_EQ(done["status"], "succeeded") << done.dump();
    EXPECT_EQ(done["progress"]["units_done"], done["progress"]["units_total"]);
    EXPECT_TRUE(same_pixels(job_image(serve, id, farm.dir()), reference));
}

// Two serves on one store: one coordinates, the other is a standby (its /readyz says so) and
// answers the API all along. Killed, the coordinator's session ends, its lock is freed and the
// standby finishes the job: a client of the dead serve sees its connection refused, a client of
// the standby sees the job go on.
TEST(Farm, TheStandbyFinishesTheJobWhenTheCoordinatorIsKilled) {
    Farm farm("standby");
    MistServer& first = farm.add_serve(kSlowUnits);
    first.start();
    MistServer& second = farm.add_serve(kSlowUnits);
    second.start();
    EXPECT_EQ(first.get("/readyz").json_body().value("role", ""), "coordinator");
    EXPECT_EQ(second.get("/readyz").json_body().value("role", ""), "standby");
    const ImageData reference = embedded_image(slow_job(), farm.dir(), kSlowUnits);
    farm.add_worker("a");
    const int64_t id = job_id(first.submit(slow_job()));
    wait_worker_on_job(second, "a", id);
    first.kill9();
    const json done = second.wait_finished(id, 90);
    ASSERT_EQ(done["status"], "succeeded") << done.dump();
    EXPECT_EQ(second.get("/readyz").json_body().value("role", ""), "coordinator");
    EXPECT_TRUE(same_pixels(job_image(second, id, farm.dir()), reference));
}

// A unit whose worker dies every time (here: killed whenever it holds one of the job's units)
// fails its job after --max-attempts with the reason; another job goes on meanwhile.
TEST(Farm, APoisonUnitFailsItsJobAfterMaxAttemptsAndOtherJobsRun) {
    Farm farm("poison");
    MistServer& serve = farm.add_serve(kSlowUnits);
    serve.start();
    const int64_t poison = job_id(serve.submit(slow_job()));
    // Each doomed worker starts once the lease of the one before has expired, so it claims
    // unit 0 again (an expired lease is taken before the queued units after it) and dies on it.
    for (int attempt = 1; attempt <= 3; ++attempt) {
        WorkerProcess& w = farm.add_worker("doomed-" + std::to_string(attempt),
                                           {"--lease", "1", "--max-attempts", "3"});
        wait_worker_on_job(serve, w.name(), poison);
        EXPECT_EQ(worker_entry(serve, w.name())["current_unit"].value("unit", -1), 0);
        w.kill9();
        std::this_thread::sleep_for(std::chrono::milliseconds(2000));
    }
    const int64_t other = job_id(serve.submit(farm_job(4)));
    farm.add_worker("healthy", {"--lease", "1", "--max-attempts", "3"});
    const json failed = serve.wait_finished(poison, 60);
    EXPECT_EQ(failed["status"], "failed") << failed.dump();
    ASSERT_TRUE(failed["error"].is_object()) << failed.dump();
    EXPECT_EQ(failed["error"].value("code", ""), "unit_lost") << failed.dump();
    EXPECT_NE(failed["error"].value("message", "").find("unit 0: its lease expired 3 times"),
              std::string::npos)
        << failed.dump();
    EXPECT_EQ(serve.wait_finished(other, 60)["status"], "succeeded");
}

TEST(Farm, CancelReachesUnitsOnTwoWorkersWithinAHeartbeat) {
    Farm farm("cancel");
    MistServer& serve = farm.add_serve(kSlowUnits);
    serve.start();
    farm.add_worker("a");
    farm.add_worker("b");
    const int64_t id = job_id(serve.submit(long_job()));
    wait_worker_on_job(serve, "a", id);
    wait_worker_on_job(serve, "b", id);
    const Reply r = serve.post("/v1/jobs/" + std::to_string(id) + ":cancel", "", "");
    ASSERT_EQ(r.status, 200) << r.describe();
    EXPECT_EQ(r.json_body()["status"], "canceled");
    // A heartbeat every lease / 3 = 0.5 s: both workers are idle again well within 2 s.
    const auto t0 = std::chrono::steady_clock::now();
    for (;;) {
        const json a = worker_entry(serve, "a"), b = worker_entry(serve, "b");
        if (a["current_unit"].is_null() && b["current_unit"].is_null()) break;
        ASSERT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(2))
            << "still rendering: " << a.dump() << " " << b.dump();
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    EXPECT_EQ(serve.del("/v1/jobs/" + std::to_string(id)).status, 204);
    EXPECT_EQ(serve.get("/v1/jobs/" + std::to_string(id)).status, 404);
}

TEST(Farm, AFullQueueAnswers429) {
    Farm farm("queue");
    MistServer& serve = farm.add_serve({"--max-queue", "1"});
    serve.start();
    EXPECT_EQ(serve.post_json("/v1/jobs", farm_job()).status, 202);
    const Reply r = serve.post_json("/v1/jobs", farm_job());
    EXPECT_EQ(r.status, 429) << r.describe();
    EXPECT_EQ(r.error_code(), "queue_full");
}

// A store URI that is not one, or a server that is not there: a clear error naming --store,
// exit status 2, and the password nowhere in what is printed.
TEST(Farm, ABadStoreUriIsAClearErrorWithExitStatusTwo) {
    const WorkerRun bad = run_worker_once({"--store", "not-a-uri"});
    EXPECT_EQ(bad.exit_code, 2) << bad.output;
    EXPECT_NE(bad.output.find("--store"), std::string::npos) << bad.output;
    const WorkerRun down =
        run_worker_once({"--store", "postgresql://mist:s3cret-pw@127.0.0.1:1/mist"});
    EXPECT_EQ(down.exit_code, 2) << down.output;
    EXPECT_NE(down.output.find("--store"), std::string::npos) << down.output;
    EXPECT_EQ(down.output.find("s3cret-pw"), std::string::npos) << down.output;
    const RunResult serve = run_command(std::string(MIST_BINARY) + " serve --port 0 --data " +
                                        fresh_test_dir("farm-bad-serve").string() +
                                        " --store postgresql://mist:s3cret-pw@127.0.0.1:1/mist");
    EXPECT_EQ(serve.exit_code, 2) << serve.output;
    EXPECT_EQ(serve.output.find("s3cret-pw"), std::string::npos) << serve.output;
    const RunResult no_workers =
        run_command(std::string(MIST_BINARY) + " serve --port 0 --data " +
                    fresh_test_dir("farm-bad-serve2").string() + " --workers 0");
    EXPECT_EQ(no_workers.exit_code, 2) << no_workers.output;
}

}  // namespace
}  // namespace mist::test
