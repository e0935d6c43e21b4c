// Render jobs: a scene and settings in, split into work units; the units' films merged in
// unit order, with previews of the merged prefix, and the images out.
#include <spdlog/spdlog.h>

#include <chrono>

#include "formats/render_stats.h"
#include "renderer/film/film_file.h"
#include "renderer/film/image_io.h"
#include "server/jobs/job_files.h"
#include "server/jobs/job_service.h"
#include "server/units/render_unit.h"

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
    // What a worker anywhere needs besides the scene: the limit its units' seconds add up to.
    job.spec["time_limit_seconds"] = m_config.job_time_limit_seconds;
    job.idempotency_key = idempotency_key;
    job.body_hash = body_hash_hex(body_text);
    job.created_at = unix_now();
    job.spp_total = req.settings.spp;
    job.pixels = int64_t(req.desc.camera.width) * int64_t(req.desc.camera.height);
    std::vector<nlohmann::json> units;
    for (const WorkUnit& u :
         plan_units(req.desc.camera.width, req.desc.camera.height, uint32_t(req.settings.spp),
                    req.settings.target_error > 0, m_config.unit_sizing))
        units.push_back(to_json(u));
    const Submitted sub = enqueue(std::move(job), units);
    if (!sub.existed)
        spdlog::info("job {}: queued (priority {}, {}x{}, {} spp, {} units)", sub.job.id,
                     sub.job.priority, req.desc.camera.width, req.desc.camera.height,
                     req.settings.spp, units.size());
    return sub;
}

void JobService::assemble_render(JobRecord& job, const UnitCounts& counts) {
    try {
        SceneJsonOptions options;
        options.base_dir = m_config.scenes_dir;
        const JobRequest req = job_request_from_spec(job.spec, options);
        const int width = req.desc.camera.width, height = req.desc.camera.height;
        auto [it, fresh] = m_assemblies.try_emplace(job.id);
        Assembly& a = it->second;
        if (fresh) a.film = Film(width, height, req.settings.technique_aovs);
        const int before = a.next;
        // Unit order: a unit merges only after every unit before it, so the film is the same
        // whatever order the units were committed in.
        while (a.next < counts.total) {
            std::optional<UnitOutput> out = m_store->unit_output(job.id, a.next);
            if (!out) break;
            const FilmCheckpoint part = decode_film(out->film);
            a.film.merge_window(part.film);
            add_unit_stats(out->stats, a.totals, width);
            ++a.next;
        }
        if (a.next == before && a.next < counts.total) return;
        const uint32_t spp = uint32_t(req.settings.spp);
        job.units_done = counts.done;
        job.spp_done = job.pixels > 0 ? std::min<int64_t>(spp, counts.samples / job.pixels) : 0;
        const auto now = std::chrono::steady_clock::now();
        if (a.next < counts.total) {
            m_store->update(job);
            if (req.write_png && now - a.last_preview > std::chrono::milliseconds(500)) {
                m_files->write_preview(job.id, a.film, req.settings.gamma);
                a.last_preview = now;
            }
            return;
        }
        RenderResult& r = a.totals;
        r.spp_done = spp;
        r.converged = false;
        if (req.settings.target_error > 0) {
            // Adaptive: the most samples any pixel took, as a single render reports it.
            uint32_t most = 0;
            for (int y = 0; y < height; ++y)
                for (int x = 0; x < width; ++x) most = std::max(most, a.film.pixel(x, y).count);
            r.spp_done = most;
            r.converged = most < spp;
        }
        job.spp_done = r.spp_done;
        // The scene decides which kernel the stats name (the workers' scene, from the cache).
        bool hit = false;
        const std::shared_ptr<const Scene> scene = m_scene_cache.get_or_build(
            SceneCache::content_hash(req.scene.dump()),
            [&] { return std::shared_ptr<const Scene>(build_scene(req.desc)); }, hit);
        job.stats = render_stats_json(r, a.film, *scene, req.settings);
        // The final image replaces the preview.
        m_files->write_images(job.id, a.film, req.settings.gamma, req.write_exr, req.write_png);
        finish(job, JobStatus::Succeeded, "", "");
    } catch (const StoreUnavailable&) {
        throw;  // the store is away (a database restarting): the next round merges again
    } catch (const InputError& e) {
        finish(job, JobStatus::Failed, "invalid_scene", e.what());
    } catch (const std::exception& e) {
        finish(job, JobStatus::Failed, "internal_error", e.what());
    }
}

}  // namespace mist::server
