#pragma once
// A whole render as a sequence of passes: to a sample count, or until a time budget is spent.
// Pass sizes grow (1, 1, 2, 4, ... up to kMaxPassSpp) so that progress and previews come early;
// under a time budget a pass is shrunk to what the measured sample rate says still fits.
#include <cstdint>
#include <functional>

#include "renderer/render.h"

namespace mist {

inline constexpr uint32_t kMaxPassSpp = 64;

struct RenderBudget {
    uint32_t spp = 1;      ///< samples per pixel to reach; 0 = no bound (time decides)
    double seconds = 0;    ///< > 0: stop when this much wall time is spent
};

struct RenderResult {
    PassStats stats;
    uint32_t spp_done = 0;
    double seconds = 0;
};

/// Called after every pass with the samples per pixel done so far.
using PassCallback = std::function<void(uint32_t spp_done, const RenderResult& so_far)>;

RenderResult render_progressive(const Scene& scene, const RenderSettings& settings, Film& film,
                                const RenderBudget& budget, RenderControl* control = nullptr,
                                const PassCallback& on_pass = {});

}  // namespace mist
