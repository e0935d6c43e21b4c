#include "tests/support/image_compare.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "renderer/film/image_io.h"
#include "tests/support/test_paths.h"

namespace mist::test {

EstimateImage::EstimateImage(int w, int h)
    : width(w),
      height(h),
      mean(size_t(w) * size_t(h) * 3),
      var(size_t(w) * size_t(h) * 3),
      count(size_t(w) * size_t(h), 1) {}

EstimateImage estimate_from_film(const Film& film, FilmLayer layer) {
    EstimateImage img(film.width(), film.height());
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const PixelStats& p = layer == FilmLayer::Nee    ? film.nee(x, y)
                                  : layer == FilmLayer::Bsdf ? film.bsdf(x, y)
                                                             : film.pixel(x, y);
            // variance_of_mean in double from m2: m2 / (n (n - 1)).
            const double n = double(p.count);
            for (int c = 0; c < 3; ++c) {
                img.m(x, y, c) = double(p.mean[c]);
                img.v(x, y, c) = p.count > 1 ? double(p.m2[c]) / (n * (n - 1)) : 0.0;
            }
            img.count[img.index(x, y)] = p.count > 0 ? 1 : 0;
        }
    return img;
}

EstimateImage estimate_from_values(int width, int height, const std::vector<double>& values,
                                   double std_error) {
    EstimateImage img(width, height);
    if (values.size() != img.mean.size())
        throw std::invalid_argument("estimate_from_values: size mismatch");
    img.mean = values;
    std::fill(img.var.begin(), img.var.end(), std_error * std_error);
    return img;
}

EstimateImage block_average(const EstimateImage& img, int block, const std::vector<uint8_t>* mask) {
    if (block <= 0) throw std::invalid_argument("block_average: block must be positive");
    const int bw = (img.width + block - 1) / block, bh = (img.height + block - 1) / block;
    EstimateImage out(bw, bh);
    for (int by = 0; by < bh; ++by)
        for (int bx = 0; bx < bw; ++bx) {
            double sm[3] = {}, sv[3] = {};
            uint32_t n = 0;
            for (int y = by * block; y < std::min(img.height, (by + 1) * block); ++y)
                for (int x = bx * block; x < std::min(img.width, (bx + 1) * block); ++x) {
                    const size_t i = img.index(x, y);
                    if (img.count[i] == 0 || (mask && (*mask)[i] == 0)) continue;
                    ++n;
                    for (int c = 0; c < 3; ++c) sm[c] += img.m(x, y, c), sv[c] += img.v(x, y, c);
                }
            out.count[out.index(bx, by)] = n;
            for (int c = 0; c < 3; ++c) {
                out.m(bx, by, c) = n ? sm[c] / n : 0.0;
                out.v(bx, by, c) = n ? sv[c] / (double(n) * n) : 0.0;
            }
        }
    return out;
}

RealisationStats::RealisationStats(int width, int height)
    : m_width(width),
      m_height(height),
      m_mean(size_t(width) * size_t(height) * 3),
      m_m2(m_mean.size()) {}

void RealisationStats::add(const std::vector<double>& values) {
    if (values.size() != m_mean.size())
        throw std::invalid_argument("RealisationStats::add: size mismatch");
    ++m_n;
    for (size_t i = 0; i < values.size(); ++i) {
        const double d = values[i] - m_mean[i];
        m_mean[i] += d / double(m_n);
        m_m2[i] += d * (values[i] - m_mean[i]);
    }
}

EstimateImage RealisationStats::single_draw() const {
    EstimateImage img(m_width, m_height);
    img.mean = m_mean;
    for (size_t i = 0; i < m_m2.size(); ++i) img.var[i] = m_n > 1 ? m_m2[i] / double(m_n - 1) : 0.0;
    return img;
}

EstimateImage RealisationStats::estimate() const {
    EstimateImage img = single_draw();
    for (double& v : img.var) v /= double(std::max<uint64_t>(m_n, 1));
    return img;
}

double sidak_alpha(double alpha, double tests) {
    if (tests <= 1) return alpha;
    return -std::expm1(std::log1p(-alpha) / tests);
}

