#include "formats/cse168_format.h"

#include <array>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <optional>
#include <sstream>
#include <unordered_map>
#include <utility>

#include "renderer/scene/scene_checks.h"

namespace mist {
namespace {

constexpr size_t kMaxDiagnostics = 50;
constexpr int kMaxArgs = 12;  // quadLight; longer lines are counted, not stored
constexpr int kMaxImageSize = 16384;

/// from_chars rejects a leading '+', which the course files write ("vertex +1 -1 0").
std::string_view strip_plus(std::string_view s) {
    if (s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+') s.remove_prefix(1);
    return s;
}

/// Parses a whole token as a finite float. Returns nullptr, or why it is not one.
const char* parse_float(std::string_view s, float& out) {
    s = strip_plus(s);
    const char* end = s.data() + s.size();
    double v = 0;
    const auto [ptr, ec] = std::from_chars(s.data(), end, v);
    if (ptr != end || (ec != std::errc() && ec != std::errc::result_out_of_range))
        return "is not a number";
    if (ec == std::errc::result_out_of_range) return "is out of range";
    if (!std::isfinite(v)) return "is not a finite number";  // "nan", "inf"
    if (std::abs(v) > double(FLT_MAX)) return "is out of range";
    out = float(v);
    return nullptr;
}

const char* parse_int(std::string_view s, long long& out) {
    s = strip_plus(s);
    const char* end = s.data() + s.size();
    const auto [ptr, ec] = std::from_chars(s.data(), end, out);
    if (ptr != end || (ec != std::errc() && ec != std::errc::result_out_of_range))
        return "is not an integer";
    return ec == std::errc::result_out_of_range ? "is out of range" : nullptr;
}

constexpr bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}

/// Well-formed UTF-8 (RFC 3629: no overlong forms, surrogates or code points past U+10FFFF).
bool is_utf8(std::string_view s) {
    for (size_t i = 0; i < s.size();) {
        const auto c = static_cast<unsigned char>(s[i]);
        const int n = c < 0x80                ? 0
                      : c >= 0xC2 && c < 0xE0 ? 1
                      : c >= 0xE0 && c < 0xF0 ? 2
                      : c >= 0xF0 && c < 0xF5 ? 3
                                              : -1;
        if (n < 0 || s.size() - i <= size_t(n)) return false;  // bad lead byte, or cut short
        uint32_t cp = n == 0 ? c : c & (0x3F >> n);
        for (int k = 1; k <= n; ++k) {
            const auto d = static_cast<unsigned char>(s[i + k]);
            if ((d & 0xC0) != 0x80) return false;
            cp = cp << 6 | (d & 0x3F);
        }
        static constexpr uint32_t kMin[] = {0, 0x80, 0x800, 0x10000};
        if (cp < kMin[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp < 0xE000)) return false;
        i += size_t(n) + 1;
    }
    return true;
}

/// True when a or b is (nearly) zero or they are (nearly) parallel.
bool degenerate_pair(Vec3f a, Vec3f b) {
    return !(length(cross(a, b)) > 1e-6f * length(a) * length(b));
}

struct MaterialHash {
    size_t operator()(const MaterialDesc& m) const {
        // std::hash<float> agrees with ==, so 0 and -0 hash alike; values are never NaN.
        size_t h = size_t(m.brdf);
        const auto mix = [&h](float f) { h = h * 1000003u ^ std::hash<float>{}(f); };
        for (const Rgb& c : {m.diffuse, m.specular, m.emission, m.ambient})
            mix(c.r), mix(c.g), mix(c.b);
        mix(m.shininess), mix(m.roughness);
        return h;
    }
};

struct VertexCacheEntry {
    uint32_t generation = 0;  ///< transform generation the entry was made under; 0 = none
    uint32_t index = 0;       ///< world vertex index in the mesh
};

/// One output mesh and the object-space vertex list its triangle command indexes.
struct MeshBuilder {
    std::vector<Vec3f> points;
    std::vector<Vec3f> normals;  ///< object-space, only for the vertexnormal list
    std::vector<VertexCacheEntry> cache;
    MeshDesc mesh;
};

enum class Args : uint8_t { None, Floats, Ints, Word };

class Parser;
using Handler = void (Parser::*)();

struct Command {
    std::string_view name;
    Args kind;
    int count;
    Handler handler;
    const char* setting_key = nullptr;  ///< rendering commands: the mist setting key
};

/// One pass over the text: lines are split into string_views in place and numbers are read with
/// from_chars, so the 100k-triangle dragon parses in tens of milliseconds.
class Parser {
  public:
    explicit Parser(const std::string& file_name);
    void parse(std::string_view text);
    Cse168Scene finish();

