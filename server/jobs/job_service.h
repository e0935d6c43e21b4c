#pragma once
// The jobs a server holds: submission (validated, on disk before it is acknowledged), the
// queue, the worker threads that render, cancellation, deletion, and recovery after a restart.
// HTTP routes are a thin layer over this class. Each kind of job has its own file beside this
// one: render_job.cpp (submit, run_job) and comparison_job.cpp (submit_comparison,
// run_comparison_job).
#include <atomic>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "renderer/render.h"
#include "server/jobs/job_queue.h"
#include "server/metrics.h"
#include "server/scene_cache.h"
#include "server/server_config.h"
#include "server/store/data_folder_lock.h"
#include "server/store/job_store.h"

namespace mist::server {

/// The queue is full: answer 429 with Retry-After.
struct QueueFull : std::runtime_error {
    QueueFull() : std::runtime_error("the job queue is full") {}
};
/// An Idempotency-Key was reused with a different body: answer 422.
struct IdempotencyConflict : std::runtime_error {
    IdempotencyConflict()
        : std::runtime_error("Idempotency-Key was already used with a different request body") {}
};

class JobService {
  public:
    JobService(const ServerConfig& config, Metrics& metrics);
    ~JobService();

    /// Resumes unfinished jobs from the store and starts the workers.
    void start();
    /// Stops taking jobs; running renders stop at their next tile and go back to queued (they
    /// run again after a restart). Blocks until the workers have exited.
    void stop();

    struct Submitted {
        JobRecord job;
        bool existed = false;  ///< an Idempotency-Key replay
    };
    /// Validates and stores a job. Throws InputError (422), QueueFull, IdempotencyConflict.
    Submitted submit(const nlohmann::json& body, const std::string& body_text,
                     const std::string& idempotency_key);
    /// The same for a comparison (server/requests/comparison_request.h); it runs on the same queue.
    Submitted submit_comparison(const nlohmann::json& body, const std::string& body_text,
                                const std::string& idempotency_key);

    /// Current record with live progress merged in.
    std::optional<JobRecord> get(int64_t id);
    std::vector<JobRecord> list(const JobListQuery& query) { return m_store->list(query); }

    enum class Outcome { Ok, NotFound, Conflict };
    /// Queued: canceled at once. Running: stops within a tile; waits up to 2 s for it.
    Outcome cancel(int64_t id, JobRecord& after);
    /// Finished jobs only; removes the record and its files.
    Outcome remove(int64_t id);

    std::filesystem::path job_dir(int64_t id) const;
    size_t queue_depth() { return m_queue.size(); }
    size_t running_jobs();
    /// Store writable and workers running.
    bool ready();
    const ServerConfig& config() const { return m_config; }

  private:
    struct LiveJob {
        RenderControl control;
        std::atomic<int64_t> spp_done{0};
        std::atomic<bool> user_canceled{false};
    };

    void worker_loop();
    /// Stores a validated job and queues it (durable before it returns).
    Submitted enqueue(JobRecord job);
    void run_job(JobRecord job, const std::shared_ptr<LiveJob>& live);
    void run_comparison_job(JobRecord job, const std::shared_ptr<LiveJob>& live);
    /// Records the final status. Takes no lock of its own (callers may hold m_state_mutex).
    void finish(JobRecord& job, JobStatus status, const std::string& code,
                const std::string& message);

    ServerConfig m_config;
    Metrics& m_metrics;
    std::unique_ptr<DataFolderLock> m_lock;
    std::unique_ptr<JobStore> m_store;
    InMemoryJobQueue m_queue;
    SceneCache m_scene_cache{8};

    std::mutex m_state_mutex;  ///< serialises status transitions
    std::condition_variable m_state_changed;
    std::map<int64_t, std::shared_ptr<LiveJob>> m_live;
    std::vector<std::thread> m_workers;
    std::atomic<bool> m_stopping{false};
    std::atomic<int> m_workers_running{0};
};

double unix_now();

}  // namespace mist::server