double z_critical(double alpha_1) {
    // erfc(z / sqrt 2) = alpha_1, erfc decreasing: bisection to full double precision.
    double lo = 0, hi = 40;
    for (int i = 0; i < 200; ++i) {
        const double mid = 0.5 * (lo + hi);
        (std::erfc(mid / std::sqrt(2.0)) > alpha_1 ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

ZTestResult z_test(const EstimateImage& a, const EstimateImage& b, const ZTestOptions& o) {
    if (a.width != b.width || a.height != b.height)
        throw std::invalid_argument("z_test: image sizes differ");
    ZTestResult r;
    r.width = a.width;
    r.height = a.height;
    r.z.assign(a.mean.size(), 0.0);
    // Signed Z per channel; +-inf for different means with zero variance.
    std::vector<uint8_t> state(a.count.size(), 0);  // 0 untested, 1 trivial, 2 tested
    for (size_t i = 0; i < a.count.size(); ++i) {
        if (a.count[i] == 0 || b.count[i] == 0) continue;
        bool trivial = true;
        for (int c = 0; c < 3; ++c) {
            const size_t k = i * 3 + size_t(c);
            const double ma = a.mean[k], mb = b.mean[k], d = ma - mb;
            const double var = a.var[k] + b.var[k] + o.variance_floor;
            double z = 0;
            if (var > 0) {
                z = d / std::sqrt(var);
                trivial = false;
            } else if (std::abs(d) > 1e-6 * std::max(std::abs(ma), std::abs(mb)) + 1e-12) {
                z = d > 0 ? std::numeric_limits<double>::infinity()
                          : -std::numeric_limits<double>::infinity();
                trivial = false;
            }
            r.z[k] = z;
        }
        state[i] = trivial ? 1 : 2;
        r.trivial += trivial;
        r.tested += !trivial;
    }
    r.channel_tests = r.tested * 3;
    r.z_crit = z_critical(sidak_alpha(o.alpha, double(r.channel_tests) * o.family_size));
    std::vector<ZElement> all;
    double sum_z = 0, sum_z2 = 0;
    size_t n_z = 0;
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            const size_t i = a.index(x, y);
            if (state[i] != 2) continue;
            ZElement e{x, y, 0, {}, {}, {}};
            for (int c = 0; c < 3; ++c) {
                const size_t k = i * 3 + size_t(c);
                const double var = a.var[k] + b.var[k] + o.variance_floor;
                const double z = r.z[k];
                if (var > 0) sum_z += z, sum_z2 += z * z, ++n_z;
                e.a[c] = a.mean[k], e.b[c] = b.mean[k], e.sd[c] = std::sqrt(std::max(var, 0.0));
                e.max_abs_z = std::max(e.max_abs_z, std::abs(z));
            }
            if (e.max_abs_z <= r.z_crit) ++r.passed;
            r.max_abs_z = std::max(r.max_abs_z, e.max_abs_z);
            all.push_back(e);
        }
    r.mean_z = n_z ? sum_z / double(n_z) : 0.0;
    r.mean_z2 = n_z ? sum_z2 / double(n_z) : 0.0;
    const size_t k = std::min(all.size(), size_t(std::max(o.worst_count, 0)));
    std::partial_sort(
        all.begin(), all.begin() + std::ptrdiff_t(k), all.end(),
        [](const ZElement& p, const ZElement& q) { return p.max_abs_z > q.max_abs_z; });
    r.worst.assign(all.begin(), all.begin() + std::ptrdiff_t(k));
    return r;
}

std::string ZTestResult::summary() const {
    std::ostringstream s;
    s.precision(4);
    s << passed << " / " << tested << " elements pass (" << 100.0 * pass_fraction() << " %; "
      << trivial << " trivial not counted), z_crit " << z_crit << " (Sidak over " << channel_tests
      << " channel tests), max |Z| " << max_abs_z << ", mean Z " << mean_z << ", mean Z^2 "
      << mean_z2;
    for (const ZElement& e : worst) {
        s << "\n  (" << e.x << ", " << e.y << ") |Z| " << e.max_abs_z << ": a = [" << e.a[0] << " "
          << e.a[1] << " " << e.a[2] << "], b = [" << e.b[0] << " " << e.b[1] << " " << e.b[2]
          << "], sd = [" << e.sd[0] << " " << e.sd[1] << " " << e.sd[2] << "]";
    }
    return s.str();
}

Film film_from_estimate(const EstimateImage& img) {
    Film film(img.width, img.height, false);
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            // Two "samples" with m2 = 2 var: variance_of_mean() = m2 / (2 * 1) = var.
            PixelStats& p = film.pixel(x, y);
            p.count = 2;
            for (int c = 0; c < 3; ++c) {
                p.mean[c] = float(img.m(x, y, c));
                p.m2[c] = float(2.0 * img.v(x, y, c));
            }
        }
    return film;
}

std::filesystem::path write_comparison(const std::string& name, const EstimateImage& img,
                                       const EstimateImage& ref, const ZTestResult& result) {
    const std::filesystem::path dir = output_dir();
    write_image(dir / (name + "_img.exr"), film_from_estimate(img), 1.0f);
    write_image(dir / (name + "_ref.exr"), film_from_estimate(ref), 1.0f);
    EstimateImage var(img.width, img.height), err(img.width, img.height);
    for (size_t i = 0; i < var.mean.size(); ++i) {
        var.mean[i] = img.var[i] + ref.var[i];
        err.mean[i] = std::min(std::abs(result.z[i]), 1e30);
    }
    write_image(dir / (name + "_var.exr"), film_from_estimate(var), 1.0f);
    write_image(dir / (name + "_error.exr"), film_from_estimate(err), 1.0f);
    return dir;
}

}  // namespace mist::test
