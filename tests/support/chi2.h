#pragma once
/**
 * Chi-square goodness-of-fit test of a direction sampler against its solid-angle pdf
 * (STYLE.md section 5; after pbrt-v4 `bsdfs_test.cpp` and Mitsuba 3 `chi2.py`).
 *
 *  1. The sphere is cut into a (theta, phi) grid around +z: theta_res rows (odd, so that the
 *     horizon z = 0 runs through the middle of a row and no cell edge lies on it) and
 *     phi_res = 2 theta_res columns.
 *  2. The pdf is integrated over every cell in (z = cos theta, phi), where d(omega) = dz dphi:
 *     4 x 4 Gauss-Legendre rules, refined adaptively (quadtree, up to `max_depth` levels) until
 *     the estimated error of a cell is below `integration_tolerance` standard deviations of its
 *     count. A cell that straddles the horizon is integrated as two halves. A rectangle whose
 *     nodes (and points just inside its corners) see both 0 and a large value holds a jump,
 *     such as a light's silhouette, that can fool the error estimate, so it is refined until the
 *     jump cannot matter. Empty cells next to non-empty ones are refined to `neighbour_depth`
 *     before they are believed to be empty. Expected count = N * integral.
 *     Accuracy, checked against references (a refinement with tolerance / 20, 3 more levels and
 *     every cell split 16 ways; for lights a 16384^2 grid of points on the light; for the GGX
 *     half-vector distribution its closed-form cdf), the integration error adds < 0.001 to the
 *     statistic for the warps and materials of the tests (also Phong s = 1000, GGX alpha = 0.01)
 *     and < 0.3 for their quad lights (the reference's own accuracy), against the statistic's
 *     spread sqrt(2 dof) >= 9.
 *  3. N samples (fixed seed, mist::Pcg32) are histogrammed on the same grid. A sample that lands
 *     in a cell whose integral is 0 is checked against pdf(wi): if pdf(wi) == 0 too the sampler
 *     produced a direction its pdf says is impossible, and the test fails at once. Failed samples
 *     (nullopt) form one more category whose expected count is N (1 - integral over the sphere).
 *  4. Categories expecting fewer than `min_expected` samples are pooled (pbrt's rule: keep
 *     pooling, smallest first, until the pool expects at least `min_expected`), the statistic
 *     sum (O - E)^2 / E has (categories - 1) degrees of freedom, and the null hypothesis
 *     "samples follow the pdf" is rejected when the p-value is below the Šidák-corrected level
 *     1 - (1 - significance)^(1 / num_tests).
 *
 * On failure the observed and expected tables are written to mist::test::output_dir() and a
 * compact summary (per-row sums, worst cells) is put in `Chi2Result::message`. With the
 * environment variable MIST_CHI2_VERBOSE set, every test prints its one-line summary.
 */
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "renderer/math/vec.h"

namespace mist::test {

/// Returns a unit direction, or nullopt for a failed sample (which a BSDF reports as pdf == 0).
using DirectionSampler = std::function<std::optional<Vec3f>(Vec2f u, float u_lobe)>;
/// Solid-angle density of the directions DirectionSampler returns.
using DirectionPdf = std::function<float(Vec3f wi)>;

struct Chi2Options {
    std::string name = "chi2";  ///< for messages and the names of the table files
    int theta_res = 51;         ///< rows in theta over [0, pi]; odd
    int phi_res = 0;            ///< columns in phi over [0, 2 pi); 0 means 2 * theta_res
    int64_t sample_count = 1'000'000;
    uint64_t seed = 0x6d697374;  ///< Pcg32 state seed; the stream is derived from `name`
    double min_expected = 5;
    double significance = 0.01;  ///< before the Šidák correction
    int num_tests = 1;           ///< tests in the suite, for the Šidák correction

