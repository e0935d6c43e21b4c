#include "tests/support/chi2.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>

#include "renderer/sampling/rng.h"
#include "tests/support/test_paths.h"

namespace mist::test {
namespace {

constexpr double kPiD = 3.14159265358979323846;

// 4-point Gauss-Legendre rule on [-1, 1]: exact for polynomials of degree 7 in each variable.
constexpr double kGlNode[4] = {-0.86113631159405257522, -0.33998104358485626480,
                               0.33998104358485626480, 0.86113631159405257522};
constexpr double kGlWeight[4] = {0.34785484513745385737, 0.65214515486254614263,
                                 0.65214515486254614263, 0.34785484513745385737};

int phi_res_of(const Chi2Options& o) {
    return o.phi_res > 0 ? o.phi_res : 2 * o.theta_res;
}

/// Adaptive tensor Gauss-Legendre cubature of the pdf over rectangles in (z, phi).
class CellIntegrator {
  public:
    CellIntegrator(const DirectionPdf& pdf, const Chi2Options& o)
        : m_pdf(pdf),
          m_n(double(std::max<int64_t>(1, o.sample_count))),
          m_tolerance(o.integration_tolerance),
          m_max_depth(o.max_depth) {}

    /// Integral over z in [z0, z1], phi in [p0, p1]; the horizon z = 0, where BSDFs jump to
    /// zero, is made a boundary of the pieces.
    double cell(double z0, double z1, double p0, double p1, int min_depth) {
        if (z0 < 0 && z1 > 0)
            return piece(z0, 0, p0, p1, min_depth) + piece(0, z1, p0, p1, min_depth);
        return piece(z0, z1, p0, p1, min_depth);
    }

    int64_t evaluations() const { return m_evaluations; }
    int64_t bad_values() const { return m_bad_values; }

  private:
    struct Rect {
        double z0, z1, p0, p1;
    };
    /// The rule's estimate, and what its nodes and the rectangle's corners saw.
    struct Estimate {
        double integral = 0;
        double max_value = 0;
        bool saw_zero = false, saw_positive = false;
    };

    double piece(double z0, double z1, double p0, double p1, int min_depth) {
        const Rect r{z0, z1, p0, p1};
        const Estimate whole = rule(r);
        // Tolerance from the piece's own first estimate: a fraction of the standard deviation
        // sqrt(E) of its count (at least of one count), in probability units.
        const double tol =
            m_tolerance * std::sqrt(std::max(1.0, m_n * std::abs(whole.integral))) / m_n;
        return adapt(r, whole, tol, 0, min_depth);
    }

    double adapt(const Rect& r, const Estimate& whole, double tol, int depth, int min_depth) {
        const double zm = 0.5 * (r.z0 + r.z1), pm = 0.5 * (r.p0 + r.p1);
        const Rect child[4] = {
            {r.z0, zm, r.p0, pm}, {zm, r.z1, r.p0, pm}, {r.z0, zm, pm, r.p1}, {zm, r.z1, pm, r.p1}};
        Estimate c[4];
        double sum = 0;
        for (int k = 0; k < 4; ++k) {
            c[k] = rule(child[k]);
            sum += c[k].integral;
        }
        // A jump from zero to a large value inside the rectangle (a light's silhouette) can fool
        // the error estimate, when the edge falls between the nodes of both rules alike: refine
        // until the whole rectangle at its largest value would be within tolerance.
        const bool jump = whole.saw_zero && whole.saw_positive &&
                          whole.max_value * (r.z1 - r.z0) * (r.p1 - r.p0) > tol;
        if (depth >= min_depth &&
            (depth >= m_max_depth || (!jump && std::abs(sum - whole.integral) <= tol)))
            return sum;
        // Four children whose errors add in quadrature: half the tolerance each.
        double total = 0;
        for (int k = 0; k < 4; ++k) total += adapt(child[k], c[k], 0.5 * tol, depth + 1, min_depth);
        return total;
    }

    double eval(double z, double phi, Estimate& e) {
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
        const Vec3f w{float(r * std::cos(phi)), float(r * std::sin(phi)), float(z)};
        const double v = m_pdf(w);
        ++m_evaluations;
        if (!(v >= 0) || !std::isfinite(v)) {
            ++m_bad_values;
            return 0;
        }
        e.max_value = std::max(e.max_value, v);
        (v > 0 ? e.saw_positive : e.saw_zero) = true;
        return v;
    }

