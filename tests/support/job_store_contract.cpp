#include "tests/support/job_store_contract.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace mist::test::store_contract {
namespace {

using namespace mist::server;
using nlohmann::json;

JobRecord job_named(const std::string& name, int priority = 0,
                    const std::string& kind = kKindRender) {
    JobRecord j;
    j.name = name;
    j.kind = kind;
    j.priority = priority;
    j.spec = {{"name", name}};
    j.created_at = 1.0;
    j.spp_total = 4;
    return j;
}

int64_t insert(JobStore& store, JobRecord job, int units) {
    std::vector<json> specs;
    for (int i = 0; i < units; ++i) specs.push_back({{"unit", i}});
    bool existed = false;
    return store.insert(std::move(job), specs, existed).id;
}

WorkerInfo worker(const std::string& name, const std::string& build = "b1") {
    WorkerInfo w;
    w.name = name;
    w.host = "host";
    w.threads = 1;
    w.version = "test";
    w.build = build;
    return w;
}

UnitOutput output(int unit, const std::string& bytes) {
    UnitOutput o;
    o.unit = unit;
    o.film = bytes;
    o.stats = {{"samples", 7}};
    o.seconds = 0.5;
    return o;
}

void sleep_s(double s) {
    std::this_thread::sleep_for(std::chrono::duration<double>(s));
}

void units_are_stored_with_their_job(JobStore& store) {
    JobRecord j = job_named("a");
    j.idempotency_key = "key-1";
    j.body_hash = "h";
    std::vector<json> specs = {{{"unit", 0}}, {{"unit", 1}}, {{"unit", 2}}};
    bool existed = true;
    const JobRecord stored = store.insert(j, specs, existed);
    EXPECT_FALSE(existed);
    EXPECT_EQ(stored.units_total, 3);
    EXPECT_EQ(store.unit_counts(stored.id).total, 3);
    EXPECT_EQ(store.unit_counts(stored.id).queued, 3);
    // A replay stores nothing more.
    const JobRecord again = store.insert(j, specs, existed);
    EXPECT_TRUE(existed);
    EXPECT_EQ(again.id, stored.id);
    EXPECT_EQ(store.unit_counts(stored.id).total, 3);
    EXPECT_EQ(store.count_jobs(JobStatus::Queued), 1);
    EXPECT_EQ(store.job_ids(JobStatus::Queued), std::vector<int64_t>{stored.id});
    EXPECT_TRUE(store.job_ids(JobStatus::Running).empty());
}

void claims_follow_priority_then_age_then_unit(JobStore& store) {
    const int64_t low = insert(store, job_named("low", 0), 2);
    const int64_t high = insert(store, job_named("high", 5), 2);
    const WorkerInfo w = worker("w");
    std::vector<std::pair<int64_t, int>> order;
    while (std::optional<ClaimedUnit> c = store.claim(w, 30, 3)) {
        order.push_back({c->lease.job_id, c->lease.unit});
        EXPECT_EQ(c->lease.attempt, 1);
        EXPECT_FALSE(c->took_expired);
        EXPECT_EQ(c->job.status, JobStatus::Running);
        EXPECT_EQ(c->unit, json({{"unit", c->lease.unit}}));
    }
    const std::vector<std::pair<int64_t, int>> expected = {
        {high, 0}, {high, 1}, {low, 0}, {low, 1}};
    EXPECT_EQ(order, expected);
    const JobRecord h = *store.get(high);
    EXPECT_EQ(h.status, JobStatus::Running);
    EXPECT_EQ(h.attempts, 1) << "a job starts once, not once per unit";
    EXPECT_EQ(h.build, "b1");
    EXPECT_GT(h.started_at, 0);
}

void a_job_is_rendered_by_one_build_and_kind_filters(JobStore& store) {
    const int64_t id = insert(store, job_named("a"), 2);
    const int64_t cmp = insert(store, job_named("c", 0, kKindComparison), 1);
    ASSERT_TRUE(store.claim(worker("w1", "build-1"), 30, 3));
    EXPECT_FALSE(store.claim(worker("w2", "build-2"), 30, 3))
        << "a worker of another build took a unit of a job build-1 renders";
    WorkerInfo c = worker("w3", "build-2");
    c.comparisons = true;
    const std::optional<ClaimedUnit> got = store.claim(c, 30, 3);
    ASSERT_TRUE(got);
    EXPECT_EQ(got->lease.job_id, cmp) << "only a worker that runs comparisons takes them";
    EXPECT_EQ(store.claim(worker("w4", "build-1"), 30, 3)->lease.job_id, id);
}

void commits_are_fenced_by_the_attempt(JobStore& store) {
    const int64_t id = insert(store, job_named("a"), 1);
    const ClaimedUnit c = *store.claim(worker("w"), 30, 3);
    UnitLease stale = c.lease;
    stale.attempt = c.lease.attempt + 1;
    EXPECT_FALSE(store.commit(stale, output(0, "x"))) << "a commit of another attempt";
    EXPECT_EQ(store.heartbeat(c.lease, 30), LeaseState::Held);
    const std::string bytes("\0\1\2binary\0", 10);
    EXPECT_TRUE(store.commit(c.lease, output(0, bytes)));
    EXPECT_FALSE(store.commit(c.lease, output(0, "again"))) << "a repeated commit";
    const std::optional<UnitOutput> out = store.unit_output(id, 0);
    ASSERT_TRUE(out);
    EXPECT_EQ(out->film, bytes) << "the first commit's bytes, exactly";
    EXPECT_EQ(out->stats, json({{"samples", 7}}));
    EXPECT_DOUBLE_EQ(out->seconds, 0.5);
    const UnitCounts n = store.unit_counts(id);
    EXPECT_EQ(n.done, 1);
    EXPECT_DOUBLE_EQ(n.seconds, 0.5);
    EXPECT_EQ(store.heartbeat(c.lease, 30), LeaseState::Lost) << "the unit is done";
    EXPECT_EQ(store.job_workers(id), std::vector<std::string>{"w"});
}

void an_expired_lease_passes_to_another_worker(JobStore& store) {
    const int64_t id = insert(store, job_named("a"), 1);
    const ClaimedUnit first = *store.claim(worker("w1"), 0.05, 3);
    EXPECT_FALSE(store.claim(worker("w2"), 30, 3)) << "a live lease was taken";
    sleep_s(0.15);
    const std::optional<ClaimedUnit> second = store.claim(worker("w2"), 30, 3);
    ASSERT_TRUE(second);
    EXPECT_TRUE(second->took_expired);
    EXPECT_EQ(second->lease.attempt, 2);
    EXPECT_EQ(store.heartbeat(first.lease, 30), LeaseState::Lost);
    EXPECT_FALSE(store.commit(first.lease, output(0, "late"))) << "the late commit merged";
    EXPECT_TRUE(store.commit(second->lease, output(0, "on time")));
    EXPECT_EQ(store.unit_output(id, 0)->film, "on time");
    EXPECT_EQ(store.get(id)->attempts, 1) << "the job did not start again";
}

void a_unit_whose_worker_dies_every_time_fails_its_job(JobStore& store) {
    const int64_t id = insert(store, job_named("poison"), 1);
    for (int i = 1; i <= 2; ++i) {
        const std::optional<ClaimedUnit> c = store.claim(worker("w" + std::to_string(i)), 0.02, 2);
        ASSERT_TRUE(c) << "attempt " << i;
        EXPECT_EQ(c->lease.attempt, i);
        sleep_s(0.06);
    }
    EXPECT_FALSE(store.claim(worker("w3"), 30, 2)) << "a unit lost twice was claimed again";
    const std::optional<UnitFailure> f = store.unit_failure(id);
    ASSERT_TRUE(f);
    EXPECT_EQ(f->code, "unit_lost");
    EXPECT_NE(f->message.find("2 times"), std::string::npos) << f->message;
    EXPECT_EQ(store.unit_counts(id).failed, 1);
}

void failures_retry_then_fail_and_keep_a_failing_worker_off(JobStore& store) {
    const int64_t id = insert(store, job_named("a"), 2);
    ClaimedUnit c = *store.claim(worker("bad"), 30, 3);
    store.fail_unit(c.lease, "internal_error", "boom 1", false, 3);
    EXPECT_EQ(store.unit_counts(id).queued, 2) << "a failed attempt is queued again";
    c = *store.claim(worker("bad"), 30, 3);
    EXPECT_EQ(c.lease.attempt, 2);
    store.fail_unit(c.lease, "internal_error", "boom 2", false, 3);
    EXPECT_FALSE(store.claim(worker("bad"), 30, 3)) << "two failures keep a worker off a job";
    c = *store.claim(worker("good"), 30, 3);
    EXPECT_EQ(c.lease.attempt, 3);
    store.fail_unit(c.lease, "internal_error", "boom 3", false, 3);
    const std::optional<UnitFailure> f = store.unit_failure(id);
    ASSERT_TRUE(f) << "max_attempts failures fail the unit";
    EXPECT_EQ(f->message, "boom 3");
    // A permanent failure (bad input) fails at once.
    const int64_t other = insert(store, job_named("b"), 1);
    c = *store.claim(worker("good"), 30, 3);
    ASSERT_EQ(c.lease.job_id, id) << "unit 1 of the first job comes first";
    c = *store.claim(worker("good"), 30, 3);
    ASSERT_EQ(c.lease.job_id, other);
    store.fail_unit(c.lease, "invalid_scene", "no such mesh", true, 3);
    EXPECT_EQ(store.unit_failure(other)->code, "invalid_scene");
}

void a_released_unit_is_queued_without_counting_the_attempt(JobStore& store) {
    const int64_t id = insert(store, job_named("a"), 1);
    const ClaimedUnit c = *store.claim(worker("w"), 30, 3);
    store.release_unit(c.lease);
    EXPECT_EQ(store.unit_counts(id).queued, 1);
    EXPECT_FALSE(store.commit(c.lease, output(0, "x"))) << "a released lease committed";
    EXPECT_EQ(store.claim(worker("w"), 30, 3)->lease.attempt, 1);
}

void a_finished_job_stops_its_units(JobStore& store) {
    const int64_t id = insert(store, job_named("a"), 2);
    const ClaimedUnit c = *store.claim(worker("w"), 30, 3);
    JobRecord j = *store.get(id);
    j.status = JobStatus::Canceled;
    store.update(j);
    EXPECT_EQ(store.heartbeat(c.lease, 30), LeaseState::Canceled);
    EXPECT_FALSE(store.claim(worker("w"), 30, 3)) << "a unit of a canceled job was claimed";
    store.remove_units(id);
    EXPECT_EQ(store.unit_counts(id).total, 0);
    EXPECT_FALSE(store.commit(c.lease, output(0, "x")));
    EXPECT_TRUE(store.remove(id));
    EXPECT_FALSE(store.get(id));
}

void workers_are_listed_with_their_counts(JobStore& store) {
    store.worker_seen(worker("w1"), "", {});
    WorkerCounts add;
    add.units_done = 2, add.failures = 1, add.lease_expirations = 3, add.commits_refused = 4;
    add.leases_lost = 5;
    store.worker_seen(worker("w1"), "7/3", add);
    store.worker_seen(worker("w1"), "7/3", add);
    store.worker_seen(worker("w2", "other"), "", {});
    const std::vector<WorkerRecord> w = store.workers();
    ASSERT_EQ(w.size(), 2u);
    EXPECT_EQ(w[0].info.name, "w1");
    EXPECT_EQ(w[0].current, "7/3");
    EXPECT_EQ(w[0].counts.units_done, 4);
    EXPECT_EQ(w[0].counts.failures, 2);
    EXPECT_EQ(w[0].counts.lease_expirations, 6);
    EXPECT_EQ(w[0].counts.commits_refused, 8);
    EXPECT_EQ(w[0].counts.leases_lost, 10);
    EXPECT_GT(w[0].last_seen, 0);
    EXPECT_EQ(w[1].info.build, "other");
}

void unit_totals_count_unfinished_jobs(JobStore& store) {
    const int64_t a = insert(store, job_named("a"), 3);
    insert(store, job_named("b"), 2);
    const ClaimedUnit c = *store.claim(worker("w"), 30, 3);
    ASSERT_EQ(c.lease.job_id, a);
    ASSERT_TRUE(store.commit(c.lease, output(0, "x")));
    ASSERT_TRUE(store.claim(worker("w"), 30, 3));
    const UnitCounts t = store.unit_totals();
    EXPECT_EQ(t.total, 5);
    EXPECT_EQ(t.done, 1);
    EXPECT_EQ(t.leased, 1);
    EXPECT_EQ(t.queued, 3);
}

void files_are_replaced_and_go_with_their_job(JobStore& store) {
    const int64_t id = insert(store, job_named("a"), 1);
    const int64_t other = insert(store, job_named("b"), 1);
    EXPECT_FALSE(store.get_file(id, "image.png"));
    const std::string bytes("\0\x01\xff\\x'", 6);  // a zero, high bytes, bytea escapes
    store.put_files(id, {{"image.png", bytes}, {"preview.png", "first"}});
    EXPECT_EQ(store.get_file(id, "image.png"), bytes);
    EXPECT_EQ(store.get_file(id, "preview.png"), "first");
    store.put_file(id, "preview.png", "second");
    EXPECT_EQ(store.get_file(id, "preview.png"), "second");
    store.put_file(id, "empty.json", "");
    EXPECT_EQ(store.get_file(id, "empty.json"), "");
    store.put_file(other, "image.png", "b's");
    EXPECT_EQ(store.get_file(id, "image.png"), bytes) << "a file of another job replaced it";
    EXPECT_TRUE(store.remove(id));
    EXPECT_FALSE(store.get_file(id, "image.png"));
    EXPECT_EQ(store.get_file(other, "image.png"), "b's");
    store.put_file(id, "late.png", "x");
    EXPECT_FALSE(store.get_file(id, "late.png")) << "a deleted job kept a file";
}

}  // namespace

