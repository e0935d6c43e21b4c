#include "renderer/film/film.h"

#include "renderer/util/check.h"

namespace mist {

Film::Film(int width, int height, bool technique_aovs)
    : m_width(width), m_height(height), m_pixels(size_t(width) * size_t(height)) {
    MIST_CHECK(width > 0 && height > 0);
    if (technique_aovs) {
        m_nee.resize(m_pixels.size());
        m_bsdf.resize(m_pixels.size());
    }
}

void Film::merge(const Film& other) {
    MIST_CHECK(other.m_width == m_width && other.m_height == m_height);
    for (size_t i = 0; i < m_pixels.size(); ++i) m_pixels[i].merge(other.m_pixels[i]);
    if (has_technique_aovs() && other.has_technique_aovs()) {
        for (size_t i = 0; i < m_nee.size(); ++i) {
            m_nee[i].merge(other.m_nee[i]);
            m_bsdf[i].merge(other.m_bsdf[i]);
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
