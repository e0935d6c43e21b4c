// Error metrics of an estimate against a reference and the per-pixel consistency Z-test.
#include <algorithm>
#include <cmath>

#include "api/comparison.h"
#include "renderer/util/check.h"

namespace mist {

ErrorMetrics error_metrics(const Film& film, const Film* reference) {
    ErrorMetrics m;
    m.mean_variance = film.mean_variance();
    const size_t n = size_t(film.width()) * size_t(film.height()) * 3;
    if (n == 0) return m;
    if (!reference) {
        // E[(x - mu)^2] = var(x) for an unbiased estimate: the film's variance of the mean
        // estimates the MSE, and var / (x^2 + eps) the relMSE (x standing in for mu).
        m.mse = m.mean_variance;
        m.relmse = film.mean_relative_variance();
        return m;
    }
    MIST_CHECK(reference->width() == film.width() && reference->height() == film.height());
    double se = 0, rel = 0, smape = 0;
    for (int y = 0; y < film.height(); ++y) {
        for (int x = 0; x < film.width(); ++x) {
            const Rgb a = film.pixel(x, y).mean, r = reference->pixel(x, y).mean;
            for (int c = 0; c < 3; ++c) {
                const double d = double(a[c]) - double(r[c]);
                se += d * d;
                rel += d * d / (double(r[c]) * r[c] + kRelMseEps);
                const double denom = (std::abs(double(a[c])) + std::abs(double(r[c]))) / 2;
                if (denom > 0) smape += std::abs(d) / denom;  // 0/0 (both black) counts as 0
            }
        }
    }
    m.mse = se / double(n);
    m.relmse = rel / double(n);
    m.smape = smape / double(n);
    return m;
}

double pixel_relmse(const Film& film, const Film* reference, int x, int y) {
    const PixelStats& p = film.pixel(x, y);
    double sum = 0;
    for (int c = 0; c < 3; ++c) {
        if (reference) {
            const double r = reference->pixel(x, y).mean[c];
            const double d = double(p.mean[c]) - r;
            sum += d * d / (r * r + kRelMseEps);
        } else {
            const double v = p.variance_of_mean()[c];
            sum += v / (double(p.mean[c]) * p.mean[c] + kRelMseEps);
        }
    }
    return sum / 3;
}

double normal_critical_value(double alpha) {
    // Bisection on the two-sided tail 2 (1 - Phi(z)) = erfc(z / sqrt 2), decreasing in z.
    double lo = 0, hi = 40;
    for (int i = 0; i < 200; ++i) {
        const double mid = (lo + hi) / 2;
        (std::erfc(mid / std::sqrt(2.0)) > alpha ? lo : hi) = mid;
    }
    return (lo + hi) / 2;
}

// Rules for zero variance (a pixel whose samples were all equal, e.g. all black):
//  - zero on both sides: the pixel passes iff the means agree (to float rounding, 1e-6 relative);
//  - zero for the estimate only, but not for the reference: the estimate gives no usable
//    variance (with few samples a rare light path was simply not found, and the sample variance
//    of a rare event is an underestimate), so the pixel is counted as untested rather than as
//    a failure; the report gives the count, so a strategy that never finds the light shows up;
//  - otherwise Z is tested channel by channel, a channel with zero combined variance needing
//    equal means as above.
// A pixel passes when every channel does, each at Šidák's level 1 - (1 - alpha)^(1/3), so an
// unbiased estimate passes a pixel with probability 1 - alpha (channels independent; correlated
// channels only make the test conservative). The pass count of N pixels is then binomial(N,
// 1 - alpha), and a share below (1 - alpha) - kBiasSigmas * sqrt(alpha (1 - alpha) / N) is far
// outside it: the strategy is flagged biased. (The normal approximation of Z needs enough
// samples per pixel; with few, heavy-tailed pixel estimates fail more often than alpha.)
Consistency consistency_check(const Film& film, const Film& reference) {
    MIST_CHECK(reference.width() == film.width() && reference.height() == film.height());
    const double alpha_channel = 1 - std::pow(1 - kConsistencyAlpha, 1.0 / 3.0);
    const double z_crit = normal_critical_value(alpha_channel);
    auto equal = [](double a, double b) {
        return std::abs(a - b) <= 1e-6 * std::max(std::abs(a), std::abs(b));
    };
    Consistency out;
    for (int y = 0; y < film.height(); ++y) {
        for (int x = 0; x < film.width(); ++x) {
            const PixelStats& p = film.pixel(x, y);
            const PixelStats& q = reference.pixel(x, y);
            const Rgb vp = p.variance_of_mean(), vq = q.variance_of_mean();
            bool zero_p = true, zero_q = true;
            for (int c = 0; c < 3; ++c)
                zero_p = zero_p && vp[c] == 0, zero_q = zero_q && vq[c] == 0;
            if (zero_p && !zero_q) {
                ++out.untested;
                continue;
            }
            bool pass = true;
            for (int c = 0; c < 3 && pass; ++c) {
                const double v = double(vp[c]) + double(vq[c]);
                const double d = double(p.mean[c]) - double(q.mean[c]);
                pass = v > 0 ? std::abs(d) / std::sqrt(v) <= z_crit : equal(p.mean[c], q.mean[c]);
            }
            ++out.tested;
            if (pass) ++out.passed;
        }
    }
    const double p0 = 1 - kConsistencyAlpha;
    out.threshold =
        out.tested ? p0 - kBiasSigmas * std::sqrt(p0 * (1 - p0) / double(out.tested)) : 0;
    return out;
}

}  // namespace mist
