#include "formats/scene_json.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "formats/json_reader.h"
#include "formats/obj_mesh.h"
#include "formats/scene_files.h"
#include "renderer/scene/scene_checks.h"

namespace mist {
namespace {

using nlohmann::json;

constexpr int kMaxImageSize = 16384;
constexpr size_t kMaxNesting = 256;

/// The first byte offset outside JSON strings at which `hit(i)` holds; string contents
/// (escapes included) and the quotes themselves are skipped.
template <class Hit>
std::optional<size_t> find_outside_strings(std::string_view text, Hit&& hit) {
    bool in_string = false;
    for (size_t i = 0; i < text.size(); ++i) {
        const char c = text[i];
        if (in_string) {
            if (c == '\\')
                ++i;
            else if (c == '"')
                in_string = false;
        } else if (c == '"') {
            in_string = true;
        } else if (hit(i)) {
            return i;
        }
    }
    return std::nullopt;
}

/// Rejects documents nested deeper than kMaxNesting before the recursive parser sees them.
std::optional<size_t> find_excess_nesting(std::string_view text) {
    size_t depth = 0;
    return find_outside_strings(text, [&](size_t i) {
        const char c = text[i];
        if (c == '[' || c == '{') return ++depth > kMaxNesting;
        if ((c == ']' || c == '}') && depth > 0) --depth;
        return false;
    });
}

/// Byte offset of the first number literal equal to `token` outside strings, if any.
std::optional<size_t> find_number_literal(std::string_view text, std::string_view token) {
    const auto is_number_char = [](char c) {
        return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.' || c == 'e' || c == 'E';
    };
    return find_outside_strings(text, [&](size_t i) {
        return text.substr(i, token.size()) == token && (i == 0 || !is_number_char(text[i - 1])) &&
               (i + token.size() == text.size() || !is_number_char(text[i + token.size()]));
    });
}

std::string line_col(std::string_view text, size_t byte) {
    size_t line = 1, col = 1;
    for (size_t i = 0; i < byte && i < text.size(); ++i) {
        if (text[i] == '\n')
            ++line, col = 1;
        else
            ++col;
    }
    return std::to_string(line) + ":" + std::to_string(col);
}

/// Applies transform steps in the order listed, so M = S_n * ... * S_1.
std::optional<Mat4> read_transform(JsonReader& r, const json& obj, const std::string& ptr) {
    const auto it = obj.find("transform");
    if (it == obj.end()) return Mat4{};
    const std::string tp = JsonReader::child(ptr, "transform");
    if (!it->is_array()) {
        r.error(
            tp,
            "must be an array of steps ({\"translate\"}, {\"rotate\"}, {\"scale\"}, {\"matrix\"})");
        return std::nullopt;
    }
    Mat4 m;
    bool ok = true;
    for (size_t i = 0; i < it->size(); ++i) {
        const json& step = (*it)[i];
        const std::string sp = JsonReader::child(tp, i);
        if (!step.is_object() || step.size() != 1) {
            r.error(sp, "must be an object with one key: translate, rotate, scale or matrix");
            ok = false;
            continue;
        }
        const std::string kind = step.begin().key();
        if (!r.check_object(step, sp, {"translate", "rotate", "scale", "matrix"})) {
            ok = false;
            continue;
        }
        if (kind == "translate") {
            const auto t = r.vec3(step, sp, "translate");
            if (t) m = Mat4::translate(*t) * m;
            ok = ok && t.has_value();
        } else if (kind == "scale") {
            const auto s = r.vec3(step, sp, "scale");
            if (s && (s->x == 0 || s->y == 0 || s->z == 0)) {
                r.error(JsonReader::child(sp, "scale"), "scale factors must be non-zero");
                ok = false;
            } else if (s) {
                m = Mat4::scale(*s) * m;
            }
            ok = ok && s.has_value();
        } else if (kind == "rotate") {
            const std::string rp = JsonReader::child(sp, "rotate");
            const json& rot = step.at("rotate");
            if (!r.check_object(rot, rp, {"axis", "degrees"}, {"axis", "degrees"})) {
                ok = false;
                continue;
            }
            const auto axis = r.vec3(rot, rp, "axis");
            const auto deg = r.number(rot, rp, "degrees", -FLT_MAX, FLT_MAX);
            if (axis && !(length(*axis) > 0)) {
                r.error(JsonReader::child(rp, "axis"), "rotation axis must be non-zero");
                ok = false;
            } else if (axis && deg) {
                m = Mat4::rotate(*axis, *deg) * m;
            }
            ok = ok && axis && deg;
        } else if (kind == "matrix") {
            const std::string mp = JsonReader::child(sp, "matrix");
            const json& rows = step.at("matrix");
            if (!rows.is_array() || rows.size() != 4) {
                r.error(mp, "must be 4 rows of 4 numbers (row-major)");
                ok = false;
                continue;
            }
            Mat4 mm;
            for (size_t row = 0; row < 4; ++row) {
                const std::string rowp = JsonReader::child(mp, row);
                if (!rows[row].is_array() || rows[row].size() != 4) {
                    r.error(rowp, "must be an array of 4 numbers");
                    ok = false;
                    continue;
                }
                for (size_t col = 0; col < 4; ++col) {
                    const auto v = r.as_number(rows[row][col], JsonReader::child(rowp, col),
                                               -FLT_MAX, FLT_MAX);
                    if (v) mm.m[row][col] = *v;
                    ok = ok && v.has_value();
                }
            }
            if (ok && (mm.m[3][0] != 0 || mm.m[3][1] != 0 || mm.m[3][2] != 0 || mm.m[3][3] != 1)) {
                r.error(mp, "last row must be [0, 0, 0, 1] (affine transforms only)");
                ok = false;
            }
            m = mm * m;
        } else {
            ok = false;  // unknown step: check_object reported it
        }
    }
    Mat4 inv;
    if (ok && !invert_affine(m, inv)) {
        r.error(tp, "transform is singular or not finite");
        ok = false;
    }
    return ok ? std::optional<Mat4>(m) : std::nullopt;
}

class SceneReader {
  public:
    SceneReader(const SceneJsonOptions& options, std::vector<Diagnostic>& errors)
        : m_options(options), m_r(errors) {}

