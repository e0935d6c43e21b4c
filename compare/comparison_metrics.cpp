// Error metrics of an estimate against a reference and the per-pixel consistency Z-test.
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "compare/comparison.h"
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

// Per-pixel test. Rules for zero variance (a pixel whose samples were all equal, e.g. black):
//  - zero on both sides: the pixel passes iff the means agree (to float rounding, 1e-6 relative);
//  - zero for the estimate only, but not for the reference: the estimate gives no usable
//    variance (with few samples a rare light path was simply not found, and the sample variance
//    of a rare event is an underestimate), so the pixel is counted as untested rather than as
//    a failure; the report gives the count, so a strategy that never finds the light shows up;
//  - otherwise Z is tested channel by channel, a channel with zero combined variance needing
//    equal means as above.
// A pixel passes when every channel does, each at Šidák's level 1 - (1 - alpha)^(1/3), so with
// normal pixel means an unbiased estimate passes with probability 1 - alpha. At low spp pixel
// means are not normal: a pixel whose few samples missed a rare bright path is both too dark and
// too sure of itself (small sample variance), and one that caught it lies many "sigmas" above.
// Such pixels fail far more often than alpha (56-99 % passed at 64 spp in the Cornell and Veach
// scenes, MIS against an MIS reference included), so the share is reported but is not the flag.
//
// The flag. Sums over many pixels are close to normal long before single pixels are (the
// central limit theorem over pixels x samples), and pixels are independent (each has its own
// random stream), so the variance of a sum is the sum of the pixel variances of the mean.
//  - Whole image: Z_c = sum(x - r) / sqrt(sum(var_x + var_r)) per channel c; catches a global
//    bias (wrong light power, missing bounces) with the power of every sample.
//  - Blocks of kConsistencyBlock^2 pixels, the same Z per block and channel; catches a local
//    bias (a light one strategy cannot reach). Family-wise Šidák over blocks x channels.
// The two families share kBiasAlpha (half each), so an unbiased strategy is flagged with
// probability about kBiasAlpha once the sums are normal. They are not while a sum rests on a
// few rare samples (uniform sampling at 64 spp finds the light from a Cornell ceiling in a
// handful of the 4096 paths of a block: its block sum is mostly zeros, and its sample variance
// says nothing of the paths it missed). Kish's effective sample size of a sum,
// ESS = (sum w)^2 / sum w^2 (the number of hits for a rare event of fixed weight), measures
// that; a sum is tested only when both sides have ESS >= kMinEffectiveSamples, and is
// otherwise counted as inconclusive (a channel that is zero on both sides is tested: it passes
// iff both are exactly zero). A strategy that never finds a light the reference sees is
// therefore inconclusive, not flagged: from its samples alone, "rare" and "never" look alike.
// Even with hundreds of effective samples a right-skewed sum is more often too low with too
// small a sample variance than a normal one would be (MIS at 16 spp against an MIS reference:
// block Z of -5 at ESS 400, with its own variance a third of the true one). The estimate's
// variance of the mean is therefore taken as the larger of its own and the reference's
// per-sample variance divided by the estimate's sample count: exact for a strategy that
// samples like the reference, a lower bound for a worse one, and only conservative (less
// power, never more false alarms) for a strategy better than the reference's.
namespace {

struct SideSums {
    double sum = 0, sum_sq = 0, var = 0;  ///< of the samples' values; var of the mean
    double var_floor = 0;  ///< estimate only: the reference's variance at the estimate's spp
    double ess() const { return sum_sq > 0 ? sum * sum / sum_sq : 0; }
};

struct ChannelSums {
    SideSums est[3], ref[3];
    double magnitude[3] = {0, 0, 0};  ///< sum of |means| of both sides: the rounding scale
    void add(const PixelStats& p, const PixelStats& q) {
        add_side(est, p);
        add_side(ref, q);
        for (int c = 0; c < 3; ++c)
            magnitude[c] += std::abs(double(p.mean[c])) + std::abs(double(q.mean[c]));
        if (p.count > 0) {
            const Rgb vq = q.variance_of_mean();
            for (int c = 0; c < 3; ++c)
                est[c].var_floor += double(vq[c]) * double(q.count) / double(p.count);
        }
    }
    static void add_side(SideSums* side, const PixelStats& p) {
        const Rgb v = p.variance_of_mean();
        const double n = p.count;
        for (int c = 0; c < 3; ++c) {
            // The mean over the pixel's n samples stands for their sum / n; the sum of their
            // squares is M2 + n mean^2.
            side[c].sum += double(p.mean[c]) * n;
            side[c].sum_sq += double(p.m2[c]) + n * double(p.mean[c]) * double(p.mean[c]);
            side[c].var += double(v[c]);
        }
    }
    void add(const ChannelSums& o) {
        for (int c = 0; c < 3; ++c) {
            for (auto [mine, theirs] : {std::pair{est, o.est}, std::pair{ref, o.ref}}) {
                mine[c].sum += theirs[c].sum;
                mine[c].sum_sq += theirs[c].sum_sq;
                mine[c].var += theirs[c].var;
                mine[c].var_floor += theirs[c].var_floor;
            }
            magnitude[c] += o.magnitude[c];
        }
    }
};

struct TestOutcome {
    bool tested = false;
    double z = 0;  ///< largest |Z| over the tested channels
};

/// The Z-test of one sum (block or image): `mean_diff` is sum(x - r) over its pixels' means.
TestOutcome test_sum(const ChannelSums& s, const double* mean_diff) {
    TestOutcome out;
    out.tested = true;
    for (int c = 0; c < 3; ++c) {
        const SideSums &e = s.est[c], &r = s.ref[c];
        if (e.sum_sq == 0 && r.sum_sq == 0) continue;  // zero on both sides: equal
        if (e.ess() < kMinEffectiveSamples || r.ess() < kMinEffectiveSamples) {
            out.tested = false;
            return out;
        }
        const double v = std::max(e.var, e.var_floor) + r.var;
        const double d = std::abs(mean_diff[c]);
        if (v > 0)
            out.z = std::max(out.z, d / std::sqrt(v));
        else if (d > 1e-6 * s.magnitude[c])  // no noise on either side (a block of emitter
            out.z = std::numeric_limits<double>::infinity();  // seen directly): equal or not
    }
    return out;
}

double sidak_level(double family_alpha, double tests) {
    return -std::expm1(std::log1p(-family_alpha) / std::max(tests, 1.0));
}

}  // namespace

