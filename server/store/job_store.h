#pragma once
// Where jobs and their work units live: the one interface behind both the embedded store
// (SQLite, sqlite_job_store.cpp) and a database server shared by a farm. Workers, in-process
// or remote, take units the same way: claim (a lease), heartbeat (extends it), commit (fenced
// by the attempt that was claimed, so a late or repeated commit is refused and nothing merges
// twice), fail or release.
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "server/jobs/job.h"

namespace mist::server {

/// A write to the store failed for a reason outside the request (disk full, read-only or failing
/// disk): nothing was stored; the same request may succeed once the disk is fixed.
struct StoreUnavailable : std::runtime_error {
    StoreUnavailable(const std::string& what, bool disk_full)
        : std::runtime_error(what), disk_full(disk_full) {}
    bool disk_full;  ///< out of space (HTTP 507) rather than unwritable (503)
};

struct JobListQuery {
    std::optional<JobStatus> status;
    int64_t before_id = 0;  ///< 0 = from the newest
    int limit = 50;
    std::string kind = kKindRender;
};

/// Who asks for work, as /v1/workers shows it. `build` is what decides a unit's bits (the mist
/// version and the kernel this CPU picks): a job is rendered by one build only.
struct WorkerInfo {
    std::string name;
    std::string host;
    int threads = 0;
    std::string version;
    std::string build;
    bool comparisons = false;  ///< can run comparison units (they need the server's data folder)
};

/// What a worker counts, added up in its row: the farm's unit counters, whichever process
/// (a serve's thread or a `mist worker`) saw them.
struct WorkerCounts {
    int64_t units_done = 0;
    int64_t failures = 0;
    int64_t lease_expirations = 0;  ///< claims that took over an expired lease
    int64_t commits_refused = 0;    ///< commits fenced off: the lease had passed on
    int64_t leases_lost = 0;        ///< heartbeats that found the lease passed on

    void operator+=(const WorkerCounts& o) {
        units_done += o.units_done, failures += o.failures;
        lease_expirations += o.lease_expirations, commits_refused += o.commits_refused;
        leases_lost += o.leases_lost;
    }
};

struct WorkerRecord {
    WorkerInfo info;
    std::string current;  ///< "job/unit" being rendered, or empty
    double started_at = 0;
    double last_seen = 0;
    WorkerCounts counts;
};

/// A claimed unit: the job, the unit and the attempt the claim made, which fences the commit.
struct UnitLease {
    int64_t job_id = 0;
    int unit = 0;
    int attempt = 0;
    std::string worker;
};

struct ClaimedUnit {
    UnitLease lease;
    JobRecord job;
    nlohmann::json unit;        ///< the unit's spec (server/units/work_units.h for renders)
    bool took_expired = false;  ///< the unit's previous lease had expired (a lost worker)
    bool started_job = false;   ///< this claim started the job (it was queued)
};

/// What a worker hands back for a unit: the film (bytes), its render statistics and seconds.
struct UnitOutput {
    int unit = 0;
    std::string film;
    nlohmann::json stats;
    double seconds = 0;
    int64_t samples = 0;  ///< camera samples taken (progress)
};

enum class LeaseState : uint8_t { Held, Lost, Canceled };

struct UnitCounts {
    int64_t total = 0, queued = 0, leased = 0, done = 0, failed = 0;
    double seconds = 0;   ///< render seconds of the done units
    int64_t samples = 0;  ///< camera samples of the done units
};

/// Why a unit failed for good: the first failed unit's code and message.
struct UnitFailure {
    int unit = 0;
    std::string code;
    std::string message;
};

/// One of a job's files (an image, a preview, a comparison's output): its name and bytes.
struct JobFile {
    std::string name;
    std::string data;
};

class JobStore {
  public:
    virtual ~JobStore() = default;