    JsonScene read(const json& doc) {
        JsonScene out;
        if (!m_r.check_object(doc, "",
                              {"$schema", "version", "camera", "output", "materials", "objects",
                               "lights", "settings"},
                              {"version", "camera"}))
            return out;
        if (const auto v = m_r.integer(doc, "", "version", 0, 1 << 30);
            v && *v != kSceneFormatVersion)
            m_r.error("/version", "unsupported version " + std::to_string(*v) +
                                      " (this mist reads version " +
                                      std::to_string(kSceneFormatVersion) + ")");
        if (doc.contains("$schema") && !doc["$schema"].is_string())
            m_r.error("/$schema", "must be a string");
        if (doc.contains("camera")) read_camera(doc["camera"], out.scene.camera);
        if (auto o = m_r.string(doc, "", "output")) out.scene.output = *o;
        if (doc.contains("materials")) read_materials(doc["materials"], out.scene);
        if (doc.contains("objects")) read_objects(doc["objects"], out.scene);
        if (doc.contains("lights")) read_lights(doc["lights"], out.scene);
        if (doc.contains("settings")) {
            std::vector<Diagnostic> errors;
            out.settings = settings_from_json(doc["settings"], "/settings", errors);
            for (auto& e : errors) m_r.error(e.location, e.message);
        }
        sort_materials_by_name(out.scene);
        out.scene.location.file = m_options.source;
        return out;
    }

    /// A JSON object has no order, so materials are numbered in name order, OBJ materials
    /// included; the writer names unnamed materials so that this order is the original one.
    static void sort_materials_by_name(SceneDesc& scene) {
        std::vector<uint32_t> order(scene.materials.size());
        for (uint32_t i = 0; i < order.size(); ++i) order[i] = i;
        std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
            return scene.materials[a].name < scene.materials[b].name;
        });
        std::vector<uint32_t> new_index(order.size());
        std::vector<MaterialDesc> sorted;
        for (uint32_t i = 0; i < order.size(); ++i) {
            new_index[order[i]] = i;
            sorted.push_back(std::move(scene.materials[order[i]]));
        }
        scene.materials = std::move(sorted);
        for (MeshDesc& m : scene.meshes)
            for (uint32_t& t : m.triangle_materials) t = new_index[t];
        for (SphereDesc& s : scene.spheres) s.material = new_index[s.material];
    }

