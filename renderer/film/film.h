#pragma once
// The image being rendered: per pixel a PixelStats of the radiance estimate and, when asked
// for, of each MIS technique's weighted contribution (the lecture's "weighted contribution"
// images). Films of the same size merge exactly (PixelStats::merge), so passes rendered by
// different threads, jobs or machines combine into one image.
//
// A film covers a window of the image (PixelRect): the whole image for a plain render, one
// rectangle for a render-farm work unit. Pixels are addressed in image coordinates, so a film
// at origin (0, 0) is the image itself and a window's pixel (x, y) is the image's pixel (x, y);
// width() and height() are the window's. A window film merges into the film of a larger
// window (merge_window), the way a job's units are put back together.
#include <cstdint>
#include <vector>

#include "renderer/film/pixel_rect.h"
#include "renderer/film/pixel_stats.h"
#include "renderer/util/check.h"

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
    /// The whole of a width x height image: the window (0, 0, width, height).
    Film(int width, int height, bool technique_aovs);
    /// The pixels of `window` only, every one empty. Throws std::invalid_argument for an empty
    /// window or one with a negative origin.
    Film(PixelRect window, bool technique_aovs);

    PixelRect window() const { return m_window; }
    int x0() const { return m_window.x0; }
    int y0() const { return m_window.y0; }
    int width() const { return m_window.width(); }
    int height() const { return m_window.height(); }
    bool has_technique_aovs() const { return !m_nee.empty(); }

    /// Pixel (x, y) of the image, which must lie in window() (checked in debug builds).
    PixelStats& pixel(int x, int y) { return m_pixels[index(x, y)]; }
    const PixelStats& pixel(int x, int y) const { return m_pixels[index(x, y)]; }
    PixelStats& nee(int x, int y) { return m_nee[index(x, y)]; }
    const PixelStats& nee(int x, int y) const { return m_nee[index(x, y)]; }
    PixelStats& bsdf(int x, int y) { return m_bsdf[index(x, y)]; }
    const PixelStats& bsdf(int x, int y) const { return m_bsdf[index(x, y)]; }

    /// Adds every pixel of `other` (the same window) to this film; technique AOVs only where
    /// both films have them.
    void merge(const Film& other);
    /// Adds every pixel of `part`, whose window must lie inside this film's, to the same pixel
    /// of this film (PixelStats::merge, technique AOVs too); the other pixels are unchanged.
    /// Merging a pixel's sample ranges in the same order gives the same bits whatever order the
    /// windows come in. Throws std::invalid_argument when `part` does not fit or only one of
    /// the films has technique AOVs.
    void merge_window(const Film& part);

    /// Mean over pixels and channels of the variance of the pixel estimate.
    double mean_variance() const;
    /// Mean over pixels of variance / (mean^2 + 1e-2), the relative variance (Rousselle et al.
    /// 2011's relMSE denominator, with the eps of the comparison reports).
    double mean_relative_variance() const;

  private:
    size_t index(int x, int y) const {
        MIST_DCHECK(x >= m_window.x0 && x < m_window.x1 && y >= m_window.y0 && y < m_window.y1);
        return size_t(y - m_window.y0) * size_t(m_window.width()) + size_t(x - m_window.x0);
    }

    PixelRect m_window;
    std::vector<PixelStats> m_pixels;
    std::vector<PixelStats> m_nee;
    std::vector<PixelStats> m_bsdf;
};

}  // namespace mist
