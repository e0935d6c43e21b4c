#include "server/units/unit_worker.h"

#include <spdlog/spdlog.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <thread>

#include "formats/diagnostics.h"
#include "renderer/film/film_file.h"
#include "renderer/wavefront/wavefront_render.h"
#include "server/requests/job_request.h"
#include "server/units/render_unit.h"

namespace mist::server {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
    return std::chrono::duration<double>(Clock::now() - t).count();
}

std::string unit_name(const UnitLease& l) {
    return std::to_string(l.job_id) + "/" + std::to_string(l.unit);
}

/// Extends the lease every third of its length while a unit renders, and stops the render when
/// the lease is lost, the job finished or the worker is stopping (looked at every 50 ms). A
/// store that does not answer is tried again at the next beat: the render goes on, and its
/// commit tells whether the lease survived.
class Heartbeat {
  public:
    Heartbeat(JobStore& store, const UnitLease& lease, double lease_seconds, RenderControl& control,
              const std::atomic<bool>& stop)
        : m_thread([&store, lease, lease_seconds, &control, &stop, this] {
              const double period = std::max(0.05, lease_seconds / 3);
              auto next_beat = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                  std::chrono::duration<double>(period));
              std::unique_lock lock(m_mutex);
              while (!m_done) {
                  m_wake.wait_for(lock, std::chrono::milliseconds(50));
                  if (m_done) break;
                  if (stop) control.cancel = true;
                  if (Clock::now() < next_beat) continue;
                  next_beat = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                 std::chrono::duration<double>(period));
                  lock.unlock();
                  LeaseState state = LeaseState::Held;
                  try {
                      state = store.heartbeat(lease, lease_seconds);
                  } catch (const std::exception& e) {
                      spdlog::warn("unit {}: heartbeat failed: {}", unit_name(lease), e.what());
                  }
                  lock.lock();
                  if (state != LeaseState::Held) {
                      m_state = state;
                      control.cancel = true;
                      break;
                  }
              }
          }) {}
    /// Waits for a beat in flight. One on a dead network returns within the connection's TCP
    /// limits (about 10 s, PgConnection::connect) plus one reconnect attempt; leaving it
    /// behind would not bring the commit sooner, since the store's one connection is busy
    /// until it returns.
    ~Heartbeat() {
        {
            std::lock_guard lock(m_mutex);
            m_done = true;
        }
        m_wake.notify_all();
        m_thread.join();
    }
    LeaseState state() {
        std::lock_guard lock(m_mutex);
        return m_state;
    }

  private:
    std::mutex m_mutex;
    std::condition_variable m_wake;
    bool m_done = false;
    LeaseState m_state = LeaseState::Held;
    std::thread m_thread;  // last: started once the members above exist
};

}  // namespace

std::string worker_build(const std::string& version) {
    return "mist " + version + (wavefront_available() ? " wavefront-avx2" : " no-wavefront");
}

UnitWorker::UnitWorker(JobStore& store, UnitWorkerConfig config, SceneCache& scenes,
                       Metrics* metrics, Hooks hooks)
    : m_store(store),
      m_config(std::move(config)),
      m_scenes(scenes),
      m_metrics(metrics),
      m_hooks(std::move(hooks)) {}

void UnitWorker::report(const std::string& current) {
    try {
        m_store.worker_seen(m_config.info, current, m_pending);
        m_pending = {};
    } catch (const std::exception& e) {
        spdlog::debug("worker {}: cannot record its state: {}", m_config.info.name, e.what());
    }
}

void UnitWorker::run(const std::atomic<bool>& stop, const std::function<void(double)>& wait) {
    auto last_seen = Clock::now() - std::chrono::hours(1);
    double backoff = m_config.idle_poll_seconds;
    while (!stop) {
        bool worked = false;
        try {
            worked = work_once(stop);
            backoff = m_config.idle_poll_seconds;
        } catch (const std::exception& e) {
            // The store is unreachable (a database restarting): wait longer each time, to 5 s.
            spdlog::warn("worker {}: cannot claim work: {} (trying again in {:.1f} s)",
                         m_config.info.name, e.what(), backoff);
            wait(backoff);
            backoff = std::min(5.0, backoff * 2);
            continue;
        }
        if (worked) continue;
        if (seconds_since(last_seen) > m_config.lease_seconds / 3) {
            report("");
            last_seen = Clock::now();
        }
        wait(m_config.idle_poll_seconds);
    }
}

