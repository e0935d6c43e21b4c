#include "renderer/adaptive.h"

#include <algorithm>

namespace mist {

size_t update_active_pixels(const Film& film, float target_error, std::vector<uint8_t>& active) {
    const int w = film.width(), h = film.height();
    active.assign(size_t(w) * size_t(h), 1);
    if (!(target_error > 0)) return active.size();
    std::vector<float> error(active.size(), 0.0f);
    // x and y count from the window's origin, as `active` does.
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            const PixelStats& p = film.pixel(film.x0() + x, film.y0() + y);
            float e = 1e30f;  // too few samples: "infinitely" uncertain
            if (p.count >= kAdaptiveMinSpp) {
                const Rgb v = p.variance_of_mean();
                double rel = 0;
                for (int c = 0; c < 3; ++c)
                    rel += double(v[c]) / (double(p.mean[c]) * p.mean[c] + kAdaptiveEps);
                e = float(rel / 3);
            }
            error[size_t(y) * w + x] = e;
        }
    }
    const double target_rel = double(target_error) * double(target_error);
    size_t count = 0;
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
            float worst = 0;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int nx = std::clamp(x + dx, 0, w - 1), ny = std::clamp(y + dy, 0, h - 1);
                    worst = std::max(worst, error[size_t(ny) * w + nx]);
                }
            const bool needs = worst > target_rel;
            active[size_t(y) * w + x] = needs;
            count += needs;
        }
    }
    return count;
}

}  // namespace mist
