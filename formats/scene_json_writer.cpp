// SceneDesc -> version-1 JSON document: the inverse of parse_scene_json (mist convert).
// Floats are written as the shortest decimal that reads back to the same float, so the
// round trip is exact.
#include <algorithm>
#include <set>

#include "formats/json_reader.h"
#include "formats/scene_json.h"

namespace mist {
namespace {

using nlohmann::json;

json num(float v) {
    return json_float(v);
}
json vec(Vec3f v) {
    return json::array({num(v.x), num(v.y), num(v.z)});
}
json rgb(Rgb c) {
    return json::array({num(c.r), num(c.g), num(c.b)});
}

bool is_identity(const Mat4& m) {
    const Mat4 id;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            if (m.m[i][j] != id.m[i][j]) return false;
    return true;
}

json matrix(const Mat4& m) {
    json rows = json::array();
    for (int i = 0; i < 4; ++i)
        rows.push_back({num(m.m[i][0]), num(m.m[i][1]), num(m.m[i][2]), num(m.m[i][3])});
    return rows;
}

/// Unique names: the material's own where it has one, else "material_<index>".
/// Unnamed ones get zero-padded numbers, so name order (the reader's order) is index order.
std::vector<std::string> material_names(const SceneDesc& scene) {
    std::vector<std::string> names;
    std::set<std::string> used;
    const size_t digits = std::to_string(scene.materials.size()).size();
    for (size_t i = 0; i < scene.materials.size(); ++i) {
        std::string number = std::to_string(i);
        number.insert(0, digits - number.size(), '0');
        std::string n =
            scene.materials[i].name.empty() ? "material_" + number : scene.materials[i].name;
        while (used.count(n)) n += "_" + std::to_string(i);
        used.insert(n);
        names.push_back(n);
    }
    return names;
}

json material_json(const MaterialDesc& m) {
    json j;
    j["type"] = m.brdf == BrdfKind::Ggx ? "ggx" : "phong";
    j["kd"] = rgb(m.diffuse);
    j["ks"] = rgb(m.specular);
    j["shininess"] = num(m.shininess);
    j["roughness"] = num(m.roughness);  // unused by phong, kept so conversions are lossless
    j["emission"] = rgb(m.emission);
    j["ambient"] = rgb(m.ambient);
    return j;
}

}  // namespace

json scene_to_json(const SceneDesc& scene, const RenderSettings* settings) {
    const std::vector<std::string> names = material_names(scene);
    json doc;
    doc["version"] = kSceneFormatVersion;
    const CameraDesc& c = scene.camera;
    doc["camera"] = {{"eye", vec(c.eye)}, {"look_at", vec(c.look_at)},
                     {"up", vec(c.up)},   {"fovy", num(c.fovy_degrees)},
                     {"width", c.width},  {"height", c.height}};
    if (!scene.output.empty()) doc["output"] = scene.output;
    json mats = json::object();
    for (size_t i = 0; i < scene.materials.size(); ++i)
        mats[names[i]] = material_json(scene.materials[i]);
    doc["materials"] = mats;

    json objects = json::array();
    for (const MeshDesc& m : scene.meshes) {
        json o = {{"type", "mesh"}};
        json verts = json::array(), tris = json::array();
        for (Vec3f v : m.positions) verts.push_back(vec(v));
        for (const auto& t : m.triangles) tris.push_back({t[0], t[1], t[2]});
        o["vertices"] = std::move(verts);
        if (!m.normals.empty()) {
            json normals = json::array();
            for (Vec3f n : m.normals) normals.push_back(vec(n));
            o["normals"] = std::move(normals);
        }
        o["triangles"] = std::move(tris);
        std::vector<uint32_t> palette;
        for (uint32_t id : m.triangle_materials)
            if (std::find(palette.begin(), palette.end(), id) == palette.end())
                palette.push_back(id);
        if (palette.size() == 1) {
            o["material"] = names[palette[0]];
        } else {
            json pal = json::array(), per = json::array();
            for (uint32_t id : palette) pal.push_back(names[id]);
            for (uint32_t id : m.triangle_materials)
                per.push_back(
                    size_t(std::find(palette.begin(), palette.end(), id) - palette.begin()));
            o["materials"] = std::move(pal);
            o["triangle_materials"] = std::move(per);
        }
        objects.push_back(std::move(o));
    }
    for (const SphereDesc& s : scene.spheres) {
        json o = {{"type", "sphere"},
                  {"center", vec(s.center)},
                  {"radius", num(s.radius)},
                  {"material", names[s.material]}};
        if (!is_identity(s.world_from_object))
            o["transform"] = json::array({{{"matrix", matrix(s.world_from_object)}}});
        objects.push_back(std::move(o));
    }
    doc["objects"] = std::move(objects);

    json lights = json::array();
    for (const QuadLightDesc& q : scene.quad_lights)
        lights.push_back({{"type", "quad"},
                          {"corner", vec(q.corner)},
                          {"edge_ab", vec(q.edge_ab)},
                          {"edge_ac", vec(q.edge_ac)},
                          {"radiance", rgb(q.radiance)}});
    for (const PointLightDesc& p : scene.point_lights)
        lights.push_back({{"type", "point"},
                          {"position", vec(p.position)},
                          {"intensity", rgb(p.intensity)},
                          {"attenuation", vec(p.attenuation)}});
    for (const DirectionalLightDesc& d : scene.directional_lights)
        lights.push_back({{"type", "directional"},
                          {"direction", vec(d.direction)},
                          {"radiance", rgb(d.radiance)}});
    doc["lights"] = std::move(lights);
    if (settings) doc["settings"] = settings_to_json(*settings);
    return doc;
}

}  // namespace mist
