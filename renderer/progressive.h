#pragma once
// A whole render as a sequence of passes: to a sample count, or until a time budget is spent.
// Pass sizes grow (1, 2, 4, ... up to kMaxPassSpp) so that progress and previews come early (a
// resumed render goes on from the size its film's samples reach); under a time budget a pass is
// shrunk to what the measured sample rate says still fits.
#include <cstdint>
#include <functional>

#include "renderer/render.h"

namespace mist {

inline constexpr uint32_t kMaxPassSpp = 64;

struct RenderBudget {
    uint32_t spp = 1;    ///< samples per pixel to reach; 0 = no bound (time decides)
    double seconds = 0;  ///< > 0: stop when this much wall time is spent
    /// Samples [0, first_spp) are already in the film (a resumed checkpoint); rendering goes on
    /// from sample index first_spp, so the result matches an uninterrupted render statistically.
    uint32_t first_spp = 0;
    /// Render each pass into a scratch film and merge it only when complete, so that after a
    /// cancel the film holds exactly the completed passes (what a checkpoint needs).
    bool whole_passes = false;
};

struct RenderResult {
    PassStats stats;
    uint32_t spp_done = 0;  ///< samples per pixel in the film, first_spp included (adaptive:
                            ///< the most any pixel has)
    /// Adaptive sampling (settings.target_error > 0): pixels still above the target at the end,
    /// and whether none was (the render stopped early). Otherwise every pixel, false.
    size_t active_pixels = 0;
    bool converged = false;
    double seconds = 0;  ///< of this call
};

/// Called after every pass with the samples per pixel done so far.
using PassCallback = std::function<void(uint32_t spp_done, const RenderResult& so_far)>;

/// Renders the film's window (the whole image, or one window of it: see render_pass).
RenderResult render_progressive(const Scene& scene, const RenderSettings& settings, Film& film,
                                const RenderBudget& budget, RenderControl* control = nullptr,
                                const PassCallback& on_pass = {});

}  // namespace mist
