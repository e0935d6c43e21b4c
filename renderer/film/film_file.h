#pragma once
// A film's exact state (count, mean, M2 per pixel, technique AOVs included) as bytes: in a small
// file for checkpoints (a job interrupted by a shutdown or a crash resumes from the passes it
// had completed), or in memory for a render farm's work units (a window of the image rendered
// over a range of samples, sent through a database and merged into the job's film).
//
// Layout (version 2), native byte order (x86-64 and arm64: little-endian; a big-endian reader
// refuses the bytes as another version) and no padding: a 48-byte header (magic "mistfilm",
// version, image width and height, window x0, y0, width and height, AOV flag 0 or 1, spp_done, a
// reserved zero), then the window's PixelStats (uint32 count, float mean[3], float m2[3]: 28 bytes)
// row-major from its origin, then the same for the NEE and BSDF AOVs when the flag is 1.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "renderer/film/film.h"

namespace mist {

struct FilmCheckpoint {
    Film film;
    uint32_t spp_done = 0;
    /// The image the film's window belongs to.
    int image_width = 0, image_height = 0;
};

/// The bytes of `film`, a window of an image_width x image_height image, holding `spp_done`
/// samples per pixel at most. Throws std::invalid_argument when the window does not lie inside
/// the image.
std::string encode_film(const Film& film, uint32_t spp_done, int image_width, int image_height);

/// The film that encode_film wrote. Throws std::runtime_error saying what is wrong: too short
/// (truncated), not a film (magic), another format version, a header whose sizes disagree
/// (window outside the image, bytes left over), or a pixel with more samples than spp_done.
FilmCheckpoint decode_film(std::string_view bytes);

/// Writes the whole-image film `film` (its window at the origin: the image is the window)
/// through a temporary file and a rename, so a crash never leaves a torn checkpoint. Throws
/// std::runtime_error when the file cannot be written, std::invalid_argument for a window film.
void save_film(const std::filesystem::path& path, const Film& film, uint32_t spp_done);

/// The whole-image film save_film wrote; nullopt when the file is missing, cannot be decoded
/// (decode_film) or holds another image size, a window, or other AOVs.
std::optional<FilmCheckpoint> load_film(const std::filesystem::path& path, int width, int height,
                                        bool technique_aovs);

}  // namespace mist