  private:
    void read_camera(const json& c, CameraDesc& cam) {
        const std::string p = "/camera";
        if (!m_r.check_object(c, p, {"eye", "look_at", "up", "fovy", "width", "height"},
                              {"eye", "look_at", "fovy", "width", "height"}))
            return;
        const auto eye = m_r.vec3(c, p, "eye"), at = m_r.vec3(c, p, "look_at"),
                   up = m_r.vec3(c, p, "up");
        if (eye) cam.eye = *eye;
        if (at) cam.look_at = *at;
        if (up) cam.up = *up;
        if (auto f = m_r.number(c, p, "fovy", 0, 180)) {
            if (*f <= 0 || *f >= 180) m_r.error(p + "/fovy", "must be in (0, 180) degrees");
            cam.fovy_degrees = *f;
        }
        if (auto w = m_r.integer(c, p, "width", 1, kMaxImageSize)) cam.width = int(*w);
        if (auto h = m_r.integer(c, p, "height", 1, kMaxImageSize)) cam.height = int(*h);
        if (eye && at) {
            const Vec3f view = *at - *eye;
            if (!(length(view) > 0))
                m_r.error(p + "/look_at", "must differ from eye");
            else if (const char* why = camera_problem(cam))
                m_r.error(p, why);
            else if (!(length(cross(view, cam.up)) > 1e-6f * length(view) * length(cam.up)))
                m_r.error(p + "/up", "must not be parallel to the view direction");
        }
    }

    void read_materials(const json& mats, SceneDesc& scene) {
        if (!mats.is_object()) {
            m_r.error("/materials", "must be an object mapping names to materials");
            return;
        }
        for (const auto& [name, m] : mats.items()) {
            const std::string p = JsonReader::child("/materials", name);
            MaterialDesc d;
            d.name = name;
            d.ambient = {0, 0, 0};
            if (!m.is_object()) {
                m_r.error(p, "must be an object");
                continue;
            }
            const auto type = m_r.string(m, p, "type", true);
            if (!type) continue;
            if (*type == "diffuse") {
                m_r.check_object(m, p, {"type", "kd", "emission", "ambient"});
            } else if (*type == "phong") {
                m_r.check_object(
                    m, p, {"type", "kd", "ks", "shininess", "roughness", "emission", "ambient"});
            } else if (*type == "ggx") {
                d.brdf = BrdfKind::Ggx;
                m_r.check_object(
                    m, p, {"type", "kd", "ks", "roughness", "shininess", "emission", "ambient"});
            } else {
                m_r.error(p + "/type", "must be one of diffuse, phong, ggx; got '" + *type + "'");
                continue;
            }
            if (auto v = m_r.rgb(m, p, "kd")) d.diffuse = *v;
            if (auto v = m_r.rgb(m, p, "ks")) d.specular = *v;
            if (auto v = m_r.rgb(m, p, "emission")) d.emission = *v;
            if (auto v = m_r.rgb(m, p, "ambient")) d.ambient = *v;
            if (auto v = m_r.number(m, p, "shininess", 0, FLT_MAX)) d.shininess = *v;
            if (auto v = m_r.number(m, p, "roughness", 0, FLT_MAX)) d.roughness = *v;
            m_material_ids[name] = uint32_t(scene.materials.size());
            scene.materials.push_back(d);
        }
    }

    std::optional<uint32_t> lookup_material(const std::string& name, const std::string& pointer) {
        const auto it = m_material_ids.find(name);
        if (it != m_material_ids.end()) return it->second;
        std::vector<std::string> names;
        for (const auto& [n, id] : m_material_ids) names.push_back(n);
        std::string msg = "unknown material '" + name + "'";
        if (auto near = closest_name(name, names)) msg += "; did you mean '" + *near + "'?";
        m_r.error(pointer, msg);
        return std::nullopt;
    }

