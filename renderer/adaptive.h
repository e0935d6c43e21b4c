#pragma once
// Adaptive sampling: which pixels still need samples. A pixel's error is estimated from its own
// samples as relMSE = var(mean) / (mean^2 + eps) averaged over channels, the same formula (and
// eps = 1e-2) as the comparison's relMSE; it stops once sqrt(relMSE) <= target_error. Decided
// between passes, from the film alone, so the image stays deterministic per seed whatever the
// thread count, and a resumed checkpoint makes the same decisions.
//
// The stopping rule looks at the estimate it stops, so it is not exactly unbiased: a pixel whose
// first samples happened to agree stops early. Two things keep that small: no pixel stops before
// kAdaptiveMinSpp samples (the variance of fewer is too unreliable), and the decision uses the
// 3x3 neighbourhood's largest error, so a pixel does not stop while its neighbours, which see
// nearly the same paths, are still uncertain (a pixel that alone missed a rare path is rarely
// alone). Measured on the course's Cornell box (48 px, MIS, max 4096 spp, against a uniform
// 1024-spp reference): with each pixel's own error deciding, target 0.1-0.3 came out biased
// dark (whole-image |Z| 13-15); with the 3x3 rule, consistent at target 0.2 and 0.3 (|Z| 0.7,
// 1.1) with 2823 and 1677 spp on average instead of 4096 (tests/compare/adaptive_image_test.cpp).
#include <cstdint>
#include <vector>

#include "renderer/film/film.h"

namespace mist {

inline constexpr uint32_t kAdaptiveMinSpp = 16;
inline constexpr double kAdaptiveEps = 1e-2;

/// Sets active[(y - y0) * width + (x - x0)] (the film's window, row-major from its origin) to
/// 1 for pixels that need more samples and 0 for the others; returns the number of active
/// pixels. Every pixel is active below kAdaptiveMinSpp samples. The 3x3 neighbourhood is
/// clamped to the film's window: a window's decisions see only its own pixels, so a pixel at a
/// window's edge may stop at another pass than it would in a render of the whole image (the
/// decisions stay deterministic per window).
size_t update_active_pixels(const Film& film, float target_error, std::vector<uint8_t>& active);

}  // namespace mist
