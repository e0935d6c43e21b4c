// Render jobs: a scene and settings in, progressive passes with previews, the image out.
#include <spdlog/spdlog.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <thread>

#include "formats/render_stats.h"
#include "renderer/film/film_file.h"
#include "renderer/film/image_io.h"
#include "renderer/progressive.h"
#include "server/jobs/job_files.h"
#include "server/jobs/job_service.h"

namespace mist::server {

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
    job.body_hash = body_hash_hex(body_text);
    job.created_at = unix_now();
    job.spp_total = req.settings.spp;
    const Submitted sub = enqueue(std::move(job));
    if (!sub.existed)
        spdlog::info("job {}: queued (priority {}, {}x{}, {} spp)", sub.job.id, sub.job.priority,
                     req.desc.camera.width, req.desc.camera.height, req.settings.spp);
    return sub;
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

}  // namespace mist::server