    std::optional<uint32_t> material_ref(const json& obj, const std::string& p, const char* key,
                                         bool required) {
        const auto name = m_r.string(obj, p, key, required);
        return name ? lookup_material(*name, JsonReader::child(p, key)) : std::nullopt;
    }

    void read_objects(const json& objects, SceneDesc& scene) {
        if (!objects.is_array()) {
            m_r.error("/objects", "must be an array");
            return;
        }
        for (size_t i = 0; i < objects.size(); ++i) {
            const json& o = objects[i];
            const std::string p = JsonReader::child("/objects", i);
            if (!o.is_object()) {
                m_r.error(p, "must be an object");
                continue;
            }
            const auto type = m_r.string(o, p, "type", true);
            if (!type) continue;
            if (*type == "sphere")
                read_sphere(o, p, scene);
            else if (*type == "mesh")
                read_mesh(o, p, scene);
            else if (*type == "obj")
                read_obj(o, p, scene);
            else if (*type == "quad")
                read_quad_object(o, p, scene);
            else
                m_r.error(p + "/type",
                          "must be one of sphere, mesh, obj, quad; got '" + *type + "'");
        }
    }

    void read_sphere(const json& o, const std::string& p, SceneDesc& scene) {
        m_r.check_object(o, p, {"type", "center", "radius", "material", "transform"},
                         {"center", "radius", "material"});
        SphereDesc s;
        const auto c = m_r.vec3(o, p, "center", false);
        const auto rad = m_r.number(o, p, "radius", 0, FLT_MAX);
        if (rad && *rad <= 0) m_r.error(p + "/radius", "must be > 0");
        const auto mat = material_ref(o, p, "material", false);
        const auto t = read_transform(m_r, o, p);
        if (!c || !rad || !mat || !t) return;
        s.center = *c;
        s.radius = *rad;
        s.material = *mat;
        s.world_from_object = *t;
        s.location.file = p;
        if (const char* why = sphere_problem(s)) return m_r.error(p, why);
        scene.spheres.push_back(s);
    }

    /// Transforms an object-space mesh to world space and appends it.
    void add_mesh(MeshDesc mesh, const Mat4& m, const std::string& p, SceneDesc& scene) {
        Mat4 inv;
        invert_affine(m, inv);
        for (Vec3f& v : mesh.positions) {
            v = m.apply_point(v);
            if (const char* why = vertex_problem(v)) return m_r.error(p, why);
        }
        for (Vec3f& n : mesh.normals) {
            const Vec3f w = inv.apply_transpose_vector(n);
            // Only renormalise what is not unit already: normalising a unit float vector again
            // moves a third of them by an ulp, and round trips should be exact.
            const float len = length(w);
            n = std::abs(len - 1.0f) > 1e-6f ? w / len : w;
        }
        mesh.location.file = p;
        scene.meshes.push_back(std::move(mesh));
    }

