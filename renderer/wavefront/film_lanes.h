#pragma once
// Finished paths into the tile's films, or counted as invalid samples as mist's tile loop
// counts them.
#include "renderer/wavefront/path_lanes.h"
#include "renderer/wavefront/simd_lanes.h"
#include "renderer/wavefront/wavefront_kernel.h"

namespace mist_wavefront {

/// One valid sample into its pixel.
inline void add_sample(PixelAccumulator& p, const float x[3]) {
    ++p.count;
    for (int c = 0; c < 3; ++c) {
        const double v = double(x[c]);
        p.sum[c] += v;
        p.sum_sq[c] += v * v;
    }
}

/// A sample that is not finite and non-negative, dropped as mist's tile loop drops it
/// (classify_sample): counted by kind, and the first in (sample, pixel) order kept.
inline void count_invalid(const float x[3], uint32_t sample, int pixel, TileResult& out) {
    bool nan = false, inf = false;
    for (int c = 0; c < 3; ++c) {
        nan |= x[c] != x[c];
        inf |= x[c] == kInfinity || x[c] == -kInfinity;
    }
    nan ? ++out.nan : inf ? ++out.inf : ++out.negative;
    if (out.first_invalid_pixel < 0 || sample < out.first_invalid_sample ||
        (sample == out.first_invalid_sample && pixel < out.first_invalid_pixel)) {
        out.first_invalid_pixel = pixel;
        out.first_invalid_sample = sample;
    }
}

/// The `ends` lanes' samples into the films (or counted as invalid: then into none of them,
/// as mist's tile loop does); the lanes are emptied.
inline void finish_samples(const TileFilms& films, Lanes& s, vi ends, TileResult& out) {
    const vf r = ldf(s.l_r), g = ldf(s.l_g), b = ldf(s.l_b);
    // Finite and non-negative in every channel (NaN fails x >= 0).
    const vi ok = finite(r) & finite(g) & finite(b) & (r >= 0) & (g >= 0) & (b >= 0);
    const unsigned end_bits = unsigned(_mm256_movemask_ps(__m256(ends)));
    const unsigned ok_bits = unsigned(_mm256_movemask_ps(__m256(ok)));
    out.samples += uint64_t(__builtin_popcount(end_bits));
    for (unsigned m = end_bits; m != 0; m &= m - 1) {
        const int k = __builtin_ctz(m);
        const float x[3] = {s.l_r[k], s.l_g[k], s.l_b[k]};
        if (ok_bits & (1u << k)) {
            add_sample(films.radiance[s.slot[k]], x);
            if (films.nee) {
                const float nee[3] = {s.nee_r[k], s.nee_g[k], s.nee_b[k]};
                const float bsdf[3] = {s.bsdf_r[k], s.bsdf_g[k], s.bsdf_b[k]};
                add_sample(films.nee[s.slot[k]], nee);
                add_sample(films.bsdf[s.slot[k]], bsdf);
            }
        } else {
            count_invalid(x, s.sample[k], s.pixel[k], out);
        }
        s.pixel[k] = -1;
    }
}

}  // namespace mist_wavefront