  private:
    static const std::vector<Command>& commands();
    static const std::vector<std::string>& command_names();

    void parse_line(std::string_view line);
    bool parse_args();
    std::string location() const { return m_file + ":" + std::to_string(m_line); }
    SourceLocation source_location() const { return {m_file, m_line}; }
    void report(std::string where, std::string message);
    /// Arguments first .. first + n - 1 as written, for messages.
    std::string args_text(int first, int n) const {
        std::string s(m_args[first]);
        for (int k = first + 1; k < first + n; ++k) s += " " + std::string(m_args[k]);
        return s;
    }
    void fail(std::string_view message) {
        report(location(), std::string(m_cmd->name) + ": " + std::string(message));
    }

    void set_transform(const Mat4& m);
    const Mat4* normal_matrix();
    uint32_t material_index();
    std::optional<Rgb> colour(int first);
    void set_colour(Rgb MaterialDesc::*field);
    void declare_vertex(MeshBuilder& b, Vec3f p, Vec3f n);
    uint32_t world_vertex(MeshBuilder& b, size_t i);
    void add_triangle(MeshBuilder& b, const char* noun);

    void on_size();
    void on_camera();
    void on_output();
    void on_count();
    void on_vertex() { declare_vertex(m_tris, {m_f[0], m_f[1], m_f[2]}, {}); }
    void on_vertex_normal();
    void on_tri() { add_triangle(m_tris, "vertices"); }
    void on_tri_normal() { add_triangle(m_tri_normals, "vertexnormals"); }
    void on_sphere();
    void on_translate() { set_transform(m_transform * Mat4::translate({m_f[0], m_f[1], m_f[2]})); }
    void on_rotate();
    void on_scale();
    void on_push();
    void on_pop();
    void on_ambient() { set_colour(&MaterialDesc::ambient); }
    void on_diffuse() { set_colour(&MaterialDesc::diffuse); }
    void on_specular() { set_colour(&MaterialDesc::specular); }
    void on_emission() { set_colour(&MaterialDesc::emission); }
    void on_shininess();
    void on_roughness();
    void on_brdf();
    void on_attenuation();
    void on_point();
    void on_directional();
    void on_quad_light();
    void on_setting();

    std::string m_file;
    Cse168Scene m_out;
    std::vector<Diagnostic> m_diagnostics;
    bool m_stopped = false;
    bool m_have_camera = false;

    // The line being parsed.
    int m_line = 0;
    const Command* m_cmd = nullptr;
    int m_argc = 0;
    std::array<std::string_view, kMaxArgs> m_args;
    std::array<float, kMaxArgs> m_f{};
    std::array<long long, kMaxArgs> m_i{};

    // Transform state. The generation changes with the transform, which invalidates every
    // vertex cache entry at once.
    Mat4 m_transform;
    std::vector<Mat4> m_stack;
    uint32_t m_generation = 1;
    Mat4 m_inverse;
    uint32_t m_inverse_generation = 0;
    bool m_inverse_ok = false;

    // Material and light state.
    MaterialDesc m_material;
    std::optional<uint32_t> m_material_index;  ///< index of m_material, once looked up
    std::unordered_map<MaterialDesc, uint32_t, MaterialHash> m_material_map;
    Vec3f m_attenuation{1, 0, 0};