Consistency consistency_check(const Film& film, const Film& reference) {
    MIST_CHECK(reference.width() == film.width() && reference.height() == film.height());
    const double alpha_channel = sidak_level(kConsistencyAlpha, 3);
    const double z_crit = normal_critical_value(alpha_channel);
    auto equal = [](double a, double b) {
        return std::abs(a - b) <= 1e-6 * std::max(std::abs(a), std::abs(b));
    };
    Consistency out;
    const int w = film.width(), h = film.height();
    for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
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

    ChannelSums image;
    double image_diff[3] = {0, 0, 0};
    const int b = kConsistencyBlock;
    for (int by = 0; by < h; by += b) {
        for (int bx = 0; bx < w; bx += b) {
            ChannelSums block;
            double diff[3] = {0, 0, 0};
            for (int y = by; y < std::min(by + b, h); ++y)
                for (int x = bx; x < std::min(bx + b, w); ++x) {
                    const PixelStats &p = film.pixel(x, y), &q = reference.pixel(x, y);
                    block.add(p, q);
                    for (int c = 0; c < 3; ++c) diff[c] += double(p.mean[c]) - double(q.mean[c]);
                }
            image.add(block);
            for (int c = 0; c < 3; ++c) image_diff[c] += diff[c];
            const TestOutcome t = test_sum(block, diff);
            if (!t.tested) {
                ++out.blocks_inconclusive;
                continue;
            }
            ++out.blocks;
            out.block_z = std::max(out.block_z, t.z);
        }
    }
    const TestOutcome t = test_sum(image, image_diff);
    out.image_tested = t.tested;
    out.image_z = t.z;
    out.image_z_crit = normal_critical_value(sidak_level(kBiasAlpha / 2, 3));
    out.block_z_crit = normal_critical_value(sidak_level(kBiasAlpha / 2, 3.0 * out.blocks));
    return out;
}

}  // namespace mist
