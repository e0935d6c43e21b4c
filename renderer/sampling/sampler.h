#pragma once
// Per-camera-sample random numbers. A Sampler is made for one (pixel, sample index) and hands
// out dimensions in order, so the same seed gives the same image on any number of threads.
#include <algorithm>
#include <cmath>

#include "renderer/math/vec.h"
#include "renderer/render_settings.h"
#include "renderer/sampling/rng.h"

namespace mist {

class Sampler {
  public:
    Sampler(uint64_t seed, uint64_t pixel_index, uint32_t sample_index)
        : m_rng(Pcg32::for_sample(seed, pixel_index, sample_index)) {}

    float next_1d() { return m_rng.next_float(); }
    Vec2f next_2d() {
        const float a = m_rng.next_float();
        return {a, m_rng.next_float()};
    }

    /// Position inside the pixel: the centre for sample 0 under SamplerKind::Centered (the
    /// course's convention), uniform otherwise. Always consumes two dimensions.
    Vec2f pixel_offset(SamplerKind kind, uint32_t sample_index) {
        const Vec2f u = next_2d();
        return kind == SamplerKind::Centered && sample_index == 0 ? Vec2f{0.5f, 0.5f} : u;
    }

  private:
    Pcg32 m_rng;
};

/// Sample `k` of `n` stratified on a sqrt(n) x sqrt(n) grid (jittered in its cell); samples
/// beyond the largest square are left uniform. Unbiased for any n.
inline Vec2f stratified_2d(int k, int n, Vec2f u) {
    int side = 1;
    while ((side + 1) * (side + 1) <= n) ++side;
    if (k >= side * side) return u;
    // (c + u) / side can round across a cell edge (e.g. (1 + 0x1.fffffep-1) / 3 == 2/3 in
    // float, 5/6 rounds below 5/6): clamp to the floats whose exact values lie in the cell.
    const auto jitter = [side](int cell, float v) {
        float lo = float(cell) / float(side), hi = float(cell + 1) / float(side);
        while (double(lo) * side < double(cell)) lo = std::nextafter(lo, 1.0f);
        while (double(hi) * side >= double(cell + 1)) hi = std::nextafter(hi, 0.0f);
        return std::clamp((float(cell) + v) / float(side), lo, hi);
    };
    return {jitter(k % side, u.x), jitter(k / side, u.y)};
}

}  // namespace mist