    MeshBuilder m_tris;         ///< `vertex` / `tri`
    MeshBuilder m_tri_normals;  ///< `vertexnormal` / `trinormal`
    RenderSettings m_scratch;   ///< validates setting values as they are read
};

const std::vector<Command>& Parser::commands() {
    using P = Parser;
    // Most frequent commands first: lookup is a linear scan.
    static const std::vector<Command> table = {
        {"tri", Args::Ints, 3, &P::on_tri},
        {"vertex", Args::Floats, 3, &P::on_vertex},
        {"translate", Args::Floats, 3, &P::on_translate},
        {"pushTransform", Args::None, 0, &P::on_push},
        {"popTransform", Args::None, 0, &P::on_pop},
        {"sphere", Args::Floats, 4, &P::on_sphere},
        {"scale", Args::Floats, 3, &P::on_scale},
        {"rotate", Args::Floats, 4, &P::on_rotate},
        {"diffuse", Args::Floats, 3, &P::on_diffuse},
        {"specular", Args::Floats, 3, &P::on_specular},
        {"ambient", Args::Floats, 3, &P::on_ambient},
        {"emission", Args::Floats, 3, &P::on_emission},
        {"shininess", Args::Floats, 1, &P::on_shininess},
        {"roughness", Args::Floats, 1, &P::on_roughness},
        {"brdf", Args::Word, 1, &P::on_brdf},
        {"trinormal", Args::Ints, 3, &P::on_tri_normal},
        {"vertexnormal", Args::Floats, 6, &P::on_vertex_normal},
        {"size", Args::Ints, 2, &P::on_size},
        {"camera", Args::Floats, 10, &P::on_camera},
        {"output", Args::Word, 1, &P::on_output},
        {"maxverts", Args::Ints, 1, &P::on_count},
        {"maxvertnorms", Args::Ints, 1, &P::on_count},
        {"attenuation", Args::Floats, 3, &P::on_attenuation},
        {"point", Args::Floats, 6, &P::on_point},
        {"directional", Args::Floats, 6, &P::on_directional},
        {"quadLight", Args::Floats, 12, &P::on_quad_light},
        {"integrator", Args::Word, 1, &P::on_setting, "integrator"},
        {"spp", Args::Word, 1, &P::on_setting, "spp"},
        {"maxdepth", Args::Word, 1, &P::on_setting, "max_depth"},
        {"nexteventestimation", Args::Word, 1, &P::on_setting, "nee"},
        {"russianroulette", Args::Word, 1, &P::on_setting, "russian_roulette"},
        {"importancesampling", Args::Word, 1, &P::on_setting, "importance_sampling"},
        {"lightsamples", Args::Word, 1, &P::on_setting, "light_samples"},
        {"lightstratify", Args::Word, 1, &P::on_setting, "light_stratify"},
        {"gamma", Args::Word, 1, &P::on_setting, "gamma"},
    };
    return table;
}

const std::vector<std::string>& Parser::command_names() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> n;
        for (const Command& c : commands()) n.emplace_back(c.name);
        return n;
    }();
    return names;
}

Parser::Parser(const std::string& file_name) : m_file(file_name) {
    m_out.scene.location.file = file_name;
    // clang-format off
    static constexpr std::pair<const char*, const char*> kCourseDefaults[] = {
        {"integrator", "raytracer"}, {"spp", "1"}, {"max_depth", "5"}, {"nee", "off"},
        {"importance_sampling", "hemisphere"}, {"russian_roulette", "off"},
        {"light_samples", "1"}, {"light_stratify", "off"}, {"gamma", "1"},
        {"sampler", "centered"}};
    // clang-format on
    for (const auto& [key, value] : kCourseDefaults)
        m_out.settings.push_back({key, value, file_name + ": course default"});
}

void Parser::report(std::string where, std::string message) {
    if (m_stopped) return;
    if (m_diagnostics.size() >= kMaxDiagnostics) {
        m_diagnostics.push_back({m_file, "too many errors; stopping"});
        m_stopped = true;
        return;
    }
    m_diagnostics.push_back({std::move(where), std::move(message)});
}

void Parser::parse(std::string_view text) {
    size_t pos = 0;
    while (pos < text.size() && !m_stopped) {
        size_t end = text.find('\n', pos);
        if (end == std::string_view::npos) end = text.size();
        ++m_line;
        parse_line(text.substr(pos, end - pos));
        pos = end + 1;
    }
}