    void read_mesh(const json& o, const std::string& p, SceneDesc& scene) {
        m_r.check_object(o, p,
                         {"type", "vertices", "normals", "triangles", "material", "materials",
                          "triangle_materials", "transform"},
                         {"vertices", "triangles"});
        const size_t errors_before = m_r.error_count();
        MeshDesc mesh;
        read_vec3_array(o, p, "vertices", mesh.positions);
        if (o.contains("normals")) {
            read_vec3_array(o, p, "normals", mesh.normals);
            for (size_t k = 0; k < mesh.normals.size(); ++k)
                if (!(length(mesh.normals[k]) > 0)) {
                    m_r.error(JsonReader::child(p + "/normals", k), "must be non-zero");
                    break;
                }
            if (mesh.normals.size() != mesh.positions.size())
                m_r.error(p + "/normals", "must have one normal per vertex (" +
                                              std::to_string(mesh.positions.size()) + ")");
        }
        read_triangles(o, p, mesh);
        if (mesh.positions.empty()) m_r.error(p + "/vertices", "must not be empty");
        if (mesh.triangles.empty()) m_r.error(p + "/triangles", "must not be empty");
        // One material for the mesh, or a palette plus one palette index per triangle.
        if (o.contains("materials") || o.contains("triangle_materials")) {
            if (o.contains("material"))
                m_r.error(p + "/material",
                          "give either material or materials + triangle_materials");
            std::vector<uint32_t> palette;
            if (const auto it = o.find("materials"); it != o.end() && it->is_array()) {
                for (size_t k = 0; k < it->size(); ++k) {
                    const std::string ep = JsonReader::child(p + "/materials", k);
                    const json& name = (*it)[k];
                    std::optional<uint32_t> id;
                    if (name.is_string())
                        id = lookup_material(name.get<std::string>(), ep);
                    else
                        m_r.error(ep, "must be a material name");
                    palette.push_back(id.value_or(0));
                }
            } else {
                m_r.error(p + "/materials", "must be an array of material names");
            }
            const auto tm = o.find("triangle_materials");
            if (tm == o.end() || !tm->is_array() || tm->size() != mesh.triangles.size()) {
                m_r.error(p + "/triangle_materials",
                          "must hold one index into materials per triangle");
            } else {
                for (size_t k = 0; k < tm->size(); ++k) {
                    const json& v = (*tm)[k];
                    if (!v.is_number_integer() || v.get<int64_t>() < 0 ||
                        uint64_t(v.get<int64_t>()) >= palette.size()) {
                        m_r.error(JsonReader::child(p + "/triangle_materials", k),
                                  "must be an index into materials (0.." +
                                      std::to_string(int64_t(palette.size()) - 1) + ")");
                        break;
                    }
                    mesh.triangle_materials.push_back(palette[v.get<size_t>()]);
                }
            }
        } else {
            const auto mat = material_ref(o, p, "material", true);
            mesh.triangle_materials.assign(mesh.triangles.size(), mat.value_or(0));
        }
        const auto t = read_transform(m_r, o, p);
        if (m_r.error_count() == errors_before && t) add_mesh(std::move(mesh), *t, p, scene);
    }

    void read_obj(const json& o, const std::string& p, SceneDesc& scene) {
        m_r.check_object(o, p, {"type", "file", "material", "obj_materials", "transform"},
                         {"file"});
        const size_t errors_before = m_r.error_count();
        const auto file = m_r.string(o, p, "file", false);
        const auto fallback =
            o.contains("material") ? material_ref(o, p, "material", true) : std::nullopt;
        const bool use_obj_materials = m_r.boolean(o, p, "obj_materials").value_or(true);
        const auto t = read_transform(m_r, o, p);
        if (!file || m_r.error_count() != errors_before || !t) return;
        std::string why;
        const auto path = resolve_scene_file(m_options.base_dir, *file, why);
        if (!path) {
            m_r.error(p + "/file", why);
            return;
        }
        ObjMesh obj;
        try {
            obj = load_obj_mesh(*path);
        } catch (const std::exception& e) {
            m_r.error(p + "/file", *file + ": " + e.what());
            return;
        }
        // OBJ materials join the scene's list, named "<file>:<name>".
        std::vector<uint32_t> ids;
        for (MaterialDesc& m : obj.materials) {
            m.name = *file + ":" + m.name;
            ids.push_back(uint32_t(scene.materials.size()));
            scene.materials.push_back(m);
        }
        for (uint32_t& tm : obj.mesh.triangle_materials) {
            if (use_obj_materials && tm != ObjMesh::kNoMaterial) {
                tm = ids[tm];
            } else if (fallback) {
                tm = *fallback;
            } else {
                m_r.error(p + "/material",
                          "is required: " + *file + " has faces without a material");
                return;
            }
        }
        add_mesh(std::move(obj.mesh), *t, p, scene);
    }