bool UnitWorker::work_once(const std::atomic<bool>& stop) {
    const auto claim_start = Clock::now();
    std::optional<ClaimedUnit> claimed =
        m_store.claim(m_config.info, m_config.lease_seconds, m_config.max_attempts);
    if (!claimed) return false;
    if (m_metrics) m_metrics->unit_claim_seconds.observe(seconds_since(claim_start));
    if (claimed->took_expired) m_pending.lease_expirations++;
    if (m_metrics) {
        m_metrics->units_claimed++;
        if (claimed->started_job)
            m_metrics->queue_wait_seconds.observe(claimed->job.started_at -
                                                  claimed->job.created_at);
    }
    if (claimed->took_expired)
        spdlog::warn("unit {}: its lease had expired; attempt {} on {}", unit_name(claimed->lease),
                     claimed->lease.attempt, m_config.info.name);
    report(unit_name(claimed->lease));
    RenderControl control;
    if (m_hooks.on_start) m_hooks.on_start(claimed->lease.job_id, &control);
    Outcome outcome = Outcome::Failed;
    try {
        outcome = do_unit(*claimed, control, stop);
    } catch (...) {
        if (m_hooks.on_end) m_hooks.on_end(claimed->lease.job_id, &control);
        throw;
    }
    if (m_hooks.on_end) m_hooks.on_end(claimed->lease.job_id, &control);
    m_pending.units_done += outcome == Outcome::Committed;
    m_pending.failures += outcome == Outcome::Failed;
    m_pending.commits_refused += outcome == Outcome::Refused;
    report("");
    if (outcome == Outcome::Committed && m_hooks.on_commit)
        m_hooks.on_commit(claimed->lease.job_id);
    return true;
}

UnitWorker::Outcome UnitWorker::do_unit(const ClaimedUnit& claimed, RenderControl& control,
                                        const std::atomic<bool>& stop) {
    const UnitLease& lease = claimed.lease;
    if (claimed.job.kind == kKindRender) return do_render_unit(claimed, control, stop);
    if (claimed.job.kind != kKindComparison || !m_hooks.run_comparison) {
        m_store.fail_unit(lease, "internal_error",
                          "this worker cannot run " + claimed.job.kind + " units", false,
                          m_config.max_attempts);
        return Outcome::Failed;
    }
    std::optional<Heartbeat> beat;
    beat.emplace(m_store, lease, m_config.lease_seconds, control, stop);
    const ComparisonUnitResult r = m_hooks.run_comparison(claimed, control);
    const LeaseState state = beat->state();
    beat.reset();
    if (r.kind == ComparisonUnitResult::Kind::Released || state != LeaseState::Held) {
        if (state == LeaseState::Held) m_store.release_unit(lease);
        return Outcome::Released;
    }
    if (r.kind == ComparisonUnitResult::Kind::Failed) {
        m_store.fail_unit(lease, r.code, r.message, r.permanent, m_config.max_attempts);
        return Outcome::Failed;
    }
    if (!m_store.commit(lease, r.output)) return Outcome::Refused;
    return Outcome::Committed;
}