void Parser::parse_line(std::string_view line) {
    std::string_view name;
    m_argc = 0;
    size_t i = 0;
    for (;;) {
        while (i < line.size() && is_space(line[i])) ++i;
        if (i == line.size() || line[i] == '#') break;  // '#' starts a (trailing) comment
        const size_t start = i;
        while (i < line.size() && !is_space(line[i])) ++i;
        const std::string_view token = line.substr(start, i - start);
        if (name.empty()) {
            name = token;
        } else {
            if (m_argc < kMaxArgs) m_args[m_argc] = token;
            ++m_argc;
        }
    }
    if (name.empty()) return;

    m_cmd = nullptr;
    for (const Command& c : commands())
        if (c.name == name) {
            m_cmd = &c;
            break;
        }
    if (!m_cmd) {
        std::string msg = "unknown command '" + std::string(name) + "'";
        if (auto near = closest_name(name, command_names()))
            msg += "; did you mean '" + *near + "'?";
        report(location(), std::move(msg));
        return;
    }
    if (m_argc != m_cmd->count) {
        const int n = m_cmd->count;
        const char* noun = m_cmd->kind == Args::Floats ? " number"
                           : m_cmd->kind == Args::Ints ? " integer"
                                                       : " argument";
        fail(n == 0 ? "expected no arguments, got " + std::to_string(m_argc)
                    : "expected " + std::to_string(n) + noun + (n == 1 ? "" : "s") + ", got " +
                          std::to_string(m_argc));
    } else if (parse_args()) {
        return (this->*m_cmd->handler)();
    }
    // A bad vertex still takes its index, so that later indices stay aligned: one error, not many.
    if (m_cmd->handler == &Parser::on_vertex) declare_vertex(m_tris, {}, {});
    if (m_cmd->handler == &Parser::on_vertex_normal) declare_vertex(m_tri_normals, {}, {0, 0, 1});
}

bool Parser::parse_args() {
    bool ok = true;
    for (int k = 0; k < m_argc; ++k) {
        const char* why = nullptr;
        if (m_cmd->kind == Args::Floats) why = parse_float(m_args[k], m_f[k]);
        if (m_cmd->kind == Args::Ints) why = parse_int(m_args[k], m_i[k]);
        if (why) {
            fail("'" + std::string(m_args[k]) + "' " + why);
            ok = false;
        }
    }
    return ok;
}

Cse168Scene Parser::finish() {
    if (!m_have_camera) report(m_file, "no camera command");
    if (!m_diagnostics.empty()) throw InputError(std::move(m_diagnostics));
    for (MeshBuilder* b : {&m_tris, &m_tri_normals})
        if (!b->mesh.triangles.empty()) m_out.scene.meshes.push_back(std::move(b->mesh));
    return std::move(m_out);
}

// ---- state ----

void Parser::set_transform(const Mat4& m) {
    m_transform = m;
    ++m_generation;
}

/// Inverse of the current transform (its transpose maps normals), or null when singular.
const Mat4* Parser::normal_matrix() {
    if (m_inverse_generation != m_generation) {
        m_inverse_ok = invert_affine(m_transform, m_inverse);
        m_inverse_generation = m_generation;
    }
    return m_inverse_ok ? &m_inverse : nullptr;
}

uint32_t Parser::material_index() {
    if (!m_material_index) {
        auto& materials = m_out.scene.materials;
        const auto [it, inserted] =
            m_material_map.try_emplace(m_material, uint32_t(materials.size()));
        if (inserted) materials.push_back(m_material);
        m_material_index = it->second;
    }
    return *m_material_index;
}

std::optional<Rgb> Parser::colour(int first) {
    const Rgb c{m_f[first], m_f[first + 1], m_f[first + 2]};
    if (c.r < 0 || c.g < 0 || c.b < 0) {
        fail("colour components must be >= 0, got " + args_text(first, 3));
        return std::nullopt;
    }
    return c;
}

void Parser::set_colour(Rgb MaterialDesc::*field) {
    if (auto c = colour(0)) {
        m_material.*field = *c;
        m_material_index.reset();
    }
}

// ---- geometry ----

void Parser::declare_vertex(MeshBuilder& b, Vec3f p, Vec3f n) {
    b.points.push_back(p);
    if (&b == &m_tri_normals) b.normals.push_back(n);
    b.cache.emplace_back();
}

/// World index of object vertex i under the current transform, made on first use.
uint32_t Parser::world_vertex(MeshBuilder& b, size_t i) {
    VertexCacheEntry& e = b.cache[i];
    if (e.generation != m_generation) {
        e.generation = m_generation;
        e.index = uint32_t(b.mesh.positions.size());
        b.mesh.positions.push_back(m_transform.apply_point(b.points[i]));
        if (!b.normals.empty())
            b.mesh.normals.push_back(
                normalize(normal_matrix()->apply_transpose_vector(b.normals[i])));
    }
    return e.index;
}

