// convergence.svg: relMSE against seconds on log-log axes, one polyline per strategy, decade
// ticks with labels, and a legend. Checkpoints with a non-positive value cannot be drawn on a log
// axis and are skipped.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "compare/comparison.h"

namespace mist {
namespace {

constexpr const char* kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                                    "#9467bd", "#8c564b", "#e377c2", "#17becf"};

std::string fmt(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

std::string escape_xml(const std::string& s) {
    std::string out;
    for (char c : s) {
        switch (c) {
            case '<':
                out += "&lt;";
                break;
            case '>':
                out += "&gt;";
                break;
            case '&':
                out += "&amp;";
                break;
            case '"':
                out += "&quot;";
                break;
            default:
                out += c;
        }
    }
    return out;
}

struct LogRange {
    double lo = std::numeric_limits<double>::infinity(), hi = 0;
    void add(double v) {
        if (v > 0 && std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
    }
    // Whole decades around the data (at least one decade wide), as exponents.
    std::pair<int, int> decades() const {
        if (!(hi > 0)) return {0, 1};
        int a = int(std::floor(std::log10(lo))), b = int(std::ceil(std::log10(hi)));
        if (b <= a) b = a + 1;
        return {a, b};
    }
};

}  // namespace

std::string convergence_svg(const ComparisonResult& result) {
    const int W = 640, H = 420, left = 70, right = 150, top = 30, bottom = 50;
    const int pw = W - left - right, ph = H - top - bottom;
    LogRange xs, ys;
    for (const StrategyResult& s : result.strategies)
        for (const Checkpoint& c : s.convergence) xs.add(c.seconds), ys.add(c.relmse);
    // Plain ints, not structured bindings: clang 14 (the fuzz build) cannot capture those.
    const int x0 = xs.decades().first, x1 = xs.decades().second;
    const int y0 = ys.decades().first, y1 = ys.decades().second;
    auto px = [&](double v) { return left + (std::log10(v) - x0) / double(x1 - x0) * pw; };
    auto py = [&](double v) { return top + ph - (std::log10(v) - y0) / double(y1 - y0) * ph; };

    std::string s;
    s += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + std::to_string(W) + "\" height=\"" +
         std::to_string(H) + "\" viewBox=\"0 0 " + std::to_string(W) + " " + std::to_string(H) +
         "\" font-family=\"sans-serif\" font-size=\"12\">\n";
    s += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    s += "<text x=\"" + std::to_string(left + pw / 2) +
         "\" y=\"18\" text-anchor=\"middle\">relMSE (" + result.error_estimate() +
         ") vs seconds</text>\n";
    s += "<g class=\"axes\" stroke=\"#888\" fill=\"none\">\n";
    s += "<rect x=\"" + std::to_string(left) + "\" y=\"" + std::to_string(top) + "\" width=\"" +
         std::to_string(pw) + "\" height=\"" + std::to_string(ph) + "\"/>\n</g>\n";
    for (int e = x0; e <= x1; ++e) {
        const double x = px(std::pow(10.0, e));
        s += "<line class=\"tick\" x1=\"" + fmt("%.1f", x) + "\" y1=\"" + std::to_string(top + ph) +
             "\" x2=\"" + fmt("%.1f", x) + "\" y2=\"" + std::to_string(top + ph + 5) +
             "\" stroke=\"#888\"/>\n";
        s += "<text class=\"xtick\" x=\"" + fmt("%.1f", x) + "\" y=\"" +
             std::to_string(top + ph + 18) + "\" text-anchor=\"middle\">1e" + std::to_string(e) +
             "</text>\n";
    }
    for (int e = y0; e <= y1; ++e) {
        const double y = py(std::pow(10.0, e));
        s += "<line class=\"tick\" x1=\"" + std::to_string(left - 5) + "\" y1=\"" + fmt("%.1f", y) +
             "\" x2=\"" + std::to_string(left) + "\" y2=\"" + fmt("%.1f", y) +
             "\" stroke=\"#888\"/>\n";
        s += "<text class=\"ytick\" x=\"" + std::to_string(left - 8) + "\" y=\"" +
             fmt("%.1f", y + 4) + "\" text-anchor=\"end\">1e" + std::to_string(e) + "</text>\n";
    }
    s += "<text x=\"" + std::to_string(left + pw / 2) + "\" y=\"" + std::to_string(H - 10) +
         "\" text-anchor=\"middle\">seconds</text>\n";
    s += "<text x=\"14\" y=\"" + std::to_string(top + ph / 2) +
         "\" text-anchor=\"middle\" transform=\"rotate(-90 14 " + std::to_string(top + ph / 2) +
         ")\">relMSE</text>\n";
    for (size_t i = 0; i < result.strategies.size(); ++i) {
        const StrategyResult& st = result.strategies[i];
        const std::string colour = kPalette[i % std::size(kPalette)];
        std::string points;
        for (const Checkpoint& c : st.convergence) {
            if (!(c.seconds > 0) || !(c.relmse > 0)) continue;
            points += fmt("%.1f", px(c.seconds)) + "," + fmt("%.1f", py(c.relmse)) + " ";
        }
        const std::string name = escape_xml(st.strategy.name);
        s += "<polyline class=\"series\" data-name=\"" + name + "\" fill=\"none\" stroke=\"" +
             colour + "\" stroke-width=\"2\" points=\"" + points + "\"/>\n";
        const int ly = top + 10 + int(i) * 18;
        s += "<line x1=\"" + std::to_string(left + pw + 12) + "\" y1=\"" + std::to_string(ly) +
             "\" x2=\"" + std::to_string(left + pw + 32) + "\" y2=\"" + std::to_string(ly) +
             "\" stroke=\"" + colour + "\" stroke-width=\"2\"/>\n";
        s += "<text class=\"legend\" x=\"" + std::to_string(left + pw + 38) + "\" y=\"" +
             std::to_string(ly + 4) + "\">" + name + "</text>\n";
    }
    s += "</svg>\n";
    return s;
}

}  // namespace mist