UnitWorker::Outcome UnitWorker::do_render_unit(const ClaimedUnit& claimed, RenderControl& control,
                                               const std::atomic<bool>& stop) {
    const UnitLease& lease = claimed.lease;
    const auto fail = [&](const std::string& code, const std::string& message, bool permanent) {
        spdlog::warn("unit {}: {} ({}: {})", unit_name(lease), permanent ? "failed" : "will retry",
                     code, message);
        m_store.fail_unit(lease, code, message, permanent, m_config.max_attempts);
        return Outcome::Failed;
    };
    WorkUnit unit;
    JobRequest req;
    std::shared_ptr<const Scene> scene;
    try {
        unit = work_unit_from_json(claimed.unit);
        SceneJsonOptions options;
        options.base_dir = m_config.scenes_dir;
        req = job_request_from_spec(claimed.job.spec, options);
        bool hit = false;
        scene = m_scenes.get_or_build(
            SceneCache::content_hash(req.scene.dump()),
            [&] { return std::shared_ptr<const Scene>(build_scene(req.desc)); }, hit);
        if (m_metrics) (hit ? m_metrics->scene_cache_hits : m_metrics->scene_cache_misses)++;
    } catch (const InputError& e) {
        return fail("invalid_scene", e.what(), true);
    } catch (const std::exception& e) {
        return fail("invalid_scene", e.what(), true);
    }

    // The job's time limit counts the render seconds of its units: what is left of it bounds
    // this one.
    const double time_limit =
        claimed.job.spec.value("time_limit_seconds", m_config.job_time_limit_seconds);
    double seconds_limit = 0;
    if (time_limit > 0) {
        const double spent = m_store.unit_counts(lease.job_id).seconds;
        seconds_limit = time_limit - spent;
        if (seconds_limit <= 0)
            return fail("time_limit",
                        "the job time limit is " + std::to_string(int(time_limit)) + " s", true);
    }

    const int threads = m_config.render_threads > 0 ? m_config.render_threads
                                                    : tbb::this_task_arena::max_concurrency();
    tbb::task_arena arena(threads);
    std::optional<Heartbeat> beat;
    beat.emplace(m_store, lease, m_config.lease_seconds, control, stop);
    const auto start = Clock::now();
    RenderedUnit rendered;
    try {
        arena.execute([&] {
            rendered = render_unit(*scene, req.settings, unit, seconds_limit, &control,
                                   [&](uint64_t samples) {
                                       if (m_hooks.on_progress)
                                           m_hooks.on_progress(&control, samples);
                                   });
        });
    } catch (const std::exception& e) {
        beat.reset();
        return fail("internal_error", e.what(), false);
    }
    const LeaseState state = beat->state();
    beat.reset();
    const double render_seconds = seconds_since(start);
    if (m_metrics) m_metrics->unit_render_seconds.observe(render_seconds);
    if (state == LeaseState::Canceled) return Outcome::Stopped;  // the job is over
    if (state == LeaseState::Lost) m_pending.leases_lost++;
    if (rendered.result.stats.canceled || state == LeaseState::Lost) {
        if (state == LeaseState::Lost) {
            // Someone else holds the unit now; a commit would be refused, and is tried anyway
            // only when the render completed (it counts the refusal).
            if (!rendered.complete) return Outcome::Stopped;
        } else if (stop) {
            m_store.release_unit(lease);
            return Outcome::Released;
        } else {
            return Outcome::Stopped;  // canceled in-process: the job finished
        }
    }
    if (!rendered.complete)
        return fail("time_limit",
                    "stopped at " + std::to_string(rendered.result.spp_done) + " of " +
                        std::to_string(unit.end_sample) + " spp in unit " +
                        std::to_string(unit.index) + ": the job time limit is " +
                        std::to_string(int(time_limit)) + " s",
                    true);
    UnitOutput out;
    out.unit = lease.unit;
    out.film = encode_film(rendered.film, rendered.result.spp_done, scene->camera.width,
                           scene->camera.height);
    out.stats = unit_stats_json(rendered.result);
    out.seconds = rendered.result.seconds;
    out.samples = int64_t(rendered.result.stats.samples);
    const auto commit_start = Clock::now();
    // A rendered unit is worth committing once the store answers again (a database restart, a
    // network cut): if the lease passed on meanwhile, the commit is refused, never merged twice.
    bool accepted = false;
    for (double wait = 0.1;; wait = std::min(5.0, wait * 2)) {
        try {
            accepted = m_store.commit(lease, out);
            break;
        } catch (const std::exception& e) {
            if (stop) return Outcome::Stopped;
            spdlog::warn("unit {}: cannot commit yet: {} (trying again in {:.1f} s)",
                         unit_name(lease), e.what(), wait);
            std::this_thread::sleep_for(std::chrono::duration<double>(wait));
        }
    }
    if (m_metrics) m_metrics->unit_commit_seconds.observe(seconds_since(commit_start));
    if (!accepted) {
        spdlog::warn(
            "unit {}: commit of attempt {} refused (the lease had passed to another "
            "worker)",
            unit_name(lease), lease.attempt);
        return Outcome::Refused;
    }
    // Counted once the samples are in the store: the counters add up to the jobs' stats,
    // whatever was rendered and thrown away (canceled, refused, lost units).
    if (m_metrics) {
        const PassStats& s = rendered.result.stats;
        m_metrics->samples += s.samples;
        m_metrics->rays += s.rays;
        m_metrics->invalid_nan += s.invalid.nan;
        m_metrics->invalid_inf += s.invalid.inf;
        m_metrics->invalid_negative += s.invalid.negative;
    }
    return Outcome::Committed;
}

}  // namespace mist::server