void Parser::add_triangle(MeshBuilder& b, const char* noun) {
    const long long n = (long long)b.points.size();
    bool ok = true;
    for (int k = 0; k < 3; ++k)
        if (m_i[k] < 0 || m_i[k] >= n) {
            fail("index " + std::to_string(m_i[k]) + " out of range (" + std::to_string(n) + " " +
                 noun + " declared)");
            ok = false;
        }
    if (!ok) return;
    if (!b.normals.empty() && !normal_matrix()) return fail("current transform is singular");
    if (b.mesh.triangles.empty()) b.mesh.location = source_location();
    const uint32_t material = material_index();
    std::array<uint32_t, 3> t;
    for (int k = 0; k < 3; ++k) {
        t[k] = world_vertex(b, size_t(m_i[k]));
        if (const char* why = vertex_problem(b.mesh.positions[t[k]])) return fail(why);
    }
    b.mesh.triangles.push_back(t);
    b.mesh.triangle_materials.push_back(material);
}

void Parser::on_vertex_normal() {
    const Vec3f n{m_f[3], m_f[4], m_f[5]};
    if (!(dot(n, n) > 0)) fail("normal must be non-zero");
    declare_vertex(m_tri_normals, {m_f[0], m_f[1], m_f[2]}, n);
}

void Parser::on_sphere() {
    if (!(m_f[3] > 0)) return fail("radius must be > 0, got " + std::string(m_args[3]));
    const SphereDesc s{{m_f[0], m_f[1], m_f[2]}, m_f[3], m_transform, 0, source_location()};
    if (const char* why = sphere_problem(s)) return fail(why);
    if (!normal_matrix()) return fail("current transform is singular");
    m_out.scene.spheres.push_back(s);
    m_out.scene.spheres.back().material = material_index();
}

// ---- camera, counts ----

void Parser::on_size() {
    if (m_i[0] < 1 || m_i[0] > kMaxImageSize || m_i[1] < 1 || m_i[1] > kMaxImageSize)
        return fail("width and height must be in [1, " + std::to_string(kMaxImageSize) + "], got " +
                    args_text(0, 2));
    m_out.scene.camera.width = int(m_i[0]);
    m_out.scene.camera.height = int(m_i[1]);
}

void Parser::on_camera() {
    const Vec3f eye{m_f[0], m_f[1], m_f[2]}, look_at{m_f[3], m_f[4], m_f[5]};
    const Vec3f up{m_f[6], m_f[7], m_f[8]};
    const float fovy = m_f[9];
    bool ok = true;
    if (!(fovy > 0 && fovy < 180)) {
        fail("fovy must be in (0, 180) degrees, got " + std::string(m_args[9]));
        ok = false;
    }
    if (eye == look_at) {
        fail("eye and look-at point coincide");
        ok = false;
    } else if (degenerate_pair(look_at - eye, up)) {
        fail("up vector is zero or parallel to the view direction");
        ok = false;
    }
    m_have_camera = true;  // even when invalid: one error, not a second "no camera"
    if (!ok) return;
    CameraDesc c = m_out.scene.camera;
    c.eye = eye, c.look_at = look_at, c.up = up, c.fovy_degrees = fovy;
    if (const char* why = camera_problem(c)) return fail(why);
    m_out.scene.camera = c;
}

// mist's JSON format (mist convert) and the server's answers hold the name as JSON text.
void Parser::on_output() {
    if (!is_utf8(m_args[0])) return fail("file name is not valid UTF-8");
    m_out.scene.output = std::string(m_args[0]);
}

void Parser::on_count() {
    if (m_i[0] < 0) fail("count must be >= 0, got " + std::string(m_args[0]));
}

// ---- transforms ----

void Parser::on_rotate() {
    const Vec3f axis{m_f[0], m_f[1], m_f[2]};
    if (!(dot(axis, axis) > 0)) return fail("axis must be non-zero");
    set_transform(m_transform * Mat4::rotate(axis, m_f[3]));
}

void Parser::on_scale() {
    if (m_f[0] == 0 || m_f[1] == 0 || m_f[2] == 0)
        return fail("scale factors must be non-zero, got " + args_text(0, 3));
    set_transform(m_transform * Mat4::scale({m_f[0], m_f[1], m_f[2]}));
}

void Parser::on_push() {
    m_stack.push_back(m_transform);
    ++m_generation;
}

