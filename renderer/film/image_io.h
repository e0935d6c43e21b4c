#pragma once
// Image files through OpenImageIO, chosen by extension:
//  - .exr: float32, linear. Channels R, G, B (mean), variance.R/G/B (variance of the pixel
//    estimate, i.e. sample variance / n), samples (valid sample count), and with technique AOVs
//    nee.R/G/B and bsdf.R/G/B (MIS-weighted contributions).
//  - .png: 8-bit, value = truncate(255 * clamp(mean^(1/gamma), 0, 1)), as the course does.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "renderer/film/film.h"

namespace mist {

/// Writes `film` to `path` (a window film as an image of the window's size); throws
/// std::runtime_error naming the path on failure or on an unsupported extension.
void write_image(const std::filesystem::path& path, const Film& film, float gamma);

/// 8-bit tone mapping of one channel value, the course's: truncate(255 * clamp(v^(1/g), 0, 1)).
inline unsigned char to_8bit(float v, float gamma) {
    if (!(v > 0)) return 0;
    const float t = std::pow(v, 1.0f / gamma);
    return static_cast<unsigned char>(255.0f * std::min(t, 1.0f));
}

/// A decoded image: `channels` interleaved floats per pixel (8-bit files scaled to [0,1]).
struct ImageData {
    int width = 0, height = 0, channels = 0;
    std::vector<std::string> channel_names;
    std::vector<float> pixels;

    float at(int x, int y, int c) const { return pixels[(size_t(y) * width + x) * channels + c]; }
    int channel_index(const std::string& name) const;
};

/// Reads any image OIIO can read; throws std::runtime_error on failure.
ImageData read_image(const std::filesystem::path& path);

}  // namespace mist