    /// Inserts `job` (its id is assigned, never reused) with its units, in one transaction,
    /// and returns it, durably stored. Returns the existing job instead when
    /// `job.idempotency_key` is already known.
    virtual JobRecord insert(JobRecord job, const std::vector<nlohmann::json>& units,
                             bool& existed) = 0;
    virtual std::optional<JobRecord> get(int64_t id) = 0;
    virtual std::optional<JobRecord> find_by_idempotency_key(const std::string& key) = 0;
    /// Newest first.
    virtual std::vector<JobRecord> list(const JobListQuery& query) = 0;
    /// Writes every mutable field of `job` (status, timestamps, progress, stats, error).
    virtual void update(const JobRecord& job) = 0;
    /// Removes the job with its units and its files.
    virtual bool remove(int64_t id) = 0;
    /// Jobs that were queued or running: the work to resume after a restart.
    virtual std::vector<JobRecord> unfinished() = 0;
    virtual int64_t count_jobs(JobStatus status) = 0;
    /// Ids of the jobs in `status`, oldest first (the coordinator's round: no specs read).
    virtual std::vector<int64_t> job_ids(JobStatus status) = 0;
    /// True when a write to the store succeeds now (readiness).
    virtual bool writable() = 0;

    // --- work units ---
    /// Leases the next unit `worker` may render: queued, or leased with an expired lease, of
    /// an unfinished job of the worker's build (or one no build has taken yet), whose kind it
    /// runs and that has not kept it off; highest priority, oldest job, lowest unit first.
    /// The job becomes running (attempts + 1) if it was queued. A unit whose lease expired
    /// `max_attempts` times fails instead (a worker died on it each time).
    virtual std::optional<ClaimedUnit> claim(const WorkerInfo& worker, double lease_seconds,
                                             int max_attempts) = 0;
    /// Extends the lease; Lost when it is no longer this attempt's, Canceled when the job
    /// finished (canceled, failed) meanwhile.
    virtual LeaseState heartbeat(const UnitLease& lease, double lease_seconds) = 0;
    /// Stores the unit's output, fenced: false (refused, nothing stored) unless the lease is
    /// still this attempt's.
    virtual bool commit(const UnitLease& lease, const UnitOutput& output) = 0;
    /// The attempt failed. `permanent` (bad input) or `max_attempts` reached: the unit fails
    /// for good; else it is queued again. Two failures of one worker on one job keep that
    /// worker off the job. Fenced like commit.
    virtual void fail_unit(const UnitLease& lease, const std::string& code,
                           const std::string& message, bool permanent, int max_attempts) = 0;
    /// Gives the unit back unrendered (a shutdown): queued again, the attempt not counted.
    virtual void release_unit(const UnitLease& lease) = 0;
    virtual UnitCounts unit_counts(int64_t job_id) = 0;
    /// Units of every unfinished job, for the metrics.
    virtual UnitCounts unit_totals() = 0;
    /// The output of a done unit; nullopt when it is not done.
    virtual std::optional<UnitOutput> unit_output(int64_t job_id, int unit) = 0;
    virtual std::optional<UnitFailure> unit_failure(int64_t job_id) = 0;
    virtual void remove_units(int64_t job_id) = 0;

    // --- files ---
    /// Stores `files` as the job's, each replacing the file of its name, in one transaction: a
    /// reader sees all of them or none. Nothing is stored when the job is gone (deleted).
    virtual void put_files(int64_t job_id, const std::vector<JobFile>& files) = 0;
    void put_file(int64_t job_id, std::string name, std::string data) {
        put_files(job_id, {JobFile{std::move(name), std::move(data)}});
    }
    /// The bytes of the job's file `name`; nullopt when it has none of that name.
    virtual std::optional<std::string> get_file(int64_t job_id, const std::string& name) = 0;

    // --- workers ---
    /// Records that `worker` is alive, what it renders now, and counts to add.
    virtual void worker_seen(const WorkerInfo& worker, const std::string& current,
                             const WorkerCounts& add) = 0;
    virtual std::vector<WorkerRecord> workers() = 0;
    /// Names of the workers that rendered units of the job (for its resource).
    virtual std::vector<std::string> job_workers(int64_t job_id) = 0;
};

/// Opens (creating if needed) the SQLite store at `path` in WAL mode. The process that opens
/// it holds the data folder's lock, so every lease in it was this process's: they are given
/// back (units queued again, running jobs queued). Throws std::runtime_error.
std::unique_ptr<JobStore> open_sqlite_job_store(const std::string& path);

/// Connects to the PostgreSQL store at `uri` (a libpq connection URI) and creates its tables if
/// they are missing. Throws PgError (server/store/pg_connection.h) when it cannot connect.
std::unique_ptr<JobStore> open_pg_job_store(const std::string& uri);

}  // namespace mist::server
