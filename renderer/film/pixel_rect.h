#pragma once
// A rectangle of image pixels, half-open: [x0, x1) x [y0, y1) in image coordinates (x to the
// right, y down, as Film and the camera index them). A render-farm work unit is one of these
// (aligned to kTileSize) times a range of sample indices.
#include <cstddef>

namespace mist {

struct PixelRect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;

    int width() const { return x1 - x0; }
    int height() const { return y1 - y0; }
    bool empty() const { return x1 <= x0 || y1 <= y0; }
    size_t pixel_count() const { return empty() ? 0 : size_t(width()) * size_t(height()); }
    /// Whether every pixel of `o` is one of this rectangle's (an empty `o` lies anywhere).
    bool contains(const PixelRect& o) const {
        return o.empty() || (o.x0 >= x0 && o.y0 >= y0 && o.x1 <= x1 && o.y1 <= y1);
    }
    bool operator==(const PixelRect&) const = default;
};

}  // namespace mist
