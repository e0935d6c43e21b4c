#pragma once
// Reading an uploaded reference image into a Film, so that rendered and uploaded references are
// measured the same way.
#include <filesystem>

#include "renderer/film/film.h"

namespace mist {

/// Reads an EXR with R, G, B and optionally variance.R/G/B (variance of the mean) and samples.
/// The film's PixelStats reproduce those: count = samples (2 when variance is given without
/// samples, 1 without variance, i.e. variance 0), m2 = variance * n * (n - 1). Throws
/// InputError when the file cannot be read, lacks R, G, B, or is not `width` x `height`.
Film read_reference_exr(const std::filesystem::path& path, int width, int height);

}  // namespace mist
