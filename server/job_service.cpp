#include "server/job_service.h"

#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

#include "api/comparison_request.h"
#include "api/render_stats.h"
#include "renderer/film/film_file.h"
#include "renderer/film/image_io.h"
#include "renderer/progressive.h"

namespace mist::server {
namespace {

constexpr int kFinishAttempts = 4;  // 0.2 + 0.8 + 3.2 s of waits between them

std::string fnv_hex(const std::string& text) {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)SceneCache::content_hash(text));
    return buf;
}

/// Flushes a file's (or a folder's) data to the disk; throws with errno's reason on failure.
void fsync_path(const std::filesystem::path& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0 || ::fsync(fd) != 0) {
        const int err = errno;
        if (fd >= 0) ::close(fd);
        throw std::runtime_error(path.string() + ": cannot flush to disk: " + std::strerror(err));
    }
    ::close(fd);
}

/// Writes through a temporary name, flushes it, renames, and flushes the folder, so that a
/// reader never sees a half-written file and a crash or power loss after the job says
/// succeeded never leaves an empty or torn one. A failed write leaves no temporary behind.
void write_image_atomically(const std::filesystem::path& path, const Film& film, float gamma) {
    const std::filesystem::path tmp = path.parent_path() / (".tmp-" + path.filename().string());
    try {
        write_image(tmp, film, gamma);
        fsync_path(tmp);
        std::filesystem::rename(tmp, path);
    } catch (...) {
        std::error_code ec;
        std::filesystem::remove(tmp, ec);
        throw;
    }
    fsync_path(path.parent_path());
}

/// A comparison's progress units, stage by stage (reference first, then each strategy): samples
/// per pixel, or for a strategy under a seconds budget its budget in milliseconds. Progress is
/// the units done over their sum.
std::vector<int64_t> comparison_stage_units(const ComparisonJobRequest& req) {
    std::vector<int64_t> units;
    if (req.reference.kind == ReferenceSpec::Kind::Render) units.push_back(req.reference.spp);
    const int64_t per_strategy = req.budget.spp > 0
                                     ? int64_t(req.budget.spp)
                                     : std::max<int64_t>(1, int64_t(req.budget.seconds * 1000));
    units.insert(units.end(), req.strategies.size(), per_strategy);
    return units;
}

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

JobService::Submitted JobService::submit(const nlohmann::json& body, const std::string& body_text,
                                         const std::string& idempotency_key) {
    SceneJsonOptions options;
    options.base_dir = m_config.scenes_dir;
    options.source = "scene";
    const JobRequest req = parse_job_request(body, options, m_config.limits);

    JobRecord job;
    job.name = req.name;
    job.priority = req.priority;
    job.spec = req.to_spec();
    job.idempotency_key = idempotency_key;
    job.body_hash = fnv_hex(body_text);
    job.created_at = unix_now();
    job.spp_total = req.settings.spp;
    const Submitted sub = enqueue(std::move(job));
    if (!sub.existed)
        spdlog::info("job {}: queued (priority {}, {}x{}, {} spp)", sub.job.id, sub.job.priority,
                     req.desc.camera.width, req.desc.camera.height, req.settings.spp);
    return sub;
}

