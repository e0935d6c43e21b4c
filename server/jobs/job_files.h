#pragma once
// What a job leaves on disk, written so that a crash never leaves a torn file, and the hash
// that tells an Idempotency-Key replay from a different body.
#include <filesystem>
#include <string>

#include "renderer/film/film.h"

namespace mist::server {

/// 64-bit FNV-1a of a request body (SceneCache::content_hash), as 16 hex digits.
std::string body_hash_hex(const std::string& text);

/// Writes through a temporary name, flushes it, renames, and flushes the folder, so that a
/// reader never sees a half-written file and a crash or power loss after the job says
/// succeeded never leaves an empty or torn one. A failed write leaves no temporary behind.
void write_image_atomically(const std::filesystem::path& path, const Film& film, float gamma);

}  // namespace mist::server