    Estimate rule(const Rect& r) {
        const double hz = 0.5 * (r.z1 - r.z0), cz = 0.5 * (r.z1 + r.z0);
        const double hp = 0.5 * (r.p1 - r.p0), cp = 0.5 * (r.p1 + r.p0);
        Estimate e;
        double sum = 0;
        for (int i = 0; i < 4; ++i) {
            double row = 0;
            for (int j = 0; j < 4; ++j)
                row += kGlWeight[j] * eval(cz + hz * kGlNode[i], cp + hp * kGlNode[j], e);
            sum += kGlWeight[i] * row;
        }
        e.integral = sum * hz * hp;
        // Points just inside the corners take no part in the integral; they let a straight edge
        // that crosses the rectangle between the nodes be seen (a line through a rectangle
        // separates its corners). Just inside, so that a pdf that is 0 on the horizon z = 0, a
        // boundary of the pieces, does not look like a jump.
        constexpr double kInset = 1 - 1e-6;
        for (double z : {cz - kInset * hz, cz + kInset * hz})
            for (double p : {cp - kInset * hp, cp + kInset * hp}) eval(z, p, e);
        return e;
    }

    const DirectionPdf& m_pdf;
    double m_n;
    double m_tolerance;
    int m_max_depth;
    int64_t m_evaluations = 0;
    int64_t m_bad_values = 0;
};

std::vector<double> integrate_cells(const DirectionPdf& pdf, const Chi2Options& o,
                                    int64_t* evaluations, int64_t* bad_values) {
    const int rows = o.theta_res, cols = phi_res_of(o);
    CellIntegrator integrator(pdf, o);
    std::vector<double> cells(size_t(rows) * cols, 0.0);
    auto z_edge = [&](int i) { return std::cos(kPiD * i / rows); };
    auto phi_edge = [&](int j) { return 2.0 * kPiD * j / cols; };
    auto integrate = [&](int i, int j, int min_depth) {
        // Row i spans theta in [i, i+1] pi / rows, i.e. z from cos(theta_{i+1}) up to cos(theta_i).
        return integrator.cell(z_edge(i + 1), z_edge(i), phi_edge(j), phi_edge(j + 1), min_depth);
    };
    for (int i = 0; i < rows; ++i)
        for (int j = 0; j < cols; ++j) cells[size_t(i) * cols + j] = integrate(i, j, o.min_depth);

    // Empty cells beside non-empty ones may hold a sliver that no node saw: refine them, and
    // repeat for the neighbours of any that turn out non-empty.
    std::vector<char> refined(cells.size(), 0);
    for (bool changed = true; changed;) {
        changed = false;
        const std::vector<double> snapshot = cells;
        for (int i = 0; i < rows; ++i) {
            for (int j = 0; j < cols; ++j) {
                const size_t k = size_t(i) * cols + j;
                if (snapshot[k] != 0 || refined[k]) continue;
                bool beside = false;
                for (int di = -1; di <= 1 && !beside; ++di) {
                    const int ii = i + di;
                    if (ii < 0 || ii >= rows) continue;
                    for (int dj = -1; dj <= 1 && !beside; ++dj) {
                        const int jj = (j + dj + cols) % cols;
                        beside = snapshot[size_t(ii) * cols + jj] > 0;
                    }
                }
                // Cells around a pole touch every cell of their row.
                if (!beside && (i == 0 || i == rows - 1)) {
                    for (int jj = 0; jj < cols && !beside; ++jj)
                        beside = snapshot[size_t(i) * cols + jj] > 0;
                }
                if (!beside) continue;
                refined[k] = 1;
                cells[k] = integrate(i, j, std::max(o.min_depth, o.neighbour_depth));
                if (cells[k] > 0) changed = true;
            }
        }
    }
    if (evaluations) *evaluations = integrator.evaluations();
    if (bad_values) *bad_values = integrator.bad_values();
    return cells;
}

uint64_t fnv1a(const std::string& s) {
    uint64_t h = 0xcbf29ce484222325ull;
    for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
    return h;
}

std::string file_safe(const std::string& s) {
    std::string out;
    for (char c : s)
        out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.') ? c : '_';
    return out.empty() ? "chi2" : out;
}

std::string format(const char* fmt, double a, double b = 0, double c = 0, double d = 0) {
    char buf[256];
    std::snprintf(buf, sizeof buf, fmt, a, b, c, d);
    return buf;
}

/// Per-row sums and the cells that contribute most to the statistic.
std::string compact_tables(const Chi2Result& r) {
    std::ostringstream s;
    const int rows = r.theta_res, cols = r.phi_res;
    s << "  row theta[deg]     observed     expected   (O-E)/sqrt(E)\n";
    for (int i = 0; i < rows; ++i) {
        double o = 0, e = 0;
        for (int j = 0; j < cols; ++j) {
            o += r.observed[size_t(i) * cols + j];
            e += r.expected[size_t(i) * cols + j];
        }
        if (o == 0 && e == 0) continue;
        const double theta = 180.0 * (i + 0.5) / rows;
        s << format("  %3.0f %9.2f", i, theta)
          << format(" %12.0f %12.1f %10.2f\n", o, e, e > 0 ? (o - e) / std::sqrt(e) : INFINITY);
    }
    s << format("  pool of %.0f categories (incl. failed samples): ", r.pooled_categories)
      << format("observed %.0f vs expected %.2f\n", r.pooled_observed, r.pooled_expected);
    // The cells that were not pooled, by their share of the statistic.
    std::vector<size_t> idx;
    for (size_t k = 0; k < r.expected.size(); ++k)
        if (r.expected[k] >= r.min_expected) idx.push_back(k);
    auto contribution = [&](size_t k) {
        const double d = r.observed[k] - r.expected[k];
        return d * d / r.expected[k];
    };
    const size_t top = std::min<size_t>(10, idx.size());
    std::partial_sort(idx.begin(), idx.begin() + top, idx.end(),
                      [&](size_t a, size_t b) { return contribution(a) > contribution(b); });
    s << "  worst unpooled cells (row, col, theta, phi [deg]): observed vs expected\n";
    for (size_t n = 0; n < top; ++n) {
        const size_t k = idx[n];
        const int i = int(k / cols), j = int(k % cols);
        s << format("    (%3.0f, %3.0f", i, j)
          << format(", %6.2f, %6.2f): ", 180.0 * (i + 0.5) / rows, 360.0 * (j + 0.5) / cols)
          << format("%.0f vs %.2f\n", r.observed[k], r.expected[k]);
    }
    return s.str();
}

std::string write_tables(const Chi2Result& r, const std::string& name) {
    const std::filesystem::path path = output_dir() / ("chi2_" + file_safe(name) + ".txt");
    std::ofstream f(path);
    if (!f) return {};
    const int rows = r.theta_res, cols = r.phi_res;
    f << "# chi-square tables for " << name << ": " << rows << " theta rows (0 = +z) x " << cols
      << " phi columns\n# " << r.message << "\n";
    for (const char* which : {"observed", "expected"}) {
        const std::vector<double>& t = which[0] == 'o' ? r.observed : r.expected;
        f << "\n# " << which << "\n";
        for (int i = 0; i < rows; ++i) {
            for (int j = 0; j < cols; ++j) {
                char buf[32];
                std::snprintf(buf, sizeof buf, which[0] == 'o' ? "%.0f" : "%.3f",
                              t[size_t(i) * cols + j]);
                f << (j ? " " : "") << buf;
            }
            f << "\n";
        }
    }
    return path.string();
}

}  // namespace

double regularized_gamma_q(double a, double x) {
    if (!(a > 0) || !(x >= 0)) return std::numeric_limits<double>::quiet_NaN();
    if (x == 0) return 1.0;
    if (std::isinf(x)) return 0.0;
    const double log_prefactor = -x + a * std::log(x) - std::lgamma(a);
    constexpr double kEps = 1e-15;
    constexpr int kMaxIterations = 1'000'000;
    if (x < a + 1) {
        // P(a, x) = e^-x x^a / Gamma(a) * sum_n x^n / (a (a+1) ... (a+n)).
        double ap = a, del = 1.0 / a, sum = del;
        for (int n = 0; n < kMaxIterations; ++n) {
            ap += 1;
            del *= x / ap;
            sum += del;
            if (std::abs(del) < std::abs(sum) * kEps) break;
        }
        return std::clamp(1.0 - sum * std::exp(log_prefactor), 0.0, 1.0);
    }
    // Q(a, x) by the continued fraction 1/(x+1-a-) 1(1-a)/(x+3-a-) 2(2-a)/(x+5-a-) ..., Lentz.
    constexpr double kTiny = 1e-300;
    double b = x + 1 - a, c = 1 / kTiny, d = 1 / b, h = d;
    for (int i = 1; i < kMaxIterations; ++i) {
        const double an = -i * (i - a);
        b += 2;
        d = an * d + b;
        if (std::abs(d) < kTiny) d = kTiny;
        c = b + an / c;
        if (std::abs(c) < kTiny) c = kTiny;
        d = 1 / d;
        const double del = d * c;
        h *= del;
        if (std::abs(del - 1) < kEps) break;
    }
    return std::clamp(std::exp(log_prefactor) * h, 0.0, 1.0);
}

double chi2_survival(double statistic, double dof) {
    if (!(statistic >= 0)) return statistic < 0 ? 1.0 : 0.0;  // NaN: reject
    return regularized_gamma_q(0.5 * dof, 0.5 * statistic);
}

double sidak_significance(double alpha, int num_tests) {
    return -std::expm1(std::log1p(-alpha) / double(std::max(1, num_tests)));
}

Chi2Statistic chi2_statistic(const std::vector<double>& observed,
                             const std::vector<double>& expected, double min_expected) {
    std::vector<size_t> order(expected.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return expected[a] < expected[b]; });
    Chi2Statistic s;
    double pool_o = 0, pool_e = 0;
    int categories = 0;
    for (size_t k : order) {
        const double e = std::max(0.0, expected[k]), o = observed[k];
        if (e == 0 && o == 0) continue;
        if (e < min_expected || (s.pooled > 0 && pool_e < min_expected)) {
            pool_o += o;
            pool_e += e;
            ++s.pooled;
        } else {
            s.statistic += (o - e) * (o - e) / e;
            ++categories;
        }
    }
    s.pooled_observed = pool_o;
    s.pooled_expected = pool_e;
    if (s.pooled > 0) {
        s.statistic += pool_e > 0 ? (pool_o - pool_e) * (pool_o - pool_e) / pool_e
                                  : std::numeric_limits<double>::infinity();
        ++categories;
    }
    s.dof = categories - 1;
    if (!std::isfinite(s.statistic)) {
        s.p_value = 0.0;  // observations where nothing was expected
    } else {
        s.p_value = s.dof > 0 ? chi2_survival(s.statistic, s.dof) : 1.0;
    }
    return s;
}

