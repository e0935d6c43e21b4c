#include "renderer/progressive.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include "renderer/adaptive.h"

namespace mist {

RenderResult render_progressive(const Scene& scene, const RenderSettings& settings, Film& film,
                                const RenderBudget& budget, RenderControl* control,
                                const PassCallback& on_pass) {
    using Clock = std::chrono::steady_clock;
    const auto start = Clock::now();
    const bool timed = budget.seconds > 0;
    // spp == 0: no sample bound, only time (or one pass when there is no time budget either).
    const uint32_t target =
        budget.spp > 0 ? budget.spp : (timed ? std::numeric_limits<uint32_t>::max() : 1u);
    RenderResult result;
    result.spp_done = budget.first_spp;
    const size_t pixels = film.window().pixel_count();
    const bool adaptive = settings.target_error > 0;
    std::vector<uint8_t> active;
    result.active_pixels = pixels;
    uint64_t samples_taken = 0;  // by this call, over all pixels
    // A resumed render (mist compare's segments, a checkpointed job) goes on growing its passes
    // where an uninterrupted one would be: as many samples as the film holds. Starting again at
    // 1 spp costs more than the pass count: a pass of few samples per pixel reloads each tile's
    // part of the BVH for few rays (on the bench dragon a 1-spp pass costs 1.6x a sample of a
    // 64-spp pass). Under a time budget the first pass stays at 1 spp, which measures the rate.
    uint32_t pass_spp = timed ? 1u : std::clamp(budget.first_spp, 1u, kMaxPassSpp);
    Film scratch;
    while (result.spp_done < target) {
        if (adaptive) {
            result.active_pixels = update_active_pixels(film, settings.target_error, active);
            if (result.active_pixels == 0) {
                result.converged = true;
                break;
            }
        }
        uint32_t n = std::min(pass_spp, target - result.spp_done);
        if (timed && samples_taken > 0) {
            const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
            const double remaining = budget.seconds - elapsed;
            if (remaining <= 0) break;
            // Seconds per sample so far, times the samples one spp costs now.
            const double per_spp =
                elapsed / double(samples_taken) * double(std::max<size_t>(result.active_pixels, 1));
            const double fits = per_spp > 0 ? remaining / per_spp : double(n);
            if (fits < 1.0) break;
            n = uint32_t(std::min<double>(n, std::floor(fits)));
        }
        Film* target_film = &film;
        if (budget.whole_passes) {
            scratch = Film(film.window(), film.has_technique_aovs());
            target_film = &scratch;
        }
        const PassStats pass = render_pass(scene, settings, *target_film, result.spp_done, n,
                                           control, adaptive ? &active : nullptr);
        // A canceled pass merged whole is dropped, and its samples are not counted.
        if (pass.canceled && budget.whole_passes) {
            result.stats.canceled = true;
            break;
        }
        result.stats.add(pass, scene.camera.width);
        if (pass.canceled) break;
        if (budget.whole_passes) film.merge(scratch);
        result.spp_done += n;
        samples_taken += pass.samples;
        result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
        if (on_pass) on_pass(result.spp_done, result);
        pass_spp = std::min(pass_spp * 2, kMaxPassSpp);
    }
    if (adaptive && !result.converged && !result.stats.canceled)
        result.active_pixels = update_active_pixels(film, settings.target_error, active);
    result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    return result;
}

}  // namespace mist
