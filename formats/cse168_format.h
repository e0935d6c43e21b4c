#pragma once
// Reader for the CSE 168 course's `.test` scene format (hw1-hw4). Material and transform
// commands are state for the geometry that follows; transforms right-multiply (OpenGL style).
// Rendering commands (integrator, spp, ...) become SettingAssignments under mist's setting keys;
// settings the file does not give are filled in with the course's defaults (integrator
// raytracer, spp 1, max_depth 5, nee off, importance_sampling hemisphere, russian_roulette off,
// light_samples 1, light_stratify off, gamma 1, sampler centered), so a .test file renders as
// the course renders it. Errors carry file:line and the command; all are collected, then thrown.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "formats/settings.h"
#include "renderer/scene/scene_desc.h"

namespace mist {

struct Cse168Scene {
    SceneDesc scene;
    /// Settings in file order, course defaults first; apply with apply_settings().
    std::vector<SettingAssignment> settings;
};

/// Parses `.test` text; `file_name` is used in error locations only. Throws InputError.
Cse168Scene parse_cse168(std::string_view text, const std::string& file_name);

/// Reads and parses a `.test` file. Throws InputError (also when the file cannot be read).
Cse168Scene read_cse168_file(const std::filesystem::path& path);

}  // namespace mist
