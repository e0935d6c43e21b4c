#pragma once
// File references inside scene documents (OBJ meshes) resolve relative to a base folder (the
// scene file's folder for the CLI, the configured scenes folder for the server) and never
// outside it: no absolute paths, no "..", no symbolic link that leads out.
#include <filesystem>
#include <optional>
#include <string>

namespace mist {

/// Resolves `reference` under `base`. Returns the path, or nullopt with `why` set
/// ("file not found: bunny.obj", "must be a relative path inside the scene folder").
std::optional<std::filesystem::path> resolve_scene_file(const std::filesystem::path& base,
                                                        const std::string& reference,
                                                        std::string& why);

}  // namespace mist
