#pragma once
// The parallel loop over a pass's tiles, shared by every kernel (render.cpp's tile loop and the
// wavefront kernel's, wavefront/wavefront_render.cpp): FTZ/DAZ in each task, the cancellation
// polled once per tile, tiles_done counted, the tiles that a ray recording picks, and the stats
// merged once per task, not per sample.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <mutex>

#include "renderer/render.h"
#include "renderer/util/fp_env.h"

namespace mist {

/// Calls `render_tile(x0, y0, log)` for every kTileSize tile of `window`, anchored at its
/// origin ((x0, y0) in image coordinates; the last column and row clipped to the window), only
/// the logged tiles when `logs` is given, each with its own log (else log is null), and merges
/// the PassStats it returns, ordering first-invalid records by `image_width`.
template <class RenderTile>
PassStats for_each_tile(const PixelRect& window, int image_width, RenderControl* control,
                        PassRayLogs* logs, RenderTile&& render_tile) {
    const int tiles_x = (window.width() + kTileSize - 1) / kTileSize;
    const int tiles_y = (window.height() + kTileSize - 1) / kTileSize;
    const int stride = logs ? std::max(logs->tile_stride, 1) : 1;
    if (logs) logs->tiles.assign(size_t((tiles_x * tiles_y + stride - 1) / stride), RayLog{});
    PassStats total;
    std::mutex total_mutex;
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y, 1),
                      [&](const tbb::blocked_range<int>& r) {
                          FtzDazScope ftz;
                          PassStats local;
                          for (int t = r.begin(); t != r.end(); ++t) {
                              if (control && control->cancel.load(std::memory_order_relaxed)) {
                                  local.canceled = true;
                                  break;
                              }
                              if (logs && t % stride != 0)
                                  continue;  // recording: only the logged tiles
                              RayLog* log = logs ? &logs->tiles[size_t(t / stride)] : nullptr;
                              const int x0 = window.x0 + (t % tiles_x) * kTileSize;
                              const int y0 = window.y0 + (t / tiles_x) * kTileSize;
                              local.add(render_tile(x0, y0, log), image_width);
                              if (control)
                                  control->tiles_done.fetch_add(1, std::memory_order_relaxed);
                          }
                          std::lock_guard lock(total_mutex);  // once per task, not per sample
                          total.add(local, image_width);
                      });
    return total;
}

}  // namespace mist