    void read_quad_object(const json& o, const std::string& p, SceneDesc& scene) {
        m_r.check_object(o, p, {"type", "corner", "edge_ab", "edge_ac", "material", "transform"},
                         {"corner", "edge_ab", "edge_ac", "material"});
        const auto a = m_r.vec3(o, p, "corner"), ab = m_r.vec3(o, p, "edge_ab"),
                   ac = m_r.vec3(o, p, "edge_ac");
        const auto mat = material_ref(o, p, "material", false);
        const auto t = read_transform(m_r, o, p);
        if (!a || !ab || !ac || !mat || !t) return;
        if (!(length(cross(*ab, *ac)) > 0)) {
            m_r.error(p + "/edge_ac", "edges must not be parallel or zero");
            return;
        }
        MeshDesc mesh;
        mesh.positions = {*a, *a + *ab, *a + *ab + *ac, *a + *ac};
        mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
        mesh.triangle_materials = {*mat, *mat};
        add_mesh(std::move(mesh), *t, p, scene);
    }

    void read_vec3_array(const json& o, const std::string& p, const char* key,
                         std::vector<Vec3f>& out) {
        const auto it = o.find(key);
        if (it == o.end()) return;
        const std::string ap = JsonReader::child(p, key);
        if (!it->is_array()) {
            m_r.error(ap, "must be an array of [x, y, z] arrays");
            return;
        }
        out.reserve(it->size());
        for (size_t i = 0; i < it->size(); ++i) {
            const auto v = m_r.as_vec3((*it)[i], JsonReader::child(ap, i));
            if (!v) return;  // one located error per array is enough
            out.push_back(*v);
        }
    }

    void read_triangles(const json& o, const std::string& p, MeshDesc& mesh) {
        const auto it = o.find("triangles");
        if (it == o.end()) return;
        const std::string ap = p + "/triangles";
        if (!it->is_array()) {
            m_r.error(ap, "must be an array of [i, j, k] vertex index arrays");
            return;
        }
        const size_t n = mesh.positions.size();
        for (size_t i = 0; i < it->size(); ++i) {
            const json& t = (*it)[i];
            const std::string tp = JsonReader::child(ap, i);
            if (!t.is_array() || t.size() != 3) {
                m_r.error(tp, "must be an array of 3 vertex indices");
                return;
            }
            std::array<uint32_t, 3> tri{};
            for (size_t k = 0; k < 3; ++k) {
                if (!t[k].is_number_integer() || t[k].get<int64_t>() < 0 ||
                    uint64_t(t[k].get<int64_t>()) >= n) {
                    m_r.error(JsonReader::child(tp, k), "index " + t[k].dump() + " out of range (" +
                                                            std::to_string(n) + " vertices)");
                    return;
                }
                tri[k] = t[k].get<uint32_t>();
            }
            mesh.triangles.push_back(tri);
        }
    }

    void read_lights(const json& lights, SceneDesc& scene) {
        if (!lights.is_array()) {
            m_r.error("/lights", "must be an array");
            return;
        }
        for (size_t i = 0; i < lights.size(); ++i) {
            const json& l = lights[i];
            const std::string p = JsonReader::child("/lights", i);
            if (!l.is_object()) {
                m_r.error(p, "must be an object");
                continue;
            }
            const auto type = m_r.string(l, p, "type", true);
            if (!type) continue;
            if (*type == "quad") {
                m_r.check_object(l, p, {"type", "corner", "edge_ab", "edge_ac", "radiance"},
                                 {"corner", "edge_ab", "edge_ac", "radiance"});
                const auto a = m_r.vec3(l, p, "corner"), ab = m_r.vec3(l, p, "edge_ab"),
                           ac = m_r.vec3(l, p, "edge_ac");
                const auto le = m_r.rgb(l, p, "radiance");
                if (!a || !ab || !ac || !le) continue;
                if (!(length(cross(*ab, *ac)) > 0)) {
                    m_r.error(p + "/edge_ac", "edges must not be parallel or zero");
                    continue;
                }
                const QuadLightDesc q{*a, *ab, *ac, *le, {p, 0}};
                if (const char* why = quad_light_problem(q)) {
                    m_r.error(p, why);
                    continue;
                }
                scene.quad_lights.push_back(q);
            } else if (*type == "point") {
                m_r.check_object(l, p, {"type", "position", "intensity", "attenuation"},
                                 {"position", "intensity"});
                const auto pos = m_r.vec3(l, p, "position");
                const auto intensity = m_r.rgb(l, p, "intensity");
                Vec3f att{1, 0, 0};
                if (l.contains("attenuation")) {
                    const auto a = m_r.rgb(l, p, "attenuation");  // three numbers >= 0
                    if (a && a->r + a->g + a->b <= 0)
                        m_r.error(p + "/attenuation", "must not be all zero");
                    if (a) att = {a->r, a->g, a->b};
                }
                if (!pos || !intensity) continue;
                const PointLightDesc light{*pos, *intensity, att, {p, 0}};
                if (const char* why = point_light_problem(light)) {
                    m_r.error(p, why);
                    continue;
                }
                scene.point_lights.push_back(light);
            } else if (*type == "directional") {
                m_r.check_object(l, p, {"type", "direction", "radiance"},
                                 {"direction", "radiance"});
                const auto dir = m_r.vec3(l, p, "direction");
                const auto le = m_r.rgb(l, p, "radiance");
                if (dir && !(length(*dir) > 0)) {
                    m_r.error(p + "/direction", "must be non-zero");
                    continue;
                }
                if (dir && le) {
                    if (const char* why = directional_light_problem({*dir, *le, {p, 0}})) {
                        m_r.error(p, why);
                        continue;
                    }
                    scene.directional_lights.push_back({*dir, *le, {p, 0}});
                }
            } else {
                m_r.error(p + "/type",
                          "must be one of quad, point, directional; got '" + *type + "'");
            }
        }
    }

