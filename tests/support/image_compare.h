#pragma once
// Statistics for image tests (Mitsuba's test_renders.py, STYLE.md section 5): an image is a grid
// of estimates, each a mean with the variance of that mean, per channel. Two such images (two
// films, or a film and a reference with a known per-pixel standard error) are compared with a
// two-sided Z-test per element and channel,
//     Z = (m1 - m2) / sqrt(var1 + var2),
// at a family-wise level alpha, Šidák-corrected over every element and channel tested:
//     alpha_1 = 1 - (1 - alpha)^(1 / N),   |Z| <= z_crit  with  2 (1 - Phi(z_crit)) = alpha_1.
// Block averages (mean of the block's pixel means, variance = sum of variances / n^2 since
// pixels are estimated independently) trade resolution for noise. A summary gives the fraction
// of passing elements and the worst ones; on failure the images go to mist::test::output_dir().
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "renderer/film/film.h"

namespace mist::test {

/// Means and variances of the means, 3 channels per element, row 0 at the top. `count` is the
/// number of pixels averaged into an element (0 = masked out, never tested).
struct EstimateImage {
    int width = 0, height = 0;
    std::vector<double> mean, var;
    std::vector<uint32_t> count;

    EstimateImage() = default;
    EstimateImage(int w, int h);

    size_t index(int x, int y) const { return size_t(y) * size_t(width) + size_t(x); }
    double& m(int x, int y, int c) { return mean[index(x, y) * 3 + size_t(c)]; }
    double m(int x, int y, int c) const { return mean[index(x, y) * 3 + size_t(c)]; }
    double& v(int x, int y, int c) { return var[index(x, y) * 3 + size_t(c)]; }
    double v(int x, int y, int c) const { return var[index(x, y) * 3 + size_t(c)]; }
};

/// Which of a film's images: the radiance, or a technique AOV (light samples, bounces).
enum class FilmLayer { Radiance, Nee, Bsdf };

/// Per pixel: the film's mean and variance of the mean (sample variance / n), of `layer`.
EstimateImage estimate_from_film(const Film& film, FilmLayer layer = FilmLayer::Radiance);

/// Per pixel: `values` (3 per pixel) with one known standard error `std_error` everywhere.
EstimateImage estimate_from_values(int width, int height, const std::vector<double>& values,
                                   double std_error);

/// Averages `block` x `block` pixels (edge blocks are smaller). Pixels with count 0, or with
/// `mask` (one byte per pixel, if given) 0, are left out; a block with none left has count 0.
EstimateImage block_average(const EstimateImage& img, int block,
                            const std::vector<uint8_t>* mask = nullptr);

/// Mean and variance of independent realisations of an image, per element and channel
/// (Welford). `estimate()` gives the mean of the realisations with the variance of that mean;
/// `single_draw()` gives the same mean with the variance of ONE realisation (what a reference
/// that is a single draw of the same estimator has).
class RealisationStats {
  public:
    RealisationStats(int width, int height);
    void add(const std::vector<double>& values);  ///< 3 per pixel
    int realisations() const { return int(m_n); }
    EstimateImage estimate() const;
    EstimateImage single_draw() const;

  private:
    int m_width, m_height;
    uint64_t m_n = 0;
    std::vector<double> m_mean, m_m2;
};

/// Two-sided normal critical value for a per-test level `alpha_1`: 2 (1 - Phi(z)) = alpha_1.
double z_critical(double alpha_1);
/// Šidák's per-test level for a family of `tests` tests at family-wise level `alpha`.
double sidak_alpha(double alpha, double tests);

struct ZTestOptions {
    double alpha = 0.01;
    /// Multiplies the number of tests in the Šidák correction, for a test that is one of a
    /// family (several combinations compared at once).
    double family_size = 1;
    /// Added to var1 + var2 (0 by default: zero variance then demands equal means, up to
    /// relative 1e-6 for float rounding).
    double variance_floor = 0;
    /// Worst elements kept in the summary.
    int worst_count = 8;
};

struct ZElement {
    int x = 0, y = 0;
    double max_abs_z = 0;
    double a[3] = {}, b[3] = {}, sd[3] = {};
};

struct ZTestResult {
    /// Elements tested (all channels of an element are one element), not counting the trivial
    /// ones: zero variance and equal means in every channel (e.g. black background), which
    /// would pass whatever the renderer did elsewhere and so inflate the pass fraction.
    size_t tested = 0;
    size_t trivial = 0;
    size_t passed = 0;
    size_t channel_tests = 0;
    double z_crit = 0;
    double max_abs_z = 0;
    /// Over the channel tests with nonzero variance: mean of Z (a bias indicator) and of Z^2
    /// (about 1 when the variances are right and the means agree).
    double mean_z = 0, mean_z2 = 0;
    std::vector<ZElement> worst;
    int width = 0, height = 0;
    std::vector<double> z;  ///< signed Z, 3 per element (0 where not tested)

    double pass_fraction() const { return tested ? double(passed) / double(tested) : 1.0; }
    std::string summary() const;
};

/// Z-test of every element with count > 0 in both images (same size).
ZTestResult z_test(const EstimateImage& a, const EstimateImage& b,
                   const ZTestOptions& options = {});

/// A film holding `img` (means, variances of the means) for write_image.
Film film_from_estimate(const EstimateImage& img);

/// Writes <name>_img.exr, <name>_ref.exr, <name>_var.exr (var_img + var_ref in RGB) and
/// <name>_error.exr (|Z| in RGB) into output_dir(); returns the folder.
std::filesystem::path write_comparison(const std::string& name, const EstimateImage& img,
                                       const EstimateImage& ref, const ZTestResult& result);

}  // namespace mist::test
