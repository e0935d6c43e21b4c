#include "server/metrics.h"

#include <cstdio>

namespace mist::server {
namespace {

std::string number(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.12g", v);
    return buf;
}

void header(std::string& out, const char* name, const char* type, const char* help) {
    out += "# HELP ";
    out += name;
    out += ' ';
    out += help;
    out += "\n# TYPE ";
    out += name;
    out += ' ';
    out += type;
    out += '\n';
}

void sample(std::string& out, const std::string& name, uint64_t v) {
    out += name + " " + std::to_string(v) + "\n";
}

}  // namespace

void Histogram::observe(double v) {
    std::lock_guard lock(m_mutex);
    size_t i = 0;
    while (i < m_bounds.size() && v > m_bounds[i]) ++i;
    ++m_counts[i];
    m_sum += v;
    ++m_count;
}

void Histogram::write(std::string& out, const std::string& name, const std::string& help) const {
    std::lock_guard lock(m_mutex);
    header(out, name.c_str(), "histogram", help.c_str());
    uint64_t cumulative = 0;
    for (size_t i = 0; i < m_bounds.size(); ++i) {
        cumulative += m_counts[i];
        out += name + "_bucket{le=\"" + number(m_bounds[i]) + "\"} " + std::to_string(cumulative) +
               "\n";
    }
    cumulative += m_counts.back();
    out += name + "_bucket{le=\"+Inf\"} " + std::to_string(cumulative) + "\n";
    out += name + "_sum " + number(m_sum) + "\n";
    out += name + "_count " + std::to_string(m_count) + "\n";
}

std::string Metrics::render(const Gauges& g) const {
    std::string out;
    header(out, "mist_build_info", "gauge", "Build information.");
    out += "mist_build_info{version=\"" MIST_VERSION "\"} 1\n";
    header(out, "mist_jobs_submitted_total", "counter", "Jobs accepted (202).");
    sample(out, "mist_jobs_submitted_total", jobs_submitted.load());
    header(out, "mist_jobs_finished_total", "counter", "Jobs finished, by final status.");
    for (JobStatus s : {JobStatus::Succeeded, JobStatus::Failed, JobStatus::Canceled})
        sample(out, std::string("mist_jobs_finished_total{status=\"") + to_string(s) + "\"}",
               jobs_finished[size_t(s)].load());
    header(out, "mist_queue_depth", "gauge", "Jobs waiting for a worker.");
    sample(out, "mist_queue_depth", g.queue_depth);
    header(out, "mist_running_jobs", "gauge", "Jobs being rendered.");
    sample(out, "mist_running_jobs", g.running_jobs);
    header(out, "mist_event_streams", "gauge", "Open Server-Sent Events streams.");
    sample(out, "mist_event_streams", g.sse_streams);
    header(out, "mist_workers_alive", "gauge",
           "Workers (in-process and mist worker) seen within their lease time.");
    sample(out, "mist_workers_alive", g.workers_alive);
    header(out, "mist_units", "gauge", "Work units of unfinished jobs, by state.");
    sample(out, "mist_units{state=\"queued\"}", g.units_queued);
    sample(out, "mist_units{state=\"leased\"}", g.units_leased);
    sample(out, "mist_units{state=\"done\"}", g.units_done);
    header(out, "mist_units_claimed_total", "counter",
           "Work units claimed by this process's workers.");
    sample(out, "mist_units_claimed_total", units_claimed.load());
    // The farm's unit counters live in the store (each worker's row), so that any serve
    // reports those of every worker, remote ones included.
    header(out, "mist_units_done_total", "counter", "Work units committed, by every worker.");
    sample(out, "mist_units_done_total", uint64_t(g.farm.units_done));
    header(out, "mist_unit_failures_total", "counter",
           "Unit attempts that failed, by every worker.");
    sample(out, "mist_unit_failures_total", uint64_t(g.farm.failures));
    header(out, "mist_unit_lease_expirations_total", "counter",
           "Claims that took a unit whose lease had expired (its worker was lost).");
    sample(out, "mist_unit_lease_expirations_total", uint64_t(g.farm.lease_expirations));
    header(out, "mist_unit_leases_lost_total", "counter",
           "Heartbeats that found their unit's lease taken by another attempt.");
    sample(out, "mist_unit_leases_lost_total", uint64_t(g.farm.leases_lost));
    header(out, "mist_unit_commits_refused_total", "counter",
           "Unit commits refused because the lease was no longer theirs (fencing).");
    sample(out, "mist_unit_commits_refused_total", uint64_t(g.farm.commits_refused));
    unit_render_seconds.write(out, "mist_unit_render_seconds", "Render time of one work unit.");
    unit_commit_seconds.write(out, "mist_unit_commit_seconds",
                              "Time to commit one unit's film to the store.");
    unit_claim_seconds.write(out, "mist_unit_claim_seconds",
                             "Time of a claim that got a unit (this process's workers).");
    queue_wait_seconds.write(out, "mist_job_queue_wait_seconds",
                             "Time from submission to the start of rendering.");
    job_duration_seconds.write(out, "mist_job_duration_seconds",
                               "Time from the start of rendering to the end.");
    header(out, "mist_samples_total", "counter",
           "Camera samples in the work units this process committed.");
    sample(out, "mist_samples_total", samples.load());
    header(out, "mist_rays_total", "counter",
           "Rays traced (camera, bounce and shadow) in the units this process committed.");
    sample(out, "mist_rays_total", rays.load());
    header(out, "mist_invalid_samples_total", "counter",
           "Samples dropped for not being finite and non-negative, by kind.");
    sample(out, "mist_invalid_samples_total{kind=\"nan\"}", invalid_nan.load());
    sample(out, "mist_invalid_samples_total{kind=\"inf\"}", invalid_inf.load());
    sample(out, "mist_invalid_samples_total{kind=\"negative\"}", invalid_negative.load());
    header(out, "mist_http_requests_total", "counter", "HTTP requests handled.");
    sample(out, "mist_http_requests_total", http_requests.load());
    header(out, "mist_scene_cache_hits_total", "counter", "Work units that reused a built scene.");
    sample(out, "mist_scene_cache_hits_total", scene_cache_hits.load());
    header(out, "mist_scene_cache_misses_total", "counter", "Work units that built their scene.");
    sample(out, "mist_scene_cache_misses_total", scene_cache_misses.load());
    return out;
}

std::string Metrics::render_worker() const {
    std::string out;
    header(out, "mist_build_info", "gauge", "Build information.");
    out += "mist_build_info{version=\"" MIST_VERSION "\"} 1\n";
    header(out, "mist_units_claimed_total", "counter", "Work units this worker claimed.");
    sample(out, "mist_units_claimed_total", units_claimed.load());
    header(out, "mist_samples_total", "counter", "Camera samples in the units it committed.");
    sample(out, "mist_samples_total", samples.load());
    unit_render_seconds.write(out, "mist_unit_render_seconds", "Render time of one work unit.");
    unit_claim_seconds.write(out, "mist_unit_claim_seconds", "Time of a claim that got a unit.");
    unit_commit_seconds.write(out, "mist_unit_commit_seconds",
                              "Time to commit one unit's film to the store.");
    return out;
}

}  // namespace mist::server
