// Comparison jobs: one scene rendered under several strategies against a reference, on the
// same queue as render jobs (compare/comparison.h does the work).
#include <spdlog/spdlog.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "server/jobs/job_files.h"
#include "server/jobs/job_service.h"
#include "server/requests/comparison_request.h"

namespace mist::server {
namespace {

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
    job.body_hash = body_hash_hex("comparison:" + body_text);
    job.created_at = unix_now();
    for (const int64_t u : comparison_stage_units(req)) job.spp_total += u;
    // One unit, run where the server's data folder is (the reference image and the stage
    // checkpoints live there).
    const Submitted sub = enqueue(std::move(job), {nlohmann::json{{"comparison", true}}});
    if (!sub.existed)
        spdlog::info("job {}: comparison queued (priority {}, {}x{}, {} strategies)", sub.job.id,
                     sub.job.priority, req.desc.camera.width, req.desc.camera.height,
                     req.strategies.size());
    return sub;
}

ComparisonUnitResult JobService::run_comparison_unit(const ClaimedUnit& claimed,
                                                     RenderControl& control) {
    // Stage checkpoints: an interrupted comparison goes on from its completed passes. A job that
    // ends in any other way (done, canceled, failed) will not go on: its checkpoints go with it.
    const JobRecord& job = claimed.job;
    const std::filesystem::path dir = job_dir(job.id);
    const std::filesystem::path checkpoint_dir = dir / "checkpoints";
    // Where the reference job's image.exr is copied to when it is not a file here (a farm).
    const std::filesystem::path reference_copy = dir / ".reference.exr";
    struct RemoveCopy {
        const std::filesystem::path& path;
        ~RemoveCopy() {
            std::error_code ec;
            std::filesystem::remove(path, ec);
        }
    } remove_copy{reference_copy};
    const auto drop_checkpoints = [&] {
        std::error_code ec;
        std::filesystem::remove_all(checkpoint_dir, ec);
    };
    ComparisonUnitResult out;
    const auto failed = [&](const std::string& code, const std::string& message) {
        drop_checkpoints();
        out.kind = ComparisonUnitResult::Kind::Failed;
        out.code = code;
        out.message = message;
        out.permanent = true;
        return out;
    };
    try {
        SceneJsonOptions options;
        options.base_dir = m_config.scenes_dir;
        const ComparisonJobRequest req = comparison_request_from_spec(job.spec, options);
        ComparisonRequest creq = req.to_comparison();
        if (req.reference_job > 0) {
            // Checked at submission too; it can have been deleted since.
            const std::optional<std::filesystem::path> file =
                m_files->local_path(req.reference_job, "image.exr", reference_copy);
            if (!file)
                throw InputError("/reference/job", "job " + std::to_string(req.reference_job) +
                                                       " has no image.exr any more");
            creq.reference.file = *file;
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
        int64_t progress = 0;
        auto last_progress = started;
        const ComparisonResult result = run_comparison(
            creq,
            [&](const ComparisonProgress& p) {
                int64_t done = 0;
                for (int i = 0; i < p.stage && i < int(units.size()); ++i) done += units[size_t(i)];
                const bool ms = timed && !(ref_stage && p.stage == 0);
                const int64_t in_stage = ms ? int64_t(p.seconds * 1000) : int64_t(p.spp_done);
                if (p.stage < int(units.size())) done += std::min(in_stage, units[size_t(p.stage)]);
                const auto now = std::chrono::steady_clock::now();
                if (done != progress && now - last_progress > std::chrono::milliseconds(200)) {
                    // A comparison is one unit: its progress is recorded as it goes.
                    progress = done;
                    last_progress = now;
                    std::lock_guard lock(m_state_mutex);
                    if (std::optional<JobRecord> j = m_store->get(job.id);
                        j && j->status == JobStatus::Running) {
                        j->spp_done = done;
                        m_store->update(*j);
                    }
                }
                const double elapsed = std::chrono::duration<double>(now - started).count();
                if (limit_s > 0 && elapsed > limit_s && !timed_out) {
                    timed_out = true;
                    control.cancel = true;
                }
            },
            &control);
        m_metrics.samples += result.samples_rendered;
        m_metrics.rays += result.rays_rendered;
        if (result.resumed_stages > 0)
            spdlog::info("job {}: comparison resumed {} stage(s) from checkpoints", job.id,
                         result.resumed_stages);
        if (timed_out)
            return failed("time_limit",
                          "the job time limit is " + std::to_string(int(limit_s)) + " s");
        if (result.canceled) {
            // A shutdown: checkpointed, it goes on after the restart. A cancel: the job is
            // finished already and the checkpoints go when its folder does.
            if (m_stopping)
                spdlog::info("job {}: comparison interrupted by shutdown; checkpointed", job.id);
            else
                drop_checkpoints();
            out.kind = ComparisonUnitResult::Kind::Released;
            return out;
        }
        write_comparison_outputs(m_files->staging_dir(job.id), result);
        m_files->publish(job.id);  // before the commit: a comparison that succeeded has them
        drop_checkpoints();
        out.output.unit = claimed.lease.unit;
        out.output.stats = comparison_report_json(result);
        out.output.seconds =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
        return out;
    } catch (const InputError& e) {
        return failed("invalid_request", e.what());
    } catch (const std::exception& e) {
        return failed("internal_error", e.what());
    }
}

void JobService::assemble_comparison(JobRecord& job, const UnitCounts& counts) {
    if (counts.total == 0 || counts.done < counts.total) return;
    std::optional<UnitOutput> out = m_store->unit_output(job.id, 0);
    if (!out) return;
    job.stats = out->stats;
    job.spp_done = job.spp_total;
    job.units_done = counts.done;
    finish(job, JobStatus::Succeeded, "", "");
}

}  // namespace mist::server
