#pragma once
// The image being rendered: per pixel a PixelStats of the radiance estimate and, when asked
// for, of each MIS technique's weighted contribution (the lecture's "weighted contribution"
// images). Films of the same size merge exactly (PixelStats::merge), so passes rendered by
// different threads, jobs or machines combine into one image.
#include <cstdint>
#include <vector>

#include "renderer/film/pixel_stats.h"

namespace mist {

/// Counts of samples that were dropped because they were not a finite non-negative radiance.
struct InvalidSampleCounts {
    uint64_t nan = 0;
    uint64_t inf = 0;
    uint64_t negative = 0;

    uint64_t total() const { return nan + inf + negative; }
    void operator+=(const InvalidSampleCounts& o) {
        nan += o.nan, inf += o.inf, negative += o.negative;
    }
};

class Film {
  public:
    Film() = default;
    Film(int width, int height, bool technique_aovs);

    int width() const { return m_width; }
    int height() const { return m_height; }
    bool has_technique_aovs() const { return !m_nee.empty(); }

    PixelStats& pixel(int x, int y) { return m_pixels[index(x, y)]; }
    const PixelStats& pixel(int x, int y) const { return m_pixels[index(x, y)]; }
    PixelStats& nee(int x, int y) { return m_nee[index(x, y)]; }
    const PixelStats& nee(int x, int y) const { return m_nee[index(x, y)]; }
    PixelStats& bsdf(int x, int y) { return m_bsdf[index(x, y)]; }
    const PixelStats& bsdf(int x, int y) const { return m_bsdf[index(x, y)]; }

    /// Adds every pixel of `other` (same size) to this film.
    void merge(const Film& other);

    /// Mean over pixels and channels of the variance of the pixel estimate.
    double mean_variance() const;
    /// Mean over pixels of variance / (mean^2 + 1e-2), the relative variance (Rousselle et al.
    /// 2011's relMSE denominator, with the eps of the comparison reports).
    double mean_relative_variance() const;

  private:
    size_t index(int x, int y) const { return size_t(y) * size_t(m_width) + size_t(x); }

    int m_width = 0, m_height = 0;
    std::vector<PixelStats> m_pixels;
    std::vector<PixelStats> m_nee;
    std::vector<PixelStats> m_bsdf;
};

}  // namespace mist
