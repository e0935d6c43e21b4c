// SceneDesc -> Scene: the only place runtime scene objects are made.
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "renderer/scene/embree_device.h"
#include "renderer/scene/scene.h"
#include "renderer/scene/scene_checks.h"

namespace mist {
namespace {

Material make_material(const MaterialDesc& d) {
    Material m;
    switch (d.brdf) {
        case BrdfKind::Phong:
            m = is_black(d.specular) ? Material::make_lambert(d.diffuse)
                                     : Material::make_phong(d.diffuse, d.specular, d.shininess);
            break;
        case BrdfKind::Ggx:
            m = Material::make_ggx(d.diffuse, d.specular, d.roughness);
            break;
    }
    m.emission = d.emission;
    m.ambient = d.ambient;
    // The raytracer's Blinn-Phong reads these for every BSDF type.
    m.kd = d.diffuse;
    m.ks = d.specular;
    m.shininess = d.shininess;
    return m;
}

[[noreturn]] void bad(const SourceLocation& loc, const std::string& what) {
    std::string where = loc.file.empty() ? "scene" : loc.file;
    if (loc.line > 0) {
        where += ':';
        where += std::to_string(loc.line);
    }
    where += ": ";
    where += what;
    throw std::invalid_argument(where);
}

void attach(Scene& scene, RTCScene rtc, RTCGeometry geom, GeometryKind kind, uint32_t index) {
    rtcCommitGeometry(geom);
    const unsigned id = rtcAttachGeometry(rtc, geom);
    rtcReleaseGeometry(geom);
    if (scene.geometries.size() <= id) scene.geometries.resize(id + 1);
    scene.geometries[id] = {kind, index};
}

void add_mesh(Scene& scene, RTCDevice device, RTCScene rtc, const MeshData& m,
              uint32_t mesh_index) {
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.positions.size()));
    for (size_t i = 0; i < m.positions.size(); ++i) {
        v[3 * i] = m.positions[i].x, v[3 * i + 1] = m.positions[i].y,
              v[3 * i + 2] = m.positions[i].z;
    }
    auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), m.triangles.size()));
    for (size_t i = 0; i < m.triangles.size(); ++i)
        for (int k = 0; k < 3; ++k) idx[3 * i + k] = m.triangles[i][k];
    attach(scene, rtc, g, GeometryKind::Mesh, mesh_index);
}

constexpr float kFlushNudge = 1.0f / 262144.0f;  // 2^-18

/// flush[k]: quad light k lies in the plane of a mesh triangle that overlaps it (within the
/// nudge distance). Brute force over lights x triangles; above kMaxFlushChecks pairs every light
/// counts as flush (the nudge is then applied to all, as it is harmless away from edges).
std::vector<uint8_t> flush_lights(const Scene& scene) {
    constexpr double kMaxFlushChecks = 5e7;
    const size_t n = scene.quad_light_count;
    size_t triangles = 0;
    for (const MeshData& m : scene.meshes) triangles += m.triangles.size();
    if (double(n) * double(triangles) > kMaxFlushChecks) return std::vector<uint8_t>(n, 1);
    std::vector<uint8_t> flush(n, 0);
    for (size_t k = 0; k < n; ++k) {
        const QuadLight& q = scene.lights[k].quad;
        const Vec3f corners[4] = {q.corner, q.corner + q.edge_ab, q.corner + q.edge_ab + q.edge_ac,
                                  q.corner + q.edge_ac};
        Vec3f lo = corners[0], hi = corners[0];
        float extent = 0;
        for (const Vec3f& c : corners)
            for (int a = 0; a < 3; ++a) {
                lo[a] = std::min(lo[a], c[a]), hi[a] = std::max(hi[a], c[a]);
                extent = std::max(extent, std::abs(c[a]));
            }
        const float tol = 2 * extent * kFlushNudge;
        for (const MeshData& m : scene.meshes) {
            for (const auto& t : m.triangles) {
                bool coplanar = true, below = true, above = true;
                Vec3f tlo = m.positions[t[0]], thi = tlo;
                for (uint32_t i : t) {
                    const Vec3f p = m.positions[i];
                    coplanar = coplanar && std::abs(dot(q.normal, p - q.corner)) <= tol;
                    for (int a = 0; a < 3; ++a)
                        tlo[a] = std::min(tlo[a], p[a]), thi[a] = std::max(thi[a], p[a]);
                }
                for (int a = 0; a < 3; ++a) {
                    below = below && thi[a] >= lo[a] - tol;
                    above = above && tlo[a] <= hi[a] + tol;
                }
                if (coplanar && below && above) {
                    flush[k] = 1;
                    break;
                }
            }
            if (flush[k]) break;
        }
    }
    return flush;
}