void Parser::on_pop() {
    if (m_stack.empty()) return fail("no matching pushTransform");
    set_transform(m_stack.back());
    m_stack.pop_back();
}

// ---- materials ----

void Parser::on_shininess() {
    if (!(m_f[0] >= 0)) return fail("exponent must be >= 0, got " + std::string(m_args[0]));
    m_material.shininess = m_f[0];
    m_material_index.reset();
}

void Parser::on_roughness() {
    if (!(m_f[0] >= 0)) return fail("alpha must be >= 0, got " + std::string(m_args[0]));
    m_material.roughness = m_f[0];
    m_material_index.reset();
}

void Parser::on_brdf() {
    if (m_args[0] == "phong") {
        m_material.brdf = BrdfKind::Phong;
    } else if (m_args[0] == "ggx") {
        m_material.brdf = BrdfKind::Ggx;
    } else {
        return fail("expected phong or ggx, got '" + std::string(m_args[0]) + "'");
    }
    m_material_index.reset();
}

// ---- lights ----
// Lights are placed by the current transform: positions and corners as points, directions and
// edges as vectors. The course scenes declare every light at identity, where this changes
// nothing; in other files lights then move with the geometry declared beside them.

void Parser::on_attenuation() {
    const Vec3f a{m_f[0], m_f[1], m_f[2]};
    if (a.x < 0 || a.y < 0 || a.z < 0 || (a.x == 0 && a.y == 0 && a.z == 0))
        return fail("coefficients must be >= 0 and not all zero, got " + args_text(0, 3));
    m_attenuation = a;
}

void Parser::on_point() {
    const auto c = colour(3);
    if (!c) return;
    const PointLightDesc light{m_transform.apply_point({m_f[0], m_f[1], m_f[2]}), *c, m_attenuation,
                               source_location()};
    if (const char* why = point_light_problem(light)) return fail(why);
    m_out.scene.point_lights.push_back(light);
}

void Parser::on_directional() {
    const Vec3f d{m_f[0], m_f[1], m_f[2]};
    if (!(dot(d, d) > 0)) return fail("direction must be non-zero");
    const auto c = colour(3);
    if (!c) return;
    const DirectionalLightDesc light{m_transform.apply_vector(d), *c, source_location()};
    if (const char* why = directional_light_problem(light)) return fail(why);
    if (!(length(light.direction) > 0))
        return fail("direction is zero under the current transform");
    m_out.scene.directional_lights.push_back(light);
}

void Parser::on_quad_light() {
    const Vec3f ab = m_transform.apply_vector({m_f[3], m_f[4], m_f[5]});
    const Vec3f ac = m_transform.apply_vector({m_f[6], m_f[7], m_f[8]});
    const auto c = colour(9);
    if (!c) return;
    const QuadLightDesc light{m_transform.apply_point({m_f[0], m_f[1], m_f[2]}), ab, ac, *c,
                              source_location()};
    // Overflow first: lengths of huge edges are Inf, which would read as "parallel".
    if (const char* why = quad_light_problem(light)) return fail(why);
    if (degenerate_pair(ab, ac)) return fail("edges must be non-zero and not parallel");
    m_out.scene.quad_lights.push_back(light);
}

// ---- settings ----

void Parser::on_setting() {
    const std::string_view key = m_cmd->setting_key;
    if (auto e = apply_setting(m_scratch, key, m_args[0])) {
        // apply_setting names mist's key; the user wrote the course's command.
        std::string_view msg = *e;
        if (msg.starts_with(key) && msg.substr(key.size()).starts_with(": "))
            msg.remove_prefix(key.size() + 2);
        return fail(msg);
    }
    m_out.settings.push_back({std::string(key), std::string(m_args[0]), location()});
}

}  // namespace

Cse168Scene parse_cse168(std::string_view text, const std::string& file_name) {
    Parser parser(file_name);
    parser.parse(text);
    return parser.finish();
}

Cse168Scene read_cse168_file(const std::filesystem::path& path) {
    const std::string name = path.string();
    std::ifstream in(path, std::ios::binary);
    std::error_code ec;
    if (!in || std::filesystem::is_directory(path, ec)) throw InputError(name, "cannot read file");
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw InputError(name, "cannot read file");
    Cse168Scene result = parse_cse168(text.view(), name);
    result.scene.location.file = name;
    return result;
}

}  // namespace mist