    const SceneJsonOptions& m_options;
    JsonReader m_r;
    std::map<std::string, uint32_t> m_material_ids;
};

}  // namespace

json parse_json_text(std::string_view text, const std::string& source) {
    if (const auto at = find_excess_nesting(text))
        throw InputError(source + ":" + line_col(text, *at),
                         "nested deeper than " + std::to_string(kMaxNesting) + " levels");
    try {
        return json::parse(text.begin(), text.end());
    } catch (const json::parse_error& e) {
        std::string msg = e.what();
        // "[json.exception.parse_error.101] parse error at line 1, column 5: syntax error ..."
        if (const auto colon = msg.find(": "); colon != std::string::npos)
            msg = msg.substr(colon + 2);
        throw InputError(source + ":" + line_col(text, e.byte > 0 ? e.byte - 1 : 0), msg);
    } catch (const json::out_of_range& e) {
        // "number overflow parsing '1e400'" (406) carries no position: the parser stopped at the
        // first number literal that is not a finite double, so that literal's first occurrence
        // outside strings is where it is.
        std::string msg = e.what();
        const size_t open = msg.find('\''), close = msg.rfind('\'');
        if (e.id == 406 && open != std::string::npos && close > open) {
            const std::string token = msg.substr(open + 1, close - open - 1);
            if (const auto at = find_number_literal(text, token))
                throw InputError(source + ":" + line_col(text, *at),
                                 "number " + token + " is out of range (not a finite double)");
        }
        if (const auto close_bracket = msg.find("] "); close_bracket != std::string::npos)
            msg = msg.substr(close_bracket + 2);
        throw InputError(source, msg);
    } catch (const json::exception& e) {
        std::string msg = e.what();
        if (const auto close = msg.find("] "); close != std::string::npos)
            msg = msg.substr(close + 2);
        throw InputError(source, msg);
    }
}

JsonScene parse_scene_json(const json& doc, const SceneJsonOptions& options) {
    std::vector<Diagnostic> errors;
    SceneReader reader(options, errors);
    JsonScene out = reader.read(doc);
    if (errors.size() > 50) {
        errors.resize(50);
        errors.push_back({"", "too many errors; stopping"});
    }
    if (!errors.empty()) throw InputError(std::move(errors));
    return out;
}

JsonScene parse_scene_json_text(std::string_view text, const SceneJsonOptions& options) {
    return parse_scene_json(parse_json_text(text, options.source), options);
}

JsonScene read_scene_json_file(const std::filesystem::path& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw InputError(path.string(), "cannot read file");
    std::ostringstream ss;
    ss << f.rdbuf();
    SceneJsonOptions options;
    options.base_dir = path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
    options.source = path.string();
    return parse_scene_json_text(ss.str(), options);
}

}  // namespace mist
