#pragma once
// Per-camera-sample random numbers. A Sampler is made for one (pixel, sample index) and hands
// out dimensions in order, so the same seed gives the same image on any number of threads.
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
    const float inv = 1.0f / float(side);
    // Jittered cell coordinates may round up to 1.0 in float; keep them inside [0, 1).
    const float x = (float(k % side) + u.x) * inv, y = (float(k / side) + u.y) * inv;
    return {x < 1.0f ? x : 0x1.fffffep-1f, y < 1.0f ? y : 0x1.fffffep-1f};
}

}  // namespace mist
