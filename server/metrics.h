#pragma once
// Server metrics in the Prometheus text exposition format 0.0.4. Counters and histograms are
// atomics or take a short lock; labels are fixed sets (status, kind), never job ids.
#include <array>
#include <atomic>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "server/jobs/job.h"
#include "server/store/job_store.h"

namespace mist::server {

class Histogram {
  public:
    explicit Histogram(std::vector<double> bounds)
        : m_bounds(std::move(bounds)), m_counts(m_bounds.size() + 1) {}
    void observe(double v);
    /// Appends `name`_bucket/_sum/_count lines.
    void write(std::string& out, const std::string& name, const std::string& help) const;

  private:
    std::vector<double> m_bounds;
    mutable std::mutex m_mutex;
    std::vector<uint64_t> m_counts;
    double m_sum = 0;
    uint64_t m_count = 0;
};

struct Metrics {
    std::atomic<uint64_t> jobs_submitted{0};
    std::array<std::atomic<uint64_t>, 5>
        jobs_finished{};  ///< by JobStatus (only finished ones used)
    std::atomic<uint64_t> samples{0};
    std::atomic<uint64_t> rays{0};
    std::atomic<uint64_t> invalid_nan{0}, invalid_inf{0}, invalid_negative{0};
    std::atomic<uint64_t> http_requests{0};
    std::atomic<uint64_t> scene_cache_hits{0}, scene_cache_misses{0};
    Histogram queue_wait_seconds{{0.01, 0.1, 0.5, 1, 5, 10, 30, 60, 300, 1800, 3600}};
    Histogram job_duration_seconds{{0.1, 0.5, 1, 5, 10, 30, 60, 300, 1800, 3600, 14400}};
    // Work units, as this process's workers saw them.
    std::atomic<uint64_t> units_claimed{0};
    Histogram unit_render_seconds{{0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60, 300}};
    Histogram unit_claim_seconds{{0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.5, 1}};
    Histogram unit_commit_seconds{{0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.5, 1}};

    /// The gauges, read by the caller from the store.
    struct Gauges {
        size_t queue_depth = 0, running_jobs = 0, sse_streams = 0;
        size_t units_queued = 0, units_leased = 0, units_done = 0;
        size_t workers_alive = 0;
        WorkerCounts farm;  ///< summed over every worker the store has seen
    };
    /// The whole exposition.
    std::string render(const Gauges& gauges) const;
    /// What a `mist worker` reports of itself: its units' render, claim and commit times and
    /// the samples it committed.
    std::string render_worker() const;
};

}  // namespace mist::server
