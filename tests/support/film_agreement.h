#pragma once
// The checks the wavefront kernel's image tests share: two films of one scene agree by a Z-test
// per 4 x 4 block (alpha 0.01 Šidák-corrected, at >= 99.75 % of blocks) and of the whole image,
// and the median pixel variance (for tests that a technique reduces noise).
#include <string>

#include "renderer/film/film.h"
#include "tests/support/image_compare.h"

namespace mist::test {

/// Expects `image` to agree with `reference` (same scene, independent samples) in `layer`:
/// >= 99.75 % of 4 x 4 blocks and the whole image pass the Z-test. Prints both summaries after
/// `what`.
void expect_films_agree(const Film& image, const Film& reference, const std::string& what,
                        FilmLayer layer = FilmLayer::Radiance);

/// Median over pixels of the variance of the pixel mean (channels summed): the pixels that see
/// a light's edge, whose variance is the pixel jitter's, do not decide it.
double median_variance_of_mean(const Film& film);

}  // namespace mist::test
