#pragma once
// Running mean and variance of one pixel's samples (Welford 1962), mergeable across passes,
// threads or machines with Chan, Golub & LeVeque's pairwise update ("Updating Formulae and a
// Pairwise Algorithm for Computing Sample Variances", 1979): merging the statistics of two
// disjoint sample sets gives the statistics of their union.
#include <cstdint>

#include "renderer/math/rgb.h"

namespace mist {

struct PixelStats {
    uint32_t count = 0;
    Rgb mean;
    Rgb m2;  ///< sum of squared deviations from the mean

    void add(Rgb x) {
        ++count;
        const Rgb delta = x - mean;
        mean += delta / float(count);
        m2 += delta * (x - mean);
    }

    void merge(const PixelStats& o) {
        if (o.count == 0) return;
        if (count == 0) {
            *this = o;
            return;
        }
        const double n = double(count) + double(o.count);
        const double wb = double(o.count) / n;
        const double wab = double(count) * double(o.count) / n;
        for (int c = 0; c < 3; ++c) {
            const double delta = double(o.mean[c]) - double(mean[c]);
            mean[c] = float(double(mean[c]) + delta * wb);
            m2[c] = float(double(m2[c]) + double(o.m2[c]) + delta * delta * wab);
        }
        count += o.count;
    }

    /// Unbiased sample variance of one sample (0 with fewer than two samples).
    Rgb sample_variance() const { return count > 1 ? m2 / float(count - 1) : Rgb{}; }
    /// Variance of the pixel estimate (the mean): sample variance / n.
    Rgb variance_of_mean() const {
        return count > 1 ? m2 / (float(count) * float(count - 1)) : Rgb{};
    }
};
static_assert(sizeof(PixelStats) == 28);

}  // namespace mist
