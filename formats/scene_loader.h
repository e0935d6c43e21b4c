#pragma once
// Loads scene and settings files by extension, for the CLI and the server: `.test` (the course
// format) and `.json` (mist's format, formats/scene_json.h).
#include <filesystem>
#include <vector>

#include "formats/settings.h"
#include "renderer/scene/scene_desc.h"

namespace mist {

struct LoadedScene {
    SceneDesc scene;
    std::vector<SettingAssignment> settings;  ///< from the file, in order
};

/// Throws InputError with located messages for unreadable, unknown or malformed files.
LoadedScene load_scene_file(const std::filesystem::path& path);

/// A JSON settings file: one object of settings (the same keys as --set), or a document with a
/// "settings" object. Throws InputError located by "file: /pointer".
std::vector<SettingAssignment> load_settings_file(const std::filesystem::path& path);

}  // namespace mist
