#pragma once
// The loop every worker runs, a thread of `mist serve` or a `mist worker` process alike: claim
// a unit from the store, render it while a heartbeat keeps the lease, commit it (fenced by the
// attempt), and on to the next. A lost lease or a finished job stops the render within one
// heartbeat; a shutdown gives the unit back unrendered.
#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>

#include "renderer/render.h"
#include "server/metrics.h"
#include "server/scene_cache.h"
#include "server/store/job_store.h"

namespace mist::server {

struct UnitWorkerConfig {
    WorkerInfo info;
    double lease_seconds = 30;  ///< a heartbeat every third of it
    int max_attempts = 3;
    int render_threads = 0;  ///< 0 = all cores
    std::filesystem::path scenes_dir = "scenes";
    double job_time_limit_seconds = 3600;  ///< over the sum of a job's units' render seconds
    double idle_poll_seconds = 0.25;       ///< between claims when there is no work
};

/// What a comparison unit (a whole comparison, run where the server's data folder is) did.
struct ComparisonUnitResult {
    enum class Kind { Done, Failed, Released } kind = Kind::Done;
    UnitOutput output;
    std::string code, message;
    bool permanent = false;
};
using ComparisonRunner = std::function<ComparisonUnitResult(const ClaimedUnit&, RenderControl&)>;

/// The build string that decides a unit's bits on this machine: the mist version and whether
/// this CPU runs the wavefront kernel.
std::string worker_build(const std::string& version);

class UnitWorker {
  public:
    struct Hooks {
        /// A unit starts or ends on `control` (the server cancels in-process units at once).
        std::function<void(int64_t job_id, RenderControl*)> on_start;
        std::function<void(int64_t job_id, RenderControl*)> on_end;
        /// A unit of the job was committed (the embedded server merges at once).
        std::function<void(int64_t job_id)> on_commit;
        /// Camera samples the unit on `control` has taken so far (live progress).
        std::function<void(RenderControl*, uint64_t samples)> on_progress;
        ComparisonRunner run_comparison;
    };

    UnitWorker(JobStore& store, UnitWorkerConfig config, SceneCache& scenes, Metrics* metrics,
               Hooks hooks = {});

    /// Works until `stop` is set (then gives back the unit in hand). `wait` sleeps between
    /// claims when there is no work (at most the given seconds; it may return early).
    void run(const std::atomic<bool>& stop, const std::function<void(double)>& wait);
    /// Claims and does one unit; false when there was none.
    bool work_once(const std::atomic<bool>& stop);

  private:
    enum class Outcome { Committed, Refused, Failed, Released, Stopped };
    Outcome do_unit(const ClaimedUnit& claimed, RenderControl& control,
                    const std::atomic<bool>& stop);
    Outcome do_render_unit(const ClaimedUnit& claimed, RenderControl& control,
                           const std::atomic<bool>& stop);
    /// Tells the store this worker is alive, what it renders, and the counts since last time.
    void report(const std::string& current);

    JobStore& m_store;
    UnitWorkerConfig m_config;
    SceneCache& m_scenes;
    Metrics* m_metrics;
    Hooks m_hooks;
    WorkerCounts m_pending;  ///< counted here, not yet in the store
};

}  // namespace mist::server
