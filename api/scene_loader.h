#pragma once
// Loads a scene file by its extension, for the CLI and the server: `.test` (the course format).
#include <filesystem>
#include <vector>

#include "api/settings.h"
#include "renderer/scene/scene_desc.h"

namespace mist {

struct LoadedScene {
    SceneDesc scene;
    std::vector<SettingAssignment> settings;  ///< from the file, in order
};

/// Throws InputError with a located message for unreadable, unknown or malformed files.
LoadedScene load_scene_file(const std::filesystem::path& path);

}  // namespace mist
