#include "server/jobs/job_service.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <thread>

namespace mist::server {
namespace {

constexpr int kFinishAttempts = 4;  // 0.2 + 0.8 + 3.2 s of waits between them

}  // namespace

double unix_now() {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch())
        .count();
}

JobService::JobService(const ServerConfig& config, Metrics& metrics)
    : m_config(config), m_metrics(metrics), m_queue(config.max_queue) {
    std::filesystem::create_directories(m_config.data_dir / "jobs");
    m_lock = std::make_unique<DataFolderLock>(m_config.data_dir);  // before the store's recovery
    m_store = open_sqlite_job_store((m_config.data_dir / "jobs.sqlite").string());
}

JobService::~JobService() {
    stop();
}

void JobService::start() {
    // Recovery: a job that was running when the server died runs again, from its last
    // checkpoint (at most ~10 s of passes old) if it has one; queued jobs keep their place.
    for (JobRecord& job : m_store->unfinished()) {
        if (job.status == JobStatus::Running) {
            job.status = JobStatus::Queued;
            m_store->update(job);
            spdlog::info("job {}: was running at shutdown; queued again", job.id);
        }
        m_queue.push_unbounded(job.id, job.priority);
    }
    const int n = std::max(1, m_config.workers);
    for (int i = 0; i < n; ++i) m_workers.emplace_back([this] { worker_loop(); });
}

void JobService::stop() {
    if (m_stopping.exchange(true)) return;
    m_queue.close();
    {
        std::lock_guard lock(m_state_mutex);
        for (auto& [id, live] : m_live) live->control.cancel = true;
    }
    for (std::thread& t : m_workers)
        if (t.joinable()) t.join();
    m_workers.clear();
}

JobService::Submitted JobService::enqueue(JobRecord job) {
    const std::string& idempotency_key = job.idempotency_key;
    std::lock_guard lock(m_state_mutex);
    if (m_queue.size() >= m_queue.capacity()) {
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
    JobRecord stored = m_store->insert(job, existed);  // durable before we answer
    if (existed) {
        if (stored.body_hash != job.body_hash) throw IdempotencyConflict();
        return {stored, true};
    }
    m_queue.push_unbounded(stored.id, stored.priority);
    m_metrics.jobs_submitted++;
    return {stored, false};
}

std::optional<JobRecord> JobService::get(int64_t id) {
    // The store read and the live lookup under one lock: read apart, a job finishing in
    // between paired its stale `running` record (spp_done 0, as stored at its start) with no
    // live progress, and an SSE stream under ThreadSanitizer saw progress go from 127 back to
    // 0. A worker drops its live entry only under this lock, after storing the final state.
    std::lock_guard lock(m_state_mutex);
    std::optional<JobRecord> job = m_store->get(id);
    if (!job) return job;
    if (const auto it = m_live.find(id); it != m_live.end() && job->status == JobStatus::Running)
        job->spp_done = it->second->spp_done.load();
    return job;
}

size_t JobService::running_jobs() {
    std::lock_guard lock(m_state_mutex);
    return m_live.size();
}

bool JobService::ready() {
    return !m_stopping && m_workers_running.load() > 0 && m_store->writable();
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
    if (job->status == JobStatus::Queued) {
        // Still under the lock: a worker that already popped this id must read "canceled".
        m_queue.remove(id);
        finish(*job, JobStatus::Canceled, "canceled", "canceled while queued");
        after = *job;
        return Outcome::Ok;
    }
    if (const auto it = m_live.find(id); it != m_live.end()) {
        it->second->user_canceled = true;
        it->second->control.cancel = true;
    }
    // A running render stops at its next tile; wait briefly so the answer shows the result.
    m_state_changed.wait_for(lock, std::chrono::seconds(2), [&] { return !m_live.count(id); });
    lock.unlock();
    after = get(id).value_or(*job);
    return Outcome::Ok;
}

JobService::Outcome JobService::remove(int64_t id) {
    std::lock_guard lock(m_state_mutex);
    std::optional<JobRecord> job = m_store->get(id);
    if (!job) return Outcome::NotFound;
    if (!is_finished(job->status)) return Outcome::Conflict;
    std::error_code ec;
    std::filesystem::remove_all(job_dir(id), ec);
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
    // Counters first: a client that sees the final status then reads /metrics finds it counted.
    m_metrics.jobs_finished[size_t(status)]++;
    if (job.started_at > 0)
        m_metrics.job_duration_seconds.observe(job.finished_at - job.started_at);
    // A store that cannot write now (a full disk being cleared, a busy lock) gets a few tries;
    // if it still fails the job stays `running` in the store, and recovery at the next start
    // runs it again: not lost, but not final until then.
    for (int attempt = 1;; ++attempt) {
        try {
            m_store->update(job);
            break;
        } catch (const std::exception& e) {
            if (attempt == kFinishAttempts) {
                spdlog::error(
                    "job {}: finished {} but the store cannot record it: {}; it runs "
                    "again after a restart",
                    job.id, to_string(status), e.what());
                return;
            }
            spdlog::warn("job {}: cannot record the final status (try {} of {}): {}", job.id,
                         attempt, kFinishAttempts, e.what());
            std::this_thread::sleep_for(std::chrono::milliseconds(50 << (2 * attempt)));
        }
    }
    if (status == JobStatus::Succeeded)
        spdlog::info("job {}: succeeded ({} spp)", job.id, job.spp_done);
    else
        spdlog::warn("job {}: {} ({}: {})", job.id, to_string(status), code, message);
}

void JobService::worker_loop() {
    m_workers_running++;
    while (std::optional<int64_t> id = m_queue.pop()) {
        std::shared_ptr<LiveJob> live;
        JobRecord job;
        try {
            std::lock_guard lock(m_state_mutex);
            std::optional<JobRecord> rec = m_store->get(*id);
            if (!rec || rec->status != JobStatus::Queued || m_stopping) continue;
            job = *rec;
            job.status = JobStatus::Running;
            job.started_at = unix_now();
            job.attempts++;
            job.spp_done = 0;
            m_store->update(job);
            live = std::make_shared<LiveJob>();
            m_live[job.id] = live;
        } catch (const std::exception& e) {
            spdlog::error("job {}: cannot start: {}", *id, e.what());
            continue;
        }
        spdlog::info("job {}: running (attempt {})", job.id, job.attempts);
        m_metrics.queue_wait_seconds.observe(job.started_at - job.created_at);
        try {
            if (job.kind == kKindComparison)
                run_comparison_job(job, live);
            else
                run_job(job, live);
        } catch (const std::exception& e) {
            spdlog::error("job {}: {}", job.id, e.what());
        }
        {
            std::lock_guard lock(m_state_mutex);
            m_live.erase(job.id);
        }
        m_state_changed.notify_all();
    }
    m_workers_running--;
}

}  // namespace mist::server
