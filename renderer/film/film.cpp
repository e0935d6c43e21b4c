#include "renderer/film/film.h"

#include <stdexcept>
#include <string>

namespace mist {
namespace {

std::string describe(const PixelRect& r) {
    return "[" + std::to_string(r.x0) + ", " + std::to_string(r.x1) + ") x [" +
           std::to_string(r.y0) + ", " + std::to_string(r.y1) + ")";
}

}  // namespace

Film::Film(int width, int height, bool technique_aovs)
    : Film(PixelRect{0, 0, width, height}, technique_aovs) {}

Film::Film(PixelRect window, bool technique_aovs) : m_window(window) {
    if (window.empty() || window.x0 < 0 || window.y0 < 0)
        throw std::invalid_argument("film window " + describe(window) +
                                    " is empty or starts left of or above the image");
    m_pixels.resize(window.pixel_count());
    if (technique_aovs) {
        m_nee.resize(m_pixels.size());
        m_bsdf.resize(m_pixels.size());
    }
}

void Film::merge(const Film& other) {
    MIST_CHECK(other.m_window == m_window);
    for (size_t i = 0; i < m_pixels.size(); ++i) m_pixels[i].merge(other.m_pixels[i]);
    if (has_technique_aovs() && other.has_technique_aovs()) {
        for (size_t i = 0; i < m_nee.size(); ++i) {
            m_nee[i].merge(other.m_nee[i]);
            m_bsdf[i].merge(other.m_bsdf[i]);
        }
    }
}

void Film::merge_window(const Film& part) {
    if (!m_window.contains(part.m_window) || part.m_window.empty())
        throw std::invalid_argument("film window " + describe(part.m_window) +
                                    " does not lie inside " + describe(m_window));
    if (part.has_technique_aovs() != has_technique_aovs())
        throw std::invalid_argument(std::string("film window ") + describe(part.m_window) +
                                    (part.has_technique_aovs() ? " has" : " has no") +
                                    " technique AOVs and the film it merges into " +
                                    (has_technique_aovs() ? "has" : "has not"));
    const PixelRect& w = part.m_window;
    for (int y = w.y0; y < w.y1; ++y)
        for (int x = w.x0; x < w.x1; ++x) {
            const size_t i = index(x, y), j = part.index(x, y);
            m_pixels[i].merge(part.m_pixels[j]);
            if (has_technique_aovs()) {
                m_nee[i].merge(part.m_nee[j]);
                m_bsdf[i].merge(part.m_bsdf[j]);
            }
        }
}

double Film::mean_variance() const {
    if (m_pixels.empty()) return 0;
    double sum = 0;
    for (const PixelStats& p : m_pixels) {
        const Rgb v = p.variance_of_mean();
        sum += double(v.r) + double(v.g) + double(v.b);
    }
    return sum / (3.0 * double(m_pixels.size()));
}

double Film::mean_relative_variance() const {
    if (m_pixels.empty()) return 0;
    double sum = 0;
    for (const PixelStats& p : m_pixels) {
        const Rgb v = p.variance_of_mean();
        for (int c = 0; c < 3; ++c) sum += double(v[c]) / (double(p.mean[c]) * p.mean[c] + 1e-2);
    }
    return sum / (3.0 * double(m_pixels.size()));
}

}  // namespace mist
