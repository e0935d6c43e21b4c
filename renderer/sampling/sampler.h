#pragma once
// Per-camera-sample random numbers. A Sampler is made for one (pixel, sample index) and hands
// out dimensions in order, so the same seed gives the same image on any number of threads and
// in any tile order. Two generators, picked per job by SamplerKind and branched on per call
// (perfectly predicted; no virtual call, no allocation):
//  - Independent / Centered: PCG32 seeded from (seed, pixel, sample index);
//  - Sobol: padded, shuffled, Owen-scrambled Sobol' (sobol.h; Burley 2020, pbrt-v4's
//    PaddedSobolSampler). Dimensions 0-1 (the pixel offset) and every next_2d() form one
//    Sobol' pair and every next_1d() one van der Corput dimension, each with its own index
//    shuffle and value scramble seeded by a hash of (seed, pixel, dimension). For 2^k samples
//    of a pixel each pair is a (0, k, 2)-net; each sample is uniform for any count.
#include <algorithm>
#include <cmath>

#include "renderer/math/vec.h"
#include "renderer/render_settings.h"
#include "renderer/sampling/rng.h"
#include "renderer/sampling/sobol.h"

namespace mist {

class Sampler {
  public:
    Sampler(SamplerKind kind, uint64_t seed, uint64_t pixel_index, uint32_t sample_index)
        : m_sobol(kind == SamplerKind::Sobol),
          m_reversed_index(reverse_bits(sample_index)),
          m_pixel_hash(m_sobol ? sobol_pixel_hash(seed, pixel_index) : 0),
          m_rng(m_sobol ? Pcg32(Pcg32::Unseeded{})
                        : Pcg32::for_sample(seed, pixel_index, sample_index)) {}
    /// The independent generator (as SamplerKind::Independent).
    Sampler(uint64_t seed, uint64_t pixel_index, uint32_t sample_index)
        : Sampler(SamplerKind::Independent, seed, pixel_index, sample_index) {}

    float next_1d() {
        if (!m_sobol) return m_rng.next_float();
        const SobolSeeds seeds = dimension_seeds(m_dimension, false);
        m_dimension += 1;
        return binary_fraction_to_float(padded_vdc(m_reversed_index, seeds));
    }
    /// next_1d() where `used`; otherwise 0 without computing a value. Either way the dimension
    /// is consumed, so later draws keep the same dimensions in every sample of a pixel (a
    /// Sobol' dimension that means the light pick in one sample must not mean a bounce direction
    /// in another) while the work of a value nobody reads is saved.
    float next_1d_if(bool used) {
        if (used) return next_1d();
        m_dimension += 1;
        return 0.0f;
    }
    Vec2f next_2d() {
        if (!m_sobol) {
            const float a = m_rng.next_float();
            return {a, m_rng.next_float()};
        }
        const SobolSeeds seeds = dimension_seeds(m_dimension, true);
        m_dimension += 2;
        const std::array<uint32_t, 2> p = padded_sobol_2d(m_reversed_index, seeds);
        return {binary_fraction_to_float(p[0]), binary_fraction_to_float(p[1])};
    }

    /// Position inside the pixel: the centre for sample 0 under SamplerKind::Centered (the
    /// course's convention), uniform otherwise. Always consumes two dimensions.
    Vec2f pixel_offset(SamplerKind kind, uint32_t sample_index) {
        const Vec2f u = next_2d();
        return kind == SamplerKind::Centered && sample_index == 0 ? Vec2f{0.5f, 0.5f} : u;
    }

    /// Dimensions handed out so far (Sobol only; 0 for the independent generator).
    uint32_t dimension() const { return m_dimension; }

  private:
    static uint64_t sobol_pixel_hash(uint64_t seed, uint64_t pixel_index) {
        // A different constant from Pcg32::for_sample's, so the two never share a stream.
        return mix64(seed ^ mix64(pixel_index + 0x2545f4914f6cdd1dull));
    }
    /// Independent 32-bit seeds for dimension `d` of this pixel (SplitMix64 of the pixel hash
    /// and d; a second round only for a pair's y).
    SobolSeeds dimension_seeds(uint32_t d, bool pair) const {
        const uint64_t h = mix64(m_pixel_hash + (uint64_t(d) + 1) * 0x9e3779b97f4a7c15ull);
        return {uint32_t(h), uint32_t(h >> 32), pair ? uint32_t(mix64(h)) : 0u};
    }

    bool m_sobol = false;
    uint32_t m_reversed_index = 0;  ///< the sample index, bit-reversed (sobol.h)
    uint64_t m_pixel_hash = 0;
    Pcg32 m_rng;
    uint32_t m_dimension = 0;
};

/// The side of stratified_2d's grid for n samples: the largest square not above n.
inline int strata_side(int n) {
    int side = 1;
    while ((side + 1) * (side + 1) <= n) ++side;
    return side;
}

/// The floats whose exact values lie in cell `cell` of [0, 1) cut in `side` equal cells:
/// (c + u) / side can round across a cell edge (e.g. (1 + 0x1.fffffep-1) / 3 == 2/3 in float,
/// 5/6 rounds below 5/6), so stratified_2d clamps to these.
inline Vec2f stratum_bounds(int cell, int side) {
    float lo = float(cell) / float(side), hi = float(cell + 1) / float(side);
    while (double(lo) * side < double(cell)) lo = std::nextafter(lo, 1.0f);
    while (double(hi) * side >= double(cell + 1)) hi = std::nextafter(hi, 0.0f);
    return {lo, hi};
}

/// Sample `k` of `n` stratified on a sqrt(n) x sqrt(n) grid (jittered in its cell); samples
/// beyond the largest square are left uniform. Unbiased for any n.
inline Vec2f stratified_2d(int k, int n, Vec2f u) {
    const int side = strata_side(n);
    if (k >= side * side) return u;
    const auto jitter = [side](int cell, float v) {
        const Vec2f b = stratum_bounds(cell, side);
        return std::clamp((float(cell) + v) / float(side), b.x, b.y);
    };
    return {jitter(k % side, u.x), jitter(k / side, u.y)};
}

}  // namespace mist