    // Integration of the pdf over the cells.
    /// Allowed quadrature error per cell, in standard deviations of the cell's count
    /// (sqrt(max(1, expected))): 0.02 keeps the error's share of the statistic near 0.0004
    /// per cell at most, negligible against the statistic's own spread sqrt(2 dof).
    double integration_tolerance = 0.02;
    int max_depth = 7;        ///< quadtree levels below a cell (each halves both sides)
    int min_depth = 0;        ///< levels always taken (for checking the integration itself)
    int neighbour_depth = 3;  ///< forced levels for empty cells beside non-empty ones
    /// Write both tables to output_dir() on failure (off for tests that expect a rejection).
    bool write_tables = true;
    /// Upper limit on the integral of the pdf over the sphere; a pdf that claims more than 1
    /// cannot be a density of the samples.
    double max_integral = 1.0 + 1e-3;
};

struct Chi2Result {
    bool passed = false;
    std::string message;  ///< summary; on failure also the reason and compact tables

    double statistic = 0;
    int dof = 0;
    double p_value = 0;
    double threshold = 0;  ///< the Šidák-corrected significance level p is compared with

    double pdf_integral = 0;  ///< integral of the pdf over the sphere
    int64_t valid_samples = 0;
    int64_t failed_samples = 0;      ///< sampler returned nullopt
    int64_t impossible_samples = 0;  ///< in a cell of integral 0 with pdf(wi) == 0: a failure
    int64_t unresolved_samples = 0;  ///< in a cell of integral 0 but pdf(wi) > 0 (pooled)
    int64_t pdf_evaluations = 0;     ///< cost of the integration
    int pooled_categories = 0;
    double pooled_observed = 0, pooled_expected = 0;
    double min_expected = 5;

    int theta_res = 0, phi_res = 0;
    std::vector<double> observed;  ///< theta_res x phi_res, row-major (row = theta)
    std::vector<double> expected;
    std::string tables_path;  ///< file with both tables, written on failure
};

/// Runs the whole test. Never throws for a bad sampler; the result says what went wrong.
Chi2Result chi2_sphere_test(const DirectionSampler& sample, const DirectionPdf& pdf,
                            const Chi2Options& options = {});

/// Integral of `pdf` over every grid cell (row-major), with the options' grid and accuracy
/// (the accuracy is relative to options.sample_count samples). `evaluations`, if given, receives
/// the number of pdf calls.
std::vector<double> integrate_pdf_cells(const DirectionPdf& pdf, const Chi2Options& options,
                                        int64_t* evaluations = nullptr);

/// Integral of `pdf` over the whole sphere (the sum of integrate_pdf_cells).
double integrate_pdf_sphere(const DirectionPdf& pdf, const Chi2Options& options = {});

/// Pearson's statistic over categories after pooling (see the header comment), with its
/// degrees of freedom and upper-tail p-value. Categories with expected == 0 and observed == 0
/// are skipped; ones with expected == 0 but observed > 0 go to the pool.
struct Chi2Statistic {
    double statistic = 0;
    int dof = 0;
    double p_value = 1;
    int pooled = 0;  ///< categories that went into the pool
    double pooled_observed = 0, pooled_expected = 0;
};
Chi2Statistic chi2_statistic(const std::vector<double>& observed,
                             const std::vector<double>& expected, double min_expected = 5);

/// Regularised upper incomplete gamma function Q(a, x) = Gamma(a, x) / Gamma(a), a > 0, x >= 0
/// (series for x < a + 1, Lentz continued fraction otherwise; Numerical Recipes 6.2).
double regularized_gamma_q(double a, double x);

/// P(X >= statistic) for X ~ chi-square with `dof` degrees of freedom.
double chi2_survival(double statistic, double dof);

/// Per-test level that keeps the family-wise rejection rate at `alpha` over `num_tests`
/// independent tests: 1 - (1 - alpha)^(1 / num_tests).
double sidak_significance(double alpha, int num_tests);

}  // namespace mist::test