JobService::Submitted JobService::submit_comparison(const nlohmann::json& body,
                                                    const std::string& body_text,
                                                    const std::string& idempotency_key) {
    SceneJsonOptions options;
    options.base_dir = m_config.scenes_dir;
    options.source = "scene";
    const ComparisonJobRequest req = parse_comparison_request(body, options, m_config.limits);
    if (req.reference_job > 0) {
        // Checked now so that a bad reference is a 422, not a failed comparison later.
        const std::optional<JobRecord> ref = m_store->get(req.reference_job);
        const std::string what = "job " + std::to_string(req.reference_job);
        if (!ref || ref->kind != kKindRender)
            throw InputError("/reference/job", what + " is not a render job");
        if (ref->status != JobStatus::Succeeded)
            throw InputError("/reference/job",
                             what + " is " + to_string(ref->status) + ", not succeeded");
        SceneJsonOptions ref_options;
        ref_options.base_dir = m_config.scenes_dir;
        const JobRequest r = job_request_from_spec(ref->spec, ref_options);
        if (!r.write_exr) throw InputError("/reference/job", what + " has no image.exr");
        if (r.desc.camera.width != req.desc.camera.width ||
            r.desc.camera.height != req.desc.camera.height)
            throw InputError("/reference/job", what + " is " + std::to_string(r.desc.camera.width) +
                                                   "x" + std::to_string(r.desc.camera.height) +
                                                   ", the scene " +
                                                   std::to_string(req.desc.camera.width) + "x" +
                                                   std::to_string(req.desc.camera.height));
    }
    JobRecord job;
    job.kind = kKindComparison;
    job.name = req.name;
    job.priority = req.priority;
    job.spec = req.to_spec();
    job.idempotency_key = idempotency_key;
    // Keyed by kind too: the same key and body sent to /v1/jobs is a different request.
    job.body_hash = fnv_hex("comparison:" + body_text);
    job.created_at = unix_now();
    for (const int64_t u : comparison_stage_units(req)) job.spp_total += u;
    const Submitted sub = enqueue(std::move(job));
    if (!sub.existed)
        spdlog::info("job {}: comparison queued (priority {}, {}x{}, {} strategies)", sub.job.id,
                     sub.job.priority, req.desc.camera.width, req.desc.camera.height,
                     req.strategies.size());
    return sub;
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

void JobService::run_job(JobRecord job, const std::shared_ptr<LiveJob>& live) {
    try {
        SceneJsonOptions options;
        options.base_dir = m_config.scenes_dir;
        const JobRequest req = job_request_from_spec(job.spec, options);
        bool hit = false;
        const std::shared_ptr<const Scene> scene = m_scene_cache.get_or_build(
            SceneCache::content_hash(req.scene.dump()),
            [&] { return std::shared_ptr<const Scene>(build_scene(req.desc)); }, hit);
        (hit ? m_metrics.scene_cache_hits : m_metrics.scene_cache_misses)++;

        const std::filesystem::path dir = job_dir(job.id);
        std::filesystem::create_directories(dir);
        Film film(scene->camera.width, scene->camera.height, req.settings.technique_aovs);
        RenderBudget budget{uint32_t(req.settings.spp), m_config.job_time_limit_seconds};
        // Passes land in the film only when complete, so the film is always a valid checkpoint:
        // after a shutdown or a crash the job resumes from its last one.
        budget.whole_passes = true;
        const std::filesystem::path checkpoint = dir / "checkpoint.film";
        if (auto resumed =
                load_film(checkpoint, film.width(), film.height(), film.has_technique_aovs());
            resumed && resumed->spp_done < budget.spp) {
            film = std::move(resumed->film);
            budget.first_spp = resumed->spp_done;
            live->spp_done = budget.first_spp;
            spdlog::info("job {}: resuming from a checkpoint at {} spp", job.id, budget.first_spp);
        }
        const int threads = m_config.render_threads > 0 ? m_config.render_threads
                                                        : tbb::this_task_arena::max_concurrency();
        tbb::task_arena arena(threads);
        auto last_preview = std::chrono::steady_clock::now();
        auto last_checkpoint = last_preview;
        RenderResult result;
        arena.execute([&] {
            result = render_progressive(
                *scene, req.settings, film, budget, &live->control,
                [&](uint32_t done, const RenderResult&) {
                    live->spp_done = done;
                    if (done >= budget.spp) return;
                    const auto now = std::chrono::steady_clock::now();
                    if (now - last_preview > std::chrono::milliseconds(500)) {
                        write_image_atomically(dir / "preview.png", film, req.settings.gamma);
                        last_preview = now;
                    }
                    if (now - last_checkpoint > std::chrono::seconds(10)) {
                        save_film(checkpoint, film, done);
                        last_checkpoint = now;
                    }
                });
        });
        m_metrics.samples += result.stats.samples;
        m_metrics.rays += result.stats.rays;
        m_metrics.invalid_nan += result.stats.invalid.nan;
        m_metrics.invalid_inf += result.stats.invalid.inf;
        m_metrics.invalid_negative += result.stats.invalid.negative;
        job.spp_done = result.spp_done;

        std::error_code ec;
        if (live->user_canceled) {
            job.stats = render_stats_json(result, film, *scene, req.settings);
            std::filesystem::remove(checkpoint, ec);
            return finish(job, JobStatus::Canceled, "canceled", "canceled while running");
        }
        if (result.stats.canceled) {  // server shutdown: checkpoint, and go on after the restart
            save_film(checkpoint, film, result.spp_done);
            job.status = JobStatus::Queued;
            m_store->update(job);
            spdlog::info("job {}: interrupted by shutdown at {} spp; checkpointed, stays queued",
                         job.id, result.spp_done);
            return;
        }
        std::filesystem::remove(checkpoint, ec);
        job.stats = render_stats_json(result, film, *scene, req.settings);
        // Adaptive sampling (target_error) may stop every pixel before budget.spp: done.
        if (result.spp_done < budget.spp && !result.converged) {
            return finish(job, JobStatus::Failed, "time_limit",
                          "stopped at " + std::to_string(result.spp_done) + " of " +
                              std::to_string(budget.spp) + " spp: the job time limit is " +
                              std::to_string(int(m_config.job_time_limit_seconds)) + " s");
        }
        if (req.write_exr) write_image_atomically(dir / "image.exr", film, req.settings.gamma);
        if (req.write_png) write_image_atomically(dir / "image.png", film, req.settings.gamma);
        // The final image replaces the preview.
        std::filesystem::remove(dir / "preview.png", ec);
        if (req.write_png) std::filesystem::copy_file(dir / "image.png", dir / "preview.png", ec);
        finish(job, JobStatus::Succeeded, "", "");
    } catch (const InputError& e) {
        finish(job, JobStatus::Failed, "invalid_scene", e.what());
    } catch (const std::exception& e) {
        finish(job, JobStatus::Failed, "internal_error", e.what());
    }
}

void JobService::run_comparison_job(JobRecord job, const std::shared_ptr<LiveJob>& live) {
    // Stage checkpoints: an interrupted comparison goes on from its completed passes. A job that
    // ends in any other way (done, canceled, failed) will not go on: its checkpoints go with it.
    const std::filesystem::path dir = job_dir(job.id);
    const std::filesystem::path checkpoint_dir = dir / "checkpoints";
    const auto drop_checkpoints = [&] {
        std::error_code ec;
        std::filesystem::remove_all(checkpoint_dir, ec);
    };
    try {
        SceneJsonOptions options;
        options.base_dir = m_config.scenes_dir;
        const ComparisonJobRequest req = comparison_request_from_spec(job.spec, options);
        ComparisonRequest creq = req.to_comparison();
        if (req.reference_job > 0) {
            creq.reference.file = job_dir(req.reference_job) / "image.exr";
            // Checked at submission too; it can have been deleted since.
            if (!std::filesystem::exists(creq.reference.file))
                throw InputError("/reference/job", "job " + std::to_string(req.reference_job) +
                                                       " has no image.exr any more");
        }
        creq.threads = m_config.render_threads > 0 ? m_config.render_threads
                                                   : tbb::this_task_arena::max_concurrency();
        creq.checkpoint_dir = checkpoint_dir;

        const std::vector<int64_t> units = comparison_stage_units(req);
        const bool timed = req.budget.seconds > 0;
        const bool ref_stage = req.reference.kind == ReferenceSpec::Kind::Render;
        const auto started = std::chrono::steady_clock::now();
        const double limit_s = m_config.job_time_limit_seconds;
        bool timed_out = false;
        const ComparisonResult result = run_comparison(
            creq,
            [&](const ComparisonProgress& p) {
                int64_t done = 0;
                for (int i = 0; i < p.stage && i < int(units.size()); ++i) done += units[size_t(i)];
                const bool ms = timed && !(ref_stage && p.stage == 0);
                const int64_t in_stage = ms ? int64_t(p.seconds * 1000) : int64_t(p.spp_done);
                if (p.stage < int(units.size())) done += std::min(in_stage, units[size_t(p.stage)]);
                live->spp_done = done;
                const double elapsed =
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - started)
                        .count();
                if (limit_s > 0 && elapsed > limit_s && !timed_out) {
                    timed_out = true;
                    live->control.cancel = true;
                }
            },
            &live->control);
        m_metrics.samples += result.samples_rendered;
        m_metrics.rays += result.rays_rendered;
        if (result.resumed_stages > 0)
            spdlog::info("job {}: comparison resumed {} stage(s) from checkpoints", job.id,
                         result.resumed_stages);
        job.spp_done = live->spp_done;
        if (live->user_canceled) {
            drop_checkpoints();
            return finish(job, JobStatus::Canceled, "canceled", "canceled while running");
        }
        if (timed_out) {
            drop_checkpoints();
            return finish(job, JobStatus::Failed, "time_limit",
                          "the job time limit is " + std::to_string(int(limit_s)) + " s");
        }
        if (result.canceled) {  // server shutdown: checkpointed; it goes on after the restart
            job.status = JobStatus::Queued;
            m_store->update(job);
            spdlog::info("job {}: comparison interrupted by shutdown; checkpointed, stays queued",
                         job.id);
            return;
        }
        write_comparison_outputs(dir, result);
        drop_checkpoints();
        job.stats = comparison_report_json(result);
        job.spp_done = job.spp_total;
        finish(job, JobStatus::Succeeded, "", "");
    } catch (const InputError& e) {
        drop_checkpoints();
        finish(job, JobStatus::Failed, "invalid_request", e.what());
    } catch (const std::exception& e) {
        drop_checkpoints();
        finish(job, JobStatus::Failed, "internal_error", e.what());
    }
}

}  // namespace mist::server
