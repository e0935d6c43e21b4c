#pragma once
// A film's exact state (count, mean, M2 per pixel, technique AOVs included) in a small binary
// file, for checkpoints: a job interrupted by a shutdown or a crash resumes from the passes it
// had completed. Native byte order; the header carries a magic, a version and the size.
#include <cstdint>
#include <filesystem>
#include <optional>

#include "renderer/film/film.h"

namespace mist {

/// Writes through a temporary file and a rename, so a crash never leaves a torn checkpoint.
/// Throws std::runtime_error when the file cannot be written.
void save_film(const std::filesystem::path& path, const Film& film, uint32_t spp_done);

struct FilmCheckpoint {
    Film film;
    uint32_t spp_done = 0;
};

/// nullopt when the file is missing, truncated, of another version or another size.
std::optional<FilmCheckpoint> load_film(const std::filesystem::path& path, int width, int height,
                                        bool technique_aovs);

}  // namespace mist
