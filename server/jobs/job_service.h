#pragma once
// The jobs a server holds: submission (validated, split into work units and stored before it
// is acknowledged), the in-process workers (server/units/unit_worker.h, the loop a `mist
// worker` runs too), the coordination that merges committed units into a job's film and
// images, cancellation, deletion, and recovery after a restart. HTTP routes are a thin layer
// over this class. Each kind of job has its own file beside this one: render_job.cpp (submit,
// assemble) and comparison_job.cpp (submit_comparison, its unit and its outputs).
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "renderer/film/film.h"
#include "renderer/progressive.h"
#include "renderer/render.h"
#include "server/jobs/job_files.h"
#include "server/metrics.h"
#include "server/scene_cache.h"
#include "server/server_config.h"
#include "server/store/coordinator_lock.h"
#include "server/store/data_folder_lock.h"
#include "server/store/job_store.h"
#include "server/units/unit_worker.h"
#include "server/units/work_units.h"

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

    /// Resumes unfinished jobs from the store and starts the workers and the coordinator.
    void start();
    /// Stops taking jobs; units being rendered stop at their next tile and are given back
    /// (they run again after a restart; committed units stay). Blocks until the workers exit.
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

    /// The current record (progress as of the last committed unit).
    std::optional<JobRecord> get(int64_t id);
    std::vector<JobRecord> list(const JobListQuery& query) { return m_store->list(query); }

    enum class Outcome { Ok, NotFound, Conflict };
    /// Canceled at once; units being rendered stop within a tile here, within a heartbeat on
    /// other workers.
    Outcome cancel(int64_t id, JobRecord& after);
    /// Finished jobs only; removes the record and its files.
    Outcome remove(int64_t id);

    /// This process's folder for a job: its files in embedded mode, scratch on a farm.
    std::filesystem::path job_dir(int64_t id) const;
    /// The jobs' images, previews and comparison outputs, wherever this mode keeps them.
    JobFiles& files() { return *m_files; }
    size_t queue_depth();
    size_t running_jobs();
    /// The metrics' gauges, from the store.
    Metrics::Gauges gauges(size_t sse_streams);
    std::vector<WorkerRecord> workers() { return m_store->workers(); }
    std::vector<std::string> job_workers(int64_t id) { return m_store->job_workers(id); }
    /// Store writable and workers running (a coordinator without workers: store writable).
    bool ready();
    /// "embedded", or on a farm "coordinator" or "standby".
    std::string role();
    const ServerConfig& config() const { return m_config; }

  private:
    /// A running job's film, merged from its committed units in unit order as far as they are
    /// contiguous (a preview is that prefix; the image is all of them).
    struct Assembly {
        Film film;
        RenderResult totals;
        int next = 0;
        std::chrono::steady_clock::time_point last_preview;
    };

    /// Stores a validated job with its units (durable before it returns).
    Submitted enqueue(JobRecord job, const std::vector<nlohmann::json>& units);
    /// Looks at one unfinished job: fails it when a unit failed for good, merges newly
    /// committed units, writes the preview, and finishes it when every unit is in.
    void coordinate(int64_t id);
    void coordinate_loop();
    void assemble_render(JobRecord& job, const UnitCounts& counts);
    void assemble_comparison(JobRecord& job, const UnitCounts& counts);
    ComparisonUnitResult run_comparison_unit(const ClaimedUnit& claimed, RenderControl& control);
    /// Records the final status and drops the job's units and assembly. Callers hold
    /// m_state_mutex.
    void finish(JobRecord& job, JobStatus status, const std::string& code,
                const std::string& message);
    void wake_workers();
    /// Samples, rays and seconds of a job's committed units (a failed or canceled job's stats).
    nlohmann::json committed_stats(int64_t id);

    ServerConfig m_config;
    Metrics& m_metrics;
    std::unique_ptr<DataFolderLock> m_lock;
    std::unique_ptr<JobStore> m_store;
    std::unique_ptr<JobFiles> m_files;
    std::unique_ptr<CoordinatorLock> m_coordinator_lock;  ///< farm mode only
    SceneCache m_scene_cache{8};

    std::mutex m_state_mutex;  ///< serialises status transitions and the assemblies
    std::map<int64_t, Assembly> m_assemblies;
    std::mutex m_controls_mutex;  ///< in-process units being rendered, by job
    std::multimap<int64_t, RenderControl*> m_controls;
    std::map<RenderControl*, uint64_t> m_samples_in_flight;  ///< of those units

    std::vector<std::unique_ptr<UnitWorker>> m_unit_workers;
    std::vector<std::thread> m_workers;
    std::thread m_coordinator;
    std::mutex m_wake_mutex;
    std::condition_variable m_wake;  ///< work submitted or given back, or shutting down
    std::atomic<bool> m_stopping{false};
    std::atomic<int> m_workers_running{0};
};

double unix_now();

}  // namespace mist::server
