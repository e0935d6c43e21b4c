#pragma once
// Wavefront OBJ meshes through tinyobjloader: positions, per-vertex normals where present
// (vertices with different normals are split), polygons triangulated (by tinyobjloader), and the
// MTL file's materials (Kd -> kd, Ks -> ks, Ns -> shininess, Ke -> emission; "phong" when Ks is
// non-black, else "diffuse").
#include <filesystem>
#include <string>
#include <vector>

#include "renderer/scene/scene_desc.h"

namespace mist {

struct ObjMesh {
    MeshDesc mesh;  ///< object space; triangle_materials index `materials`, or kNoMaterial
    std::vector<MaterialDesc> materials;
    static constexpr uint32_t kNoMaterial = 0xffffffffu;
};

/// Loads `path`. Throws std::runtime_error with tinyobjloader's message on failure.
ObjMesh load_obj_mesh(const std::filesystem::path& path);

}  // namespace mist
