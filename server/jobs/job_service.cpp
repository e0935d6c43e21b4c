#include "server/jobs/job_service.h"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "server/units/render_unit.h"

namespace mist::server {
namespace {

constexpr int kFinishAttempts = 4;  // 0.2 + 0.8 + 3.2 s of waits between them
// In-process workers hold leases too, so that a unit is handled the same way wherever it
// runs; only a crash of the whole process loses them, and the restart gives them back.
constexpr double kInProcessLeaseSeconds = 30;
constexpr double kCoordinatePeriodSeconds = 0.1;

std::string host_name() {
    char buf[256] = {};
    return gethostname(buf, sizeof buf - 1) == 0 ? std::string(buf) : std::string("localhost");
}

}  // namespace

double unix_now() {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
        .count();
}

JobService::JobService(const ServerConfig& config, Metrics& metrics)
    : m_config(config), m_metrics(metrics) {
    std::filesystem::create_directories(m_config.data_dir / "jobs");
    if (m_config.store_uri.empty()) {
        m_lock = std::make_unique<DataFolderLock>(m_config.data_dir);  // before the recovery
        m_store = open_sqlite_job_store((m_config.data_dir / "jobs.sqlite").string());
        m_files = folder_job_files(m_config.data_dir / "jobs");
    } else {
        m_store = open_pg_job_store(m_config.store_uri);
        m_files = store_job_files(*m_store, m_config.data_dir / "jobs");
        m_coordinator_lock = std::make_unique<CoordinatorLock>(m_config.store_uri);
    }
}

JobService::~JobService() {
    stop();
}

void JobService::start() {
    // Recovery (embedded store): a job that was running when the server died runs again from
    // its committed units (the store gave back the leases it held); queued jobs keep their
    // place. A farm's jobs stay as they are: their units' leases belong to live workers, and
    // the ones that died are found by their expired leases.
    if (m_config.store_uri.empty()) {
        for (JobRecord& job : m_store->unfinished()) {
            if (job.status == JobStatus::Running) {
                job.status = JobStatus::Queued;
                m_store->update(job);
                spdlog::info("job {}: was running at shutdown; queued again", job.id);
            }
            // A crash between a job's last commit and its images leaves it queued with every
            // unit in and nothing to claim: it is merged now.
            try {
                coordinate(job.id);
            } catch (const std::exception& e) {
                spdlog::warn("job {}: cannot merge yet: {}", job.id, e.what());
            }
        }
    }
    UnitWorker::Hooks hooks;
    hooks.on_start = [this](int64_t job, RenderControl* control) {
        std::lock_guard lock(m_controls_mutex);
        m_controls.emplace(job, control);
        if (m_stopping) control->cancel = true;
    };
    hooks.on_progress = [this](RenderControl* control, uint64_t samples) {
        std::lock_guard lock(m_controls_mutex);
        m_samples_in_flight[control] = samples;
    };
    hooks.on_end = [this](int64_t job, RenderControl* control) {
        std::lock_guard lock(m_controls_mutex);
        m_samples_in_flight.erase(control);
        for (auto [it, end] = m_controls.equal_range(job); it != end; ++it)
            if (it->second == control) {
                m_controls.erase(it);
                break;
            }
    };
    // The worker that commits a unit merges it before it claims the next, so that a job
    // finishes before a worker of this process starts the next one.
    hooks.on_commit = [this](int64_t job) {
        try {
            if (!m_coordinator_lock || m_coordinator_lock->held()) coordinate(job);
        } catch (const std::exception& e) {
            // The unit is committed; the coordinator's next round merges it.
            spdlog::warn("job {}: cannot merge yet: {}", job, e.what());
        }
    };
    hooks.run_comparison = [this](const ClaimedUnit& c, RenderControl& control) {
        return run_comparison_unit(c, control);
    };
    const int n = m_config.store_uri.empty() ? std::max(1, m_config.workers) : m_config.workers;
    const std::string host = host_name();
    for (int i = 0; i < n; ++i) {
        UnitWorkerConfig wc;
        wc.info.name = "serve@" + host + ":" + std::to_string(::getpid()) + "/" + std::to_string(i);
        wc.info.host = host;
        wc.info.threads = m_config.render_threads;
        wc.info.version = MIST_VERSION;
        wc.info.build = worker_build(MIST_VERSION);
        wc.info.comparisons = true;
        wc.lease_seconds = kInProcessLeaseSeconds;
        wc.max_attempts = m_config.max_attempts;
        wc.render_threads = m_config.render_threads;
        wc.scenes_dir = m_config.scenes_dir;
        wc.job_time_limit_seconds = m_config.job_time_limit_seconds;
        m_unit_workers.push_back(
            std::make_unique<UnitWorker>(*m_store, wc, m_scene_cache, &m_metrics, hooks));
    }
    for (auto& w : m_unit_workers)
        m_workers.emplace_back([this, worker = w.get()] {
            m_workers_running++;
            worker->run(m_stopping, [this](double seconds) {
                std::unique_lock lock(m_wake_mutex);
                m_wake.wait_for(lock, std::chrono::duration<double>(seconds));
            });
            m_workers_running--;
        });
    m_coordinator = std::thread([this] { coordinate_loop(); });
}

void JobService::stop() {
    if (m_stopping.exchange(true)) return;
    {
        std::lock_guard lock(m_controls_mutex);
        for (auto& [job, control] : m_controls) control->cancel = true;
    }
    wake_workers();
    for (std::thread& t : m_workers)
        if (t.joinable()) t.join();
    m_workers.clear();
    if (m_coordinator.joinable()) m_coordinator.join();
}

void JobService::wake_workers() {
    { std::lock_guard lock(m_wake_mutex); }
    m_wake.notify_all();
}

JobService::Submitted JobService::enqueue(JobRecord job, const std::vector<nlohmann::json>& units) {
    const std::string& idempotency_key = job.idempotency_key;
    std::lock_guard lock(m_state_mutex);
    if (m_store->count_jobs(JobStatus::Queued) >= int64_t(m_config.max_queue)) {
        // A replay of an accepted job is still answered, even with a full queue.
        if (!idempotency_key.empty()) {
            if (std::optional<JobRecord> j = m_store->find_by_idempotency_key(idempotency_key)) {
                if (j->body_hash != job.body_hash) throw IdempotencyConflict();
                return {*j, true};
            }
        }
        throw QueueFull();
    }
    bool existed = false;
    JobRecord stored = m_store->insert(job, units, existed);  // durable before we answer
    if (existed) {
        if (stored.body_hash != job.body_hash) throw IdempotencyConflict();
        return {stored, true};
    }
    m_metrics.jobs_submitted++;
    wake_workers();
    return {stored, false};
}

std::optional<JobRecord> JobService::get(int64_t id) {
    std::optional<JobRecord> job = m_store->get(id);
    if (!job) return job;
    job->workers = m_store->job_workers(id);
    if (job->status == JobStatus::Running && job->pixels > 0) {
        // Progress: the samples of the committed units and of the passes of this process's
        // units in flight, per pixel. The commit is stored before its unit leaves the
        // in-flight list, so a sample is counted once or (for an instant) twice, never not.
        const UnitCounts counts = m_store->unit_counts(id);
        uint64_t samples = uint64_t(counts.samples);
        {
            std::lock_guard lock(m_controls_mutex);
            for (auto [it, end] = m_controls.equal_range(id); it != end; ++it)
                if (const auto s = m_samples_in_flight.find(it->second);
                    s != m_samples_in_flight.end())
                    samples += s->second;
        }
        job->units_done = counts.done;
        job->spp_done = std::min<int64_t>(job->spp_total, int64_t(samples) / job->pixels);
    }
    return job;
}

size_t JobService::queue_depth() {
    return size_t(m_store->count_jobs(JobStatus::Queued));
}

size_t JobService::running_jobs() {
    return size_t(m_store->count_jobs(JobStatus::Running));
}

Metrics::Gauges JobService::gauges(size_t sse_streams) {
    Metrics::Gauges g;
    g.sse_streams = sse_streams;
    g.queue_depth = queue_depth();
    g.running_jobs = running_jobs();
    const UnitCounts u = m_store->unit_totals();
    g.units_queued = size_t(u.queued), g.units_leased = size_t(u.leased);
    g.units_done = size_t(u.done);
    const double now = unix_now();
    for (const WorkerRecord& w : m_store->workers()) {
        if (now - w.last_seen < kInProcessLeaseSeconds) ++g.workers_alive;
        g.farm += w.counts;
    }
    return g;
}

bool JobService::ready() {
    const bool workers = m_config.workers == 0 || m_workers_running.load() > 0;
    return !m_stopping && workers && m_store->writable();
}

std::string JobService::role() {
    if (!m_coordinator_lock) return "embedded";
    return m_coordinator_lock->held() ? "coordinator" : "standby";
}

std::filesystem::path JobService::job_dir(int64_t id) const {
    return m_config.data_dir / "jobs" / std::to_string(id);
}

JobService::Outcome JobService::cancel(int64_t id, JobRecord& after) {
    std::unique_lock lock(m_state_mutex);
    std::optional<JobRecord> job = m_store->get(id);
    if (!job) return Outcome::NotFound;
    if (is_finished(job->status)) {
        after = *job;
        return Outcome::Conflict;
    }
    const bool running = job->status == JobStatus::Running;
    finish(*job, JobStatus::Canceled, "canceled",
           running ? "canceled while running" : "canceled while queued");
    {
        // Units of this process stop at their next tile; other workers' at their next
        // heartbeat, which finds the job canceled.
        std::lock_guard controls(m_controls_mutex);
        for (auto [it, end] = m_controls.equal_range(id); it != end; ++it)
            it->second->cancel = true;
    }
    after = *job;
    return Outcome::Ok;
}

JobService::Outcome JobService::remove(int64_t id) {
    std::lock_guard lock(m_state_mutex);
    std::optional<JobRecord> job = m_store->get(id);
    if (!job) return Outcome::NotFound;
    if (!is_finished(job->status)) return Outcome::Conflict;
    m_files->remove(id);
    m_store->remove(id);
    spdlog::info("job {}: deleted", id);
    return Outcome::Ok;
}

void JobService::finish(JobRecord& job, JobStatus status, const std::string& code,
                        const std::string& message) {
    job.status = status;
    job.finished_at = unix_now();
    job.error_code = code;
    job.error_message = message;
    m_assemblies.erase(job.id);
    if (status != JobStatus::Succeeded && job.stats.is_null() && job.kind == kKindRender) {
        // What the units committed so far took: it adds up with the metrics' counters.
        try {
            job.stats = committed_stats(job.id);
        } catch (const std::exception& e) {
            spdlog::warn("job {}: no statistics of its committed units: {}", job.id, e.what());
        }
    }
    // Counters first: a client that sees the final status then reads /metrics finds it counted.
    m_metrics.jobs_finished[size_t(status)]++;
    if (job.started_at > 0)
        m_metrics.job_duration_seconds.observe(job.finished_at - job.started_at);
    // A store that cannot write now (a full disk being cleared, a busy lock) gets a few tries;
    // if it still fails the job stays unfinished in the store, and the coordinator (or the
    // recovery at the next start) comes back to it: not lost, but not final until then.
    for (int attempt = 1;; ++attempt) {
        try {
            m_store->update(job);
            break;
        } catch (const std::exception& e) {
            if (attempt == kFinishAttempts) {
                spdlog::error(
                    "job {}: finished {} but the store cannot record it: {}; it is "
                    "finished again later",
                    job.id, to_string(status), e.what());
                return;
            }
            spdlog::warn("job {}: cannot record the final status (try {} of {}): {}", job.id,
                         attempt, kFinishAttempts, e.what());
            std::this_thread::sleep_for(std::chrono::milliseconds(50 << (2 * attempt)));
        }
    }
    try {
        m_store->remove_units(job.id);
    } catch (const std::exception& e) {
        spdlog::warn("job {}: cannot remove its units yet: {}", job.id, e.what());
    }
    if (status == JobStatus::Succeeded)
        spdlog::info("job {}: succeeded ({} spp)", job.id, job.spp_done);
    else
        spdlog::warn("job {}: {} ({}: {})", job.id, to_string(status), code, message);
}

nlohmann::json JobService::committed_stats(int64_t id) {
    const UnitCounts counts = m_store->unit_counts(id);
    RenderResult totals;
    int64_t units = 0;
    for (int64_t i = 0; i < counts.total && units < counts.done; ++i) {
        if (std::optional<UnitOutput> out = m_store->unit_output(id, int(i))) {
            add_unit_stats(out->stats, totals, 1 << 30);
            ++units;
        }
    }
    return {{"samples", totals.stats.samples},
            {"rays", totals.stats.rays},
            {"seconds", totals.seconds},
            {"units_done", units},
            {"invalid_samples",
             {{"nan", totals.stats.invalid.nan},
              {"inf", totals.stats.invalid.inf},
              {"negative", totals.stats.invalid.negative}}}};
}

void JobService::coordinate(int64_t id) {
    std::lock_guard lock(m_state_mutex);
    std::optional<JobRecord> job = m_store->get(id);
    if (!job || is_finished(job->status)) {
        m_assemblies.erase(id);
        return;
    }
    const UnitCounts counts = m_store->unit_counts(id);
    // A queued job is looked at only when its units are all in: a crash between the last
    // commit and the merge leaves it so, with nothing left to claim.
    if (job->status == JobStatus::Queued && (counts.total == 0 || counts.done < counts.total) &&
        counts.failed == 0)
        return;
    if (counts.failed > 0) {
        const UnitFailure f =
            m_store->unit_failure(id).value_or(UnitFailure{0, "internal_error", "a unit failed"});
        return finish(*job, JobStatus::Failed, f.code, f.message);
    }
    if (job->kind == kKindComparison)
        assemble_comparison(*job, counts);
    else
        assemble_render(*job, counts);
}

void JobService::coordinate_loop() {
    while (!m_stopping) {
        try {
            // On a farm one serve coordinates; the others are standbys until its lock is free.
            if (!m_coordinator_lock || m_coordinator_lock->try_hold())
                for (const int64_t id : m_store->job_ids(JobStatus::Running)) coordinate(id);
        } catch (const std::exception& e) {
            spdlog::warn("coordinator: {}", e.what());
        }
        std::unique_lock lock(m_wake_mutex);
        m_wake.wait_for(lock, std::chrono::duration<double>(kCoordinatePeriodSeconds),
                        [&] { return m_stopping.load(); });
    }
}

}  // namespace mist::server
