// The files of a comparison: images, error heat maps, the labelled grid, the plot, the reports.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "compare/comparison.h"
#include "compare/comparison_font.h"
#include "renderer/film/image_io.h"

namespace mist {
namespace {

namespace fs = std::filesystem;

void write_png(const fs::path& path, const Rgb8Image& img) {
    auto out = OIIO::ImageOutput::create(path.string());
    const OIIO::ImageSpec spec(img.width, img.height, 3, OIIO::TypeDesc::UINT8);
    if (!out || !out->open(path.string(), spec) ||
        !out->write_image(OIIO::TypeDesc::UINT8, img.rgb.data()))
        throw std::runtime_error(path.string() + ": cannot write image: " + OIIO::geterror());
    out->close();
}

void write_text(const fs::path& path, const std::string& text) {
    std::ofstream f(path);
    f << text;
    if (!f) throw std::runtime_error(path.string() + ": cannot write file");
}

// Heat map colour map: log10(relMSE) from kHeatLo to kHeatHi decades, piecewise linear through
// black, purple, red, orange, yellow and white (an inferno-like ramp: dark = small error).
constexpr double kHeatLo = -4, kHeatHi = 0;
constexpr uint8_t kRamp[][3] = {
    {0, 0, 0}, {87, 16, 110}, {188, 55, 84}, {249, 142, 9}, {252, 255, 164}};

void heat_colour(double relmse, uint8_t out[3]) {
    const double l = relmse > 0 ? std::log10(relmse) : kHeatLo;
    const double t =
        std::clamp((l - kHeatLo) / (kHeatHi - kHeatLo), 0.0, 1.0) * (std::size(kRamp) - 1);
    const size_t i = std::min(size_t(t), std::size(kRamp) - 2);
    const double f = t - double(i);
    for (int c = 0; c < 3; ++c)
        out[c] = uint8_t(std::lround(kRamp[i][c] * (1 - f) + kRamp[i + 1][c] * f));
}

Rgb8Image tone_map(const Film& film, float gamma) {
    Rgb8Image img(film.width(), film.height());
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            const Rgb m = film.pixel(x, y).mean;
            img.set(x, y, to_8bit(m.r, gamma), to_8bit(m.g, gamma), to_8bit(m.b, gamma));
        }
    return img;
}

struct Crop {
    int x = 0, y = 0, w = 1, h = 1;
};

// The crop window (a quarter of each side) with the highest summed variance of the reference,
// or of all strategies together without one: where the strategies differ most visibly.
Crop noisiest_region(const ComparisonResult& r) {
    Crop c{0, 0, std::max(1, r.width / 4), std::max(1, r.height / 4)};
    std::vector<double> var(size_t(r.width) * size_t(r.height), 0.0);
    auto add = [&](const Film& f) {
        for (int y = 0; y < r.height; ++y)
            for (int x = 0; x < r.width; ++x) {
                const Rgb v = f.pixel(x, y).variance_of_mean();
                var[size_t(y) * size_t(r.width) + size_t(x)] +=
                    double(v.r) + double(v.g) + double(v.b);
            }
    };
    if (r.reference.present()) add(r.reference.film);
    if (!r.reference.present() || r.reference.kind == ReferenceSpec::Kind::File)
        for (const StrategyResult& s : r.strategies) add(s.film);
    double best = -1;
    for (int y = 0; y + c.h <= r.height; y += std::max(1, c.h / 4))
        for (int x = 0; x + c.w <= r.width; x += std::max(1, c.w / 4)) {
            double sum = 0;
            for (int j = 0; j < c.h; ++j)
                for (int i = 0; i < c.w; ++i)
                    sum += var[size_t(y + j) * size_t(r.width) + size_t(x + i)];
            if (sum > best) best = sum, c.x = x, c.y = y;
        }
    return c;
}

// One tile per image (reference first): a label, the image, then its crop magnified 2x.
Rgb8Image make_grid(const ComparisonResult& r) {
    std::vector<std::pair<std::string, Rgb8Image>> tiles;
    if (r.reference.present()) tiles.emplace_back("reference", tone_map(r.reference.film, r.gamma));
    for (const StrategyResult& s : r.strategies)
        tiles.emplace_back(s.strategy.name, tone_map(s.film, r.gamma));
    const Crop crop = noisiest_region(r);
    const int scale = r.width >= 96 ? 2 : 1, pad = 4;
    const int label_h = kGlyphHeight * scale + 2 * pad;
    int tile_w = r.width;
    // A label longer than its image widens the tile, with a space's width to the next label.
    for (const auto& t : tiles)
        tile_w = std::max(tile_w, text_width(t.first, scale) + kGlyphAdvance * scale);
    const int crop_y = label_h + r.height + pad;
    const int tile_h = crop_y + 2 * crop.h;
    Rgb8Image grid(pad + int(tiles.size()) * (tile_w + pad), tile_h + pad, 40);
    for (size_t i = 0; i < tiles.size(); ++i) {
        const int ox = pad + int(i) * (tile_w + pad);
        draw_text(grid, ox, pad, tiles[i].first, scale, 255, 255, 255);
        const Rgb8Image& img = tiles[i].second;
        auto copy = [&](int sx, int sy, int dx, int dy) {
            const uint8_t* p = &img.rgb[(size_t(sy) * size_t(img.width) + size_t(sx)) * 3];
            grid.set(dx, dy, p[0], p[1], p[2]);
        };
        for (int y = 0; y < img.height; ++y)
            for (int x = 0; x < img.width; ++x) copy(x, y, ox + x, label_h + y);
        for (int y = 0; y < 2 * crop.h; ++y)
            for (int x = 0; x < 2 * crop.w; ++x)
                copy(crop.x + x / 2, crop.y + y / 2, ox + x, crop_y + y);
        // Outline the crop's region on the full image.
        for (int x = 0; x < crop.w; ++x) {
            grid.set(ox + crop.x + x, label_h + crop.y, 255, 220, 0);
            grid.set(ox + crop.x + x, label_h + crop.y + crop.h - 1, 255, 220, 0);
        }
        for (int y = 0; y < crop.h; ++y) {
            grid.set(ox + crop.x, label_h + crop.y + y, 255, 220, 0);
            grid.set(ox + crop.x + crop.w - 1, label_h + crop.y + y, 255, 220, 0);
        }
    }
    return grid;
}

std::string cell(const nlohmann::json& v) {
    if (v.is_null()) return "&ndash;";
    if (v.is_boolean()) return v.get<bool>() ? "yes" : "no";
    if (v.is_number_float()) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%.4g", v.get<double>());
        return buf;
    }
    return v.is_string() ? v.get<std::string>() : v.dump();
}

