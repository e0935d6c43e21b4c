#include "formats/obj_mesh.h"

#include <tiny_obj_loader.h>

#include <map>
#include <stdexcept>
#include <utility>

namespace mist {

ObjMesh load_obj_mesh(const std::filesystem::path& path) {
    tinyobj::ObjReaderConfig config;
    config.triangulate = true;
    config.vertex_color = false;
    config.mtl_search_path = path.parent_path().string();
    tinyobj::ObjReader reader;
    if (!reader.ParseFromFile(path.string(), config)) {
        std::string msg = reader.Error();
        while (!msg.empty() && (msg.back() == '\n' || msg.back() == '\r')) msg.pop_back();
        throw std::runtime_error(msg.empty() ? "cannot parse OBJ file" : msg);
    }
    // tinyobjloader drops a polygon with a bad index and only warns: that is an error here.
    if (reader.Warning().find("invalid vertex index") != std::string::npos)
        throw std::runtime_error("face refers to a missing vertex");
    const tinyobj::attrib_t& attrib = reader.GetAttrib();
    ObjMesh out;
    for (const tinyobj::material_t& m : reader.GetMaterials()) {
        MaterialDesc d;
        d.name = m.name;
        d.diffuse = {m.diffuse[0], m.diffuse[1], m.diffuse[2]};
        d.specular = {m.specular[0], m.specular[1], m.specular[2]};
        d.emission = {m.emission[0], m.emission[1], m.emission[2]};
        d.shininess = m.shininess > 0 ? m.shininess : 1.0f;
        d.ambient = {0, 0, 0};
        out.materials.push_back(d);
    }

    const bool any_normals = !attrib.normals.empty();
    std::map<std::pair<int, int>, uint32_t> vertex_ids;  // (position, normal) -> vertex
    MeshDesc& mesh = out.mesh;
    bool missing_normal = false;
    for (const tinyobj::shape_t& shape : reader.GetShapes()) {
        const auto& idx = shape.mesh.indices;
        for (size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f) {
            if (shape.mesh.num_face_vertices[f] != 3)
                throw std::runtime_error("face is not a triangle");
            std::array<uint32_t, 3> tri{};
            for (int k = 0; k < 3; ++k) {
                const tinyobj::index_t i = idx[3 * f + size_t(k)];
                if (i.vertex_index < 0 || size_t(3 * i.vertex_index + 2) >= attrib.vertices.size())
                    throw std::runtime_error("face refers to a missing vertex");
                const int n = any_normals ? i.normal_index : -1;
                if (any_normals && n < 0) missing_normal = true;
                const auto key = std::make_pair(i.vertex_index, n);
                auto it = vertex_ids.find(key);
                if (it == vertex_ids.end()) {
                    it = vertex_ids.emplace(key, uint32_t(mesh.positions.size())).first;
                    const float* p = &attrib.vertices[3 * size_t(i.vertex_index)];
                    mesh.positions.push_back({p[0], p[1], p[2]});
                    if (n >= 0) {
                        if (size_t(3 * n + 2) >= attrib.normals.size())
                            throw std::runtime_error("face refers to a missing normal");
                        const float* q = &attrib.normals[3 * size_t(n)];
                        mesh.normals.push_back({q[0], q[1], q[2]});
                    } else if (any_normals) {
                        mesh.normals.push_back({0, 0, 0});  // replaced below
                    }
                }
                tri[size_t(k)] = it->second;
            }
            mesh.triangles.push_back(tri);
            const int mat = f < shape.mesh.material_ids.size() ? shape.mesh.material_ids[f] : -1;
            mesh.triangle_materials.push_back(mat >= 0 && size_t(mat) < out.materials.size()
                                                  ? uint32_t(mat)
                                                  : ObjMesh::kNoMaterial);
        }
    }
    // Normals for only some faces: shade every face flat rather than mix conventions.
    if (missing_normal) mesh.normals.clear();
    if (mesh.triangles.empty()) throw std::runtime_error("OBJ file has no faces");
    return out;
}

}  // namespace mist