void add_quad_lights(Scene& scene, RTCDevice device, RTCScene rtc) {
    if (scene.quad_light_count == 0) return;
    const std::vector<uint8_t> flush = flush_lights(scene);
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    const size_t n = scene.quad_light_count;
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 4 * n));
    auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), 2 * n));
    for (size_t k = 0; k < n; ++k) {
        const QuadLight& q = scene.lights[k].quad;
        const Vec3f corners[4] = {q.corner, q.corner + q.edge_ab, q.corner + q.edge_ab + q.edge_ac,
                                  q.corner + q.edge_ac};
        // A light flush with a wall or ceiling (flush_lights below) is traced 2^-18 of its
        // largest coordinate (~32 float ulps) in front of itself along its emitting normal, so
        // that it wins the tie for camera and BSDF rays instead of z-fighting with the surface
        // (measured: a flush light rendered 23-45 standard errors too dark). Relative, not
        // absolute, so that it stays invisible at any scene scale. Other lights keep their exact
        // quad (a nudge moves their silhouette: 17 edge pixels of the course's analytic scene
        // flipped). Light samples and hit points always use the exact quad; shadow rays end
        // short of the traced quad (QuadLight::trace_offset() is part of their error bound).
        float extent = 0;
        for (const Vec3f& c : corners)
            for (int a = 0; a < 3; ++a) extent = std::max(extent, std::abs(c[a]));
        if (flush[k]) scene.lights[k].quad.set_trace_offset(extent * kFlushNudge);
        const Vec3f nudge = q.normal * q.trace_offset();
        for (int c = 0; c < 4; ++c)
            for (int a = 0; a < 3; ++a) v[12 * k + 3 * c + a] = corners[c][a] + nudge[a];
        const unsigned base = unsigned(4 * k);
        const unsigned tris[6] = {base, base + 1, base + 2, base, base + 2, base + 3};
        for (int i = 0; i < 6; ++i) idx[6 * k + i] = tris[i];
    }
    attach(scene, rtc, g, GeometryKind::QuadLights, 0);
}

}  // namespace