std::string make_html(const ComparisonResult& r, const nlohmann::json& report) {
    std::string h =
        "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>mist comparison</title>\n"
        "<style>body{font-family:sans-serif;margin:1em}table{border-collapse:collapse}"
        "td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}"
        "img{image-rendering:pixelated;margin:4px}</style></head><body>\n";
    h += "<h1>Sampling strategy comparison</h1>\n<p>" + std::to_string(r.width) + "x" +
         std::to_string(r.height) + ", budget " + report["budget"].dump() + ", errors against " +
         (r.reference.present() ? std::string("the reference (") +
                                      report["reference"]["source"].get<std::string>() + ")"
                                : std::string("the variance-based estimate (no reference)")) +
         ", relMSE eps " + cell(kRelMseEps) + ".</p>\n<table>\n<tr>";
    const char* cols[] = {
        "name",  "spp",           "seconds",    "rays_per_second",  "mse",         "relmse",
        "smape", "mean_variance", "efficiency", "efficiency_ratio", "consistency", "biased"};
    for (const char* c : cols) h += std::string("<th>") + c + "</th>";
    h += "</tr>\n";
    for (const auto& s : report["strategies"]) {
        h += "<tr>";
        for (const char* c : cols) h += "<td>" + cell(s[c]) + "</td>";
        h += "</tr>\n";
    }
    h += "</table>\n<h2>Images</h2>\n<p><img src=\"grid.png\" alt=\"grid\"></p>\n<p>";
    if (r.reference.present())
        h += "<img src=\"reference.png\" alt=\"reference\" title=\"reference\">";
    for (const auto& s : report["strategies"])
        h += "<img src=\"" + s["images"]["png"].get<std::string>() + "\" alt=\"" +
             s["name"].get<std::string>() + "\" title=\"" + s["name"].get<std::string>() + "\">";
    h += "</p>\n<h2>relMSE per pixel (log10 from -4 to 0, dark to bright)</h2>\n<p>";
    for (const auto& s : report["strategies"])
        h += "<img src=\"" + s["images"]["error"].get<std::string>() + "\" alt=\"" +
             s["name"].get<std::string>() + " error\" title=\"" + s["name"].get<std::string>() +
             "\">";
    h += "</p>\n<h2>Convergence</h2>\n" + convergence_svg(r) + "</body></html>\n";
    return h;
}

}  // namespace

void write_comparison_outputs(const fs::path& dir, const ComparisonResult& r) {
    fs::create_directories(dir);
    const Film* reference = r.reference.present() ? &r.reference.film : nullptr;
    if (reference) {
        write_image(dir / "reference.exr", *reference, r.gamma);
        write_image(dir / "reference.png", *reference, r.gamma);
    }
    for (const StrategyResult& s : r.strategies) {
        const std::string stem = strategy_file_stem(s.strategy.name);
        write_image(dir / (stem + ".exr"), s.film, r.gamma);
        write_image(dir / (stem + ".png"), s.film, r.gamma);
        Rgb8Image heat(r.width, r.height);
        for (int y = 0; y < r.height; ++y)
            for (int x = 0; x < r.width; ++x) {
                uint8_t c[3];
                heat_colour(pixel_relmse(s.film, reference, x, y), c);
                heat.set(x, y, c[0], c[1], c[2]);
            }
        write_png(dir / (stem + "_error.png"), heat);
    }
    write_png(dir / "grid.png", make_grid(r));
    write_text(dir / "convergence.svg", convergence_svg(r));
    const nlohmann::json report = comparison_report_json(r);
    write_text(dir / "report.json", report.dump(2) + "\n");
    write_text(dir / "report.html", make_html(r, report));
}

}  // namespace mist
