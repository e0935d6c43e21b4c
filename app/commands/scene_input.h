#pragma once
// What render, validate and convert share: a scene file plus the settings layered over it.
#include <optional>
#include <string>
#include <vector>

#include "formats/scene_loader.h"

namespace mist::cli {

struct SceneInput {
    std::string scene;
    std::string settings_file;
    std::vector<std::string> assignments;  ///< --set key=value
    std::optional<int> spp;
    std::optional<uint64_t> seed;
};

struct ResolvedInput {
    LoadedScene loaded;
    RenderSettings settings;
};

/// Loads the scene and applies, in order: mist's defaults, the scene file's settings, the
/// settings file, --set, --spp / --seed. Throws InputError for any bad part.
ResolvedInput resolve_input(const SceneInput& in);

}  // namespace mist::cli