std::unique_ptr<Scene> build_scene(const SceneDesc& desc) {
    auto scene = std::make_unique<Scene>();
    Scene& s = *scene;
    if (const char* why = camera_problem(desc.camera)) bad(desc.location, why);
    s.camera = Camera::make(desc.camera);

    for (const MaterialDesc& m : desc.materials) s.materials.push_back(make_material(m));
    s.light_surface_material = uint32_t(s.materials.size());
    s.materials.push_back(Material{});  // black: quad lights reflect nothing
    s.features.only_lambert = true;
    for (const Material& m : s.materials) {
        s.features.has_emissive_surfaces |= m.is_emissive();
        s.features.only_lambert &= !m.reflects() || m.type == MaterialType::Lambert;
    }
    const uint32_t material_count = uint32_t(desc.materials.size());

    // Lights: quads first, so that quad light k is light k.
    for (const QuadLightDesc& q : desc.quad_lights) {
        if (!(length(cross(q.edge_ab, q.edge_ac)) > 0)) bad(q.location, "quadLight has zero area");
        if (const char* why = quad_light_problem(q)) bad(q.location, why);
        Light l;
        l.type = LightType::Quad;
        l.quad = QuadLight::make(q.corner, q.edge_ab, q.edge_ac, q.radiance);
        s.lights.push_back(l);
    }
    s.quad_light_count = uint32_t(s.lights.size());
    for (const PointLightDesc& p : desc.point_lights) {
        if (const char* why = point_light_problem(p)) bad(p.location, why);
        Light l;
        l.type = LightType::Point;
        l.point = {p.position, p.intensity, p.attenuation};
        s.delta_lights.push_back(uint32_t(s.lights.size()));
        s.lights.push_back(l);
    }
    for (const DirectionalLightDesc& d : desc.directional_lights) {
        if (!(length(d.direction) > 0)) bad(d.location, "directional light has a zero direction");
        if (const char* why = directional_light_problem(d)) bad(d.location, why);
        Light l;
        l.type = LightType::Directional;
        l.directional = {normalize(d.direction), d.radiance};
        s.delta_lights.push_back(uint32_t(s.lights.size()));
        s.lights.push_back(l);
    }
    s.features.has_area_lights = s.quad_light_count > 0;
    s.features.has_delta_lights = !s.delta_lights.empty();

    for (const MeshDesc& m : desc.meshes) {
        if (m.triangles.empty()) continue;
        if (m.triangle_materials.size() != m.triangles.size())
            bad(m.location, "mesh needs one material per triangle");
        if (!m.normals.empty() && m.normals.size() != m.positions.size())
            bad(m.location, "mesh needs one normal per vertex");
        for (const Vec3f& p : m.positions)
            if (const char* why = vertex_problem(p)) bad(m.location, why);
        for (size_t i = 0; i < m.triangles.size(); ++i) {
            for (uint32_t v : m.triangles[i])
                if (v >= m.positions.size()) bad(m.location, "triangle index out of range");
            if (m.triangle_materials[i] >= material_count)
                bad(m.location, "material index out of range");
        }
        MeshData& mesh = s.meshes.emplace_back(
            MeshData{m.positions, m.normals, m.triangles, m.triangle_materials, {}});
        mesh.face_normals.reserve(mesh.triangles.size());
        for (const auto& t : mesh.triangles) {
            const Vec3f p0 = mesh.positions[t[0]], p1 = mesh.positions[t[1]],
                        p2 = mesh.positions[t[2]];
            mesh.face_normals.push_back(normalize(cross(p1 - p0, p2 - p0)));
        }
        s.features.triangle_count += m.triangles.size();
    }
    for (const SphereDesc& d : desc.spheres) {
        SphereData sd;
        sd.world_from_object = d.world_from_object;
        if (!invert_affine(d.world_from_object, sd.object_from_world))
            bad(d.location, "sphere transform is singular");
        if (!(d.radius > 0)) bad(d.location, "sphere radius must be > 0");
        if (const char* why = sphere_problem(d)) bad(d.location, why);
        if (d.material >= material_count) bad(d.location, "material index out of range");
        sd.center = d.center;
        sd.radius = d.radius;
        sd.material = d.material;
        s.spheres.push_back(sd);
    }

    RTCDevice device = embree_device();
    s.m_rtc = rtcNewScene(device);
    rtcSetSceneBuildQuality(s.m_rtc, RTC_BUILD_QUALITY_HIGH);
    for (uint32_t i = 0; i < s.meshes.size(); ++i) add_mesh(s, device, s.m_rtc, s.meshes[i], i);
    if (!s.spheres.empty())
        attach(s, s.m_rtc, make_sphere_geometry(device, s.spheres), GeometryKind::Spheres, 0);
    add_quad_lights(s, device, s.m_rtc);
    rtcCommitScene(s.m_rtc);
    throw_on_embree_error("building the scene");

    RTCBounds b;
    rtcGetSceneBounds(s.m_rtc, &b);
    const Vec3f extent{b.upper_x - b.lower_x, b.upper_y - b.lower_y, b.upper_z - b.lower_z};
    s.bounding_radius = is_finite(extent) && length(extent) > 0 ? 0.5f * length(extent) : 1.0f;

    std::vector<float> powers;
    for (const Light& l : s.lights) {
        switch (l.type) {
            case LightType::Quad:
                powers.push_back(l.quad.power());
                break;
            case LightType::Point:
                powers.push_back(l.point.power());
                break;
            case LightType::Directional:
                powers.push_back(l.directional.power(s.bounding_radius));
                break;
        }
    }
    for (size_t i = 0; i < powers.size(); ++i)
        if (!std::isfinite(powers[i]))  // e.g. a directional light over a huge scene
            bad(desc.location, "light " + std::to_string(i) + " has a power that is not finite");
    s.m_uniform_sampler = LightSampler(powers, LightSelection::Uniform);
    s.m_power_sampler = LightSampler(powers, LightSelection::Power);
    return scene;
}

}  // namespace mist
