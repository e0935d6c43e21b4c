#pragma once
// Where job records live. The embedded default is SQLite (sqlite_job_store.cpp); the interface
// is small so that another backend (a distributed queue) can stand behind the same service.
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

class JobStore {
  public:
    virtual ~JobStore() = default;

    /// Inserts `job` (its id is assigned, never reused) and returns it, durably on disk.
    /// Returns the existing job instead when `job.idempotency_key` is already known.
    virtual JobRecord insert(JobRecord job, bool& existed) = 0;
    virtual std::optional<JobRecord> get(int64_t id) = 0;
    virtual std::optional<JobRecord> find_by_idempotency_key(const std::string& key) = 0;
    /// Newest first.
    virtual std::vector<JobRecord> list(const JobListQuery& query) = 0;
    /// Writes every mutable field of `job` (status, timestamps, progress, stats, error).
    virtual void update(const JobRecord& job) = 0;
    virtual bool remove(int64_t id) = 0;
    /// Jobs that were queued or running: the work to resume after a restart.
    virtual std::vector<JobRecord> unfinished() = 0;
    /// True when a write to the store succeeds now (readiness).
    virtual bool writable() = 0;
};

/// Opens (creating if needed) the SQLite store at `path` in WAL mode. Throws std::runtime_error.
std::unique_ptr<JobStore> open_sqlite_job_store(const std::string& path);

}  // namespace mist::server