std::vector<double> integrate_pdf_cells(const DirectionPdf& pdf, const Chi2Options& options,
                                        int64_t* evaluations) {
    return integrate_cells(pdf, options, evaluations, nullptr);
}

double integrate_pdf_sphere(const DirectionPdf& pdf, const Chi2Options& options) {
    const std::vector<double> cells = integrate_cells(pdf, options, nullptr, nullptr);
    return std::accumulate(cells.begin(), cells.end(), 0.0);
}

Chi2Result chi2_sphere_test(const DirectionSampler& sample, const DirectionPdf& pdf,
                            const Chi2Options& o) {
    Chi2Result r;
    r.theta_res = o.theta_res;
    r.phi_res = phi_res_of(o);
    r.threshold = sidak_significance(o.significance, o.num_tests);
    const int rows = r.theta_res, cols = r.phi_res;
    const double n = double(o.sample_count);
    std::ostringstream why;  // reasons for failure, in the order found

    // Expected counts.
    int64_t bad_values = 0;
    std::vector<double> integral = integrate_cells(pdf, o, &r.pdf_evaluations, &bad_values);
    r.pdf_integral = std::accumulate(integral.begin(), integral.end(), 0.0);
    r.expected.resize(integral.size());
    for (size_t k = 0; k < integral.size(); ++k) r.expected[k] = n * integral[k];
    if (bad_values > 0) why << bad_values << " pdf values were negative, NaN or infinite; ";
    if (r.pdf_integral > o.max_integral)
        why << "the pdf integrates to " << r.pdf_integral << " > " << o.max_integral << "; ";

    // Observed counts.
    r.observed.assign(r.expected.size(), 0.0);
    Pcg32 rng(o.seed, fnv1a(o.name));
    int64_t non_finite = 0;
    std::ostringstream impossible;
    for (int64_t s = 0; s < o.sample_count; ++s) {
        Vec2f u;
        u.x = rng.next_float();
        u.y = rng.next_float();
        const float u_lobe = rng.next_float();
        const std::optional<Vec3f> w = sample(u, u_lobe);
        if (!w) {
            ++r.failed_samples;
            continue;
        }
        ++r.valid_samples;
        const double x = w->x, y = w->y, z = w->z;
        const double len = std::sqrt(x * x + y * y + z * z);
        if (!std::isfinite(len) || !(len > 0)) {
            ++non_finite;
            continue;
        }
        const double theta = std::acos(std::clamp(z / len, -1.0, 1.0));
        double phi = std::atan2(y, x);
        if (phi < 0) phi += 2 * kPiD;
        const int i = std::min(rows - 1, int(theta * rows / kPiD));
        const int j = std::min(cols - 1, int(phi * cols / (2 * kPiD)));
        const size_t k = size_t(i) * cols + j;
        r.observed[k] += 1;
        if (r.expected[k] == 0) {
            const float p = pdf(*w);
            if (p > 0) {
                ++r.unresolved_samples;
            } else {
                if (r.impossible_samples < 5) {
                    impossible << "  wi = (" << w->x << ", " << w->y << ", " << w->z
                               << ") in cell (" << i << ", " << j << "), pdf(wi) = " << p << "\n";
                }
                ++r.impossible_samples;
            }
        }
    }
    if (non_finite > 0) why << non_finite << " samples were not finite unit directions; ";
    if (r.impossible_samples > 0) {
        why << r.impossible_samples
            << " samples landed in cells whose pdf integral is 0, where pdf(wi) is 0 as well:\n"
            << impossible.str();
    }

    // The statistic, over the cells and one category for the failed samples.
    std::vector<double> obs = r.observed, expect = r.expected;
    obs.push_back(double(r.failed_samples));
    expect.push_back(std::max(0.0, n * (1.0 - r.pdf_integral)));
    const Chi2Statistic st = chi2_statistic(obs, expect, o.min_expected);
    r.statistic = st.statistic;
    r.dof = st.dof;
    r.p_value = st.p_value;
    r.pooled_categories = st.pooled;
    r.pooled_observed = st.pooled_observed;
    r.pooled_expected = st.pooled_expected;
    r.min_expected = o.min_expected;
    if (r.dof < 1) why << "fewer than two categories: the test says nothing; ";
    if (!(r.p_value >= r.threshold)) {
        why << "rejected: p-value " << r.p_value << " < " << r.threshold << " (Sidak level over "
            << o.num_tests << " tests); ";
    }

    std::ostringstream msg;
    msg << o.name << ": chi2 = " << r.statistic << ", dof = " << r.dof << ", p = " << r.p_value
        << " (threshold " << r.threshold << "), pdf integral = " << r.pdf_integral << ", samples "
        << o.sample_count << " (failed " << r.failed_samples << ", unresolved "
        << r.unresolved_samples << "), pooled categories " << r.pooled_categories
        << ", pdf evaluations " << r.pdf_evaluations;
    const std::string reasons = why.str();
    r.passed = reasons.empty();
    if (!r.passed) {
        msg << "\nFAILED: " << reasons;
        r.message = msg.str();
        if (o.write_tables) r.tables_path = write_tables(r, o.name);
        msg << "\n" << compact_tables(r);
        if (!r.tables_path.empty()) msg << "  full tables: " << r.tables_path << "\n";
    }
    r.message = msg.str();
    if (std::getenv("MIST_CHI2_VERBOSE")) std::printf("%s\n", r.message.c_str());
    return r;
}

}  // namespace mist::test
