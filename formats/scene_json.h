#pragma once
// mist's own JSON scene format (version 1), documented in formats/schema/scene.schema.json. The
// reader produces the same SceneDesc as the .test reader, so either feeds the renderer; the
// writer is its inverse, used by `mist convert`.
//
// Conventions: right-handed world space, lengths in scene units, angles in degrees, colours
// linear RGB. A transform is an array of steps applied to the object in the order listed
// ({"translate": [x,y,z]}, {"rotate": {"axis": [x,y,z], "degrees": d}}, {"scale": [x,y,z]},
// {"matrix": [[4 numbers] x 4]} row-major).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "formats/settings.h"
#include "renderer/scene/scene_desc.h"

namespace mist {

inline constexpr int kSceneFormatVersion = 1;

struct JsonScene {
    SceneDesc scene;
    /// The document's "settings" object, if any, as located assignments.
    std::vector<SettingAssignment> settings;
};

struct SceneJsonOptions {
    /// Folder that relative file references (OBJ meshes) resolve in; they may not leave it.
    std::filesystem::path base_dir = ".";
    /// Name used in messages about the document as a whole (a file name, "request body").
    std::string source = "scene";
};

/// Reads a parsed document. Throws InputError with every problem found, each located by JSON
/// pointer ("/materials/glass/roughness: must be >= 0").
JsonScene parse_scene_json(const nlohmann::json& doc, const SceneJsonOptions& options);

/// Parses text first (syntax errors are located "source:line:column").
JsonScene parse_scene_json_text(std::string_view text, const SceneJsonOptions& options);

/// Reads a file; references resolve relative to its folder.
JsonScene read_scene_json_file(const std::filesystem::path& path);

/// Writes `scene` (and `settings`, when given, as the "settings" object) as a version-1
/// document that parse_scene_json reads back to an equal SceneDesc, bit for bit. Materials are a
/// JSON object keyed by name, so the reader numbers them in name order (OBJ materials too);
/// unnamed materials are written as "material_<zero-padded index>" to keep their order. A
/// SceneDesc whose named materials are not in name order comes back reordered, every primitive
/// keeping its material.
nlohmann::json scene_to_json(const SceneDesc& scene, const RenderSettings* settings = nullptr);

/// Parses JSON text with located syntax errors; shared by every JSON input.
nlohmann::json parse_json_text(std::string_view text, const std::string& source);

}  // namespace mist