const std::vector<Case>& cases() {
    static const std::vector<Case> all = {
        {"UnitsAreStoredWithTheirJob", units_are_stored_with_their_job},
        {"ClaimsFollowPriorityThenAgeThenUnit", claims_follow_priority_then_age_then_unit},
        {"AJobIsRenderedByOneBuildAndKindFilters", a_job_is_rendered_by_one_build_and_kind_filters},
        {"CommitsAreFencedByTheAttempt", commits_are_fenced_by_the_attempt},
        {"AnExpiredLeasePassesToAnotherWorker", an_expired_lease_passes_to_another_worker},
        {"AUnitWhoseWorkerDiesEveryTimeFailsItsJob",
         a_unit_whose_worker_dies_every_time_fails_its_job},
        {"FailuresRetryThenFailAndKeepAFailingWorkerOff",
         failures_retry_then_fail_and_keep_a_failing_worker_off},
        {"AReleasedUnitIsQueuedWithoutCountingTheAttempt",
         a_released_unit_is_queued_without_counting_the_attempt},
        {"AFinishedJobStopsItsUnits", a_finished_job_stops_its_units},
        {"WorkersAreListedWithTheirCounts", workers_are_listed_with_their_counts},
        {"UnitTotalsCountUnfinishedJobs", unit_totals_count_unfinished_jobs},
        {"FilesAreReplacedAndGoWithTheirJob", files_are_replaced_and_go_with_their_job},
    };
    return all;
}

}  // namespace mist::test::store_contract
