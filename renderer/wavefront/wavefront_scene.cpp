#include "renderer/wavefront/wavefront_scene.h"

#include <algorithm>

#include "renderer/lights/quad_light.h"
#include "renderer/sampling/sampler.h"
#include "renderer/sampling/sobol.h"
#include "renderer/scene/surface_hit.h"

namespace mist {
namespace {

namespace wf = mist_wavefront;

/// mist's sphere_hit for one lane of the kernel (KernelScene::sphere_hit).
void sphere_hit_for_kernel(const void* user, uint32_t prim, const float origin[3],
                           const float direction[3], float t, float p[3], float p_error[3],
                           float normal[3], uint32_t* material) {
    const auto& scene = *static_cast<const Scene*>(user);
    const Ray ray{{origin[0], origin[1], origin[2]}, {direction[0], direction[1], direction[2]}};
    SurfaceHit hit;
    sphere_hit(scene.spheres[prim], ray, t, hit);
    for (int i = 0; i < 3; ++i) p[i] = hit.p[i], p_error[i] = hit.p_error[i], normal[i] = hit.ng[i];
    *material = hit.material;
}

/// mist's stratified_2d cell of sample k (KernelScene::light_stratum).
void light_stratum_for_kernel(int side, int k, float cell[6]) {
    const Vec2f bx = stratum_bounds(k % side, side), by = stratum_bounds(k / side, side);
    cell[0] = float(k % side), cell[1] = float(k / side);
    cell[2] = bx.x, cell[3] = bx.y, cell[4] = by.x, cell[5] = by.y;
}

}  // namespace

std::string wavefront_unsupported(const Scene& /*scene: every scene mist builds*/,
                                  const RenderSettings& s) {
    if (s.integrator != IntegratorKind::PathTracer) return "the integrator is not pathtracer";
    return {};
}

WavefrontScene::WavefrontScene(const Scene& scene, const RenderSettings& s) {
    uint32_t triangles = 0, vertices = 0;
    bool vertex_normals = false;
    for (const MeshData& mesh : scene.meshes) vertex_normals |= !mesh.normals.empty();
    for (const GeometryRecord& g : scene.geometries) {
        m_geom_offset.push_back(triangles);
        m_geom_kind.push_back(g.kind == GeometryKind::QuadLights ? wf::kGeometryQuadLights
                              : g.kind == GeometryKind::Spheres  ? wf::kGeometrySpheres
                                                                 : wf::kGeometryMesh);
        if (g.kind != GeometryKind::Mesh) continue;
        const MeshData& mesh = scene.meshes[g.index];
        for (const auto& tri : mesh.triangles)
            for (uint32_t i : tri) m_triangle_vertices.push_back(vertices + i);
        for (uint32_t m : mesh.triangle_materials) m_triangle_material.push_back(m);
        for (const Vec3f& p : mesh.positions)
            m_vx.push_back(p.x), m_vy.push_back(p.y), m_vz.push_back(p.z);
        if (vertex_normals) {
            // Zero normals for a mesh without any: the kernel shades it flat, as mist does.
            for (size_t i = 0; i < mesh.positions.size(); ++i) {
                const Vec3f n = mesh.normals.empty() ? Vec3f{} : mesh.normals[i];
                m_nx.push_back(n.x), m_ny.push_back(n.y), m_nz.push_back(n.z);
            }
        }
        triangles += uint32_t(mesh.triangles.size());
        vertices += uint32_t(mesh.positions.size());
    }
    // Materials: Lambert as Phong with ks = 0 (what Material::make_phong would have made it),
    // black as kd = ks = 0, GGX with its own parameters.
    for (const Material& mat : scene.materials) {
        const bool phong = mat.type == MaterialType::Phong;
        const bool ggx = mat.type == MaterialType::Ggx;
        const Rgb kd = phong                               ? mat.phong.kd
                       : ggx                               ? mat.ggx.kd
                       : mat.type == MaterialType::Lambert ? mat.lambert.kd
                                                           : Rgb{};
        const Rgb ks = phong ? mat.phong.ks : ggx ? mat.ggx.ks : Rgb{};
        m_kd_r.push_back(kd[0]), m_kd_g.push_back(kd[1]), m_kd_b.push_back(kd[2]);
        m_ks_r.push_back(ks[0]), m_ks_g.push_back(ks[1]), m_ks_b.push_back(ks[2]);
        m_shininess.push_back(phong ? mat.phong.shininess : 1.0f);
        m_spec_p.push_back(phong ? mat.phong.specular_probability
                           : ggx ? mat.ggx.specular_probability
                                 : 0.0f);
        m_material_is_ggx.push_back(ggx ? 1 : 0);
        m_material_reflects.push_back(mat.reflects() ? 1 : 0);
        m_alpha.push_back(ggx ? mat.ggx.alpha : 1.0f);
        for (int c = 0; c < 3; ++c) m_emission.push_back(mat.emission[c]);
    }
    // Lights as mist orders them (quad lights first); the quad tables get one dummy entry when
    // there is no quad light, so that the kernel's clamped gathers stay in bounds.
    const QuadLightSampling mode = s.quad_light_sampling;
    for (const Light& l : scene.lights) {
        const bool quad = l.type == LightType::Quad;
        const bool point = l.type == LightType::Point;
        const QuadLight& q = l.quad;
        const Vec3f& error = q.sample_error();
        m_light_directional.push_back(l.type == LightType::Directional ? 1 : 0);
        for (int i = 0; i < 3; ++i) {
            m_light_position.push_back(quad    ? q.corner[i]
                                       : point ? l.point.position[i]
                                               : l.directional.direction[i]);
            m_light_intensity.push_back(quad    ? q.radiance[i]
                                        : point ? l.point.intensity[i]
                                                : l.directional.radiance[i]);
            m_light_attenuation.push_back(point ? l.point.attenuation[i] : i == 0 ? 1.0f : 0.0f);
            if (quad) {
                m_quad_ab.push_back(q.edge_ab[i]), m_quad_ac.push_back(q.edge_ac[i]);
                m_quad_normal.push_back(q.normal[i]), m_quad_error.push_back(error[i]);
                m_quad_centre.push_back(q.centre[i]);
            }
        }
        if (!quad) continue;
        m_quad_area.push_back(q.area);
        m_quad_near_distance2.push_back(q.near_distance2);
        // quad_light.h's solid_angle_setup: never for parallelograms or under `area`.
        m_solid_angle_rule.push_back(mode == QuadLightSampling::Area || !q.rectangle
                                         ? wf::kSolidAngleNever
                                     : mode == QuadLightSampling::SolidAngle ? wf::kSolidAngleAlways
                                                                             : wf::kSolidAngleNear);
    }
    if (scene.lights.empty()) {  // lit by emissive surfaces alone: one row nothing picks
        m_light_position.assign(3, 0.0f), m_light_intensity.assign(3, 0.0f);
        m_light_attenuation = {1.0f, 0.0f, 0.0f}, m_light_directional.assign(1, 0);
    }
    if (m_quad_area.empty()) {
        m_quad_ab.assign(3, 0.0f), m_quad_ac.assign(3, 0.0f), m_quad_normal.assign(3, 0.0f);
        m_quad_error.assign(3, 0.0f), m_quad_centre.assign(3, 0.0f), m_quad_area.assign(1, 1.0f);
        m_quad_near_distance2.assign(1, 0.0f), m_solid_angle_rule.assign(1, wf::kSolidAngleNever);
    }
    if (m_triangle_material.empty()) {  // no mesh: keep the triangle gathers in bounds too
        m_triangle_vertices.assign(3, 0), m_triangle_material.assign(1, 0);
        m_vx.assign(1, 0.0f), m_vy.assign(1, 0.0f), m_vz.assign(1, 0.0f);
        if (vertex_normals) m_nx.assign(1, 0.0f), m_ny.assign(1, 0.0f), m_nz.assign(1, 0.0f);
    }

    wf::KernelScene& k = m_kernel;
    k.rtc = scene.rtc_scene();
    k.geom_triangle_offset = m_geom_offset.data();
    k.geom_kind = m_geom_kind.data();
    k.geometry_count = int(m_geom_kind.size());
    k.triangle_material = m_triangle_material.data();
    k.sphere_hit = sphere_hit_for_kernel;
    k.sphere_user = &scene;
    k.triangle_vertices = m_triangle_vertices.data();
    k.vertex_x = m_vx.data(), k.vertex_y = m_vy.data(), k.vertex_z = m_vz.data();
    if (vertex_normals)
        k.vertex_normal_x = m_nx.data(), k.vertex_normal_y = m_ny.data(),
        k.vertex_normal_z = m_nz.data();
    k.kd_r = m_kd_r.data(), k.kd_g = m_kd_g.data(), k.kd_b = m_kd_b.data();
    k.ks_r = m_ks_r.data(), k.ks_g = m_ks_g.data(), k.ks_b = m_ks_b.data();
    k.shininess = m_shininess.data(), k.specular_probability = m_spec_p.data();
    k.material_is_ggx = m_material_is_ggx.data(), k.alpha = m_alpha.data();
    k.material_reflects = m_material_reflects.data();
    k.material_count = int(m_kd_r.size());
    if (scene.features.has_emissive_surfaces) {
        k.material_emission = m_emission.data();
        for (const SphereData& sphere : scene.spheres) m_sphere_material.push_back(sphere.material);
        if (m_sphere_material.empty()) m_sphere_material.assign(1, 0);  // gathers in bounds
        k.sphere_material = m_sphere_material.data();
    }
    const Camera& c = scene.camera;
    for (int i = 0; i < 3; ++i) {
        k.eye[i] = c.eye[i], k.cam_u[i] = c.u[i], k.cam_v[i] = c.v[i], k.cam_w[i] = c.w[i];
    }
    k.tan_half_x = c.tan_half_x, k.tan_half_y = c.tan_half_y;
    k.width = c.width, k.height = c.height;
    k.light_count = int(scene.lights.size());
    k.quad_light_count = int(scene.quad_light_count);
    k.light_position = m_light_position.data();
    k.light_intensity = m_light_intensity.data();
    k.light_attenuation = m_light_attenuation.data();
    k.light_directional = m_light_directional.data();
    k.quad_edge_ab = m_quad_ab.data(), k.quad_edge_ac = m_quad_ac.data();
    k.quad_normal = m_quad_normal.data(), k.quad_area = m_quad_area.data();
    k.quad_sample_error = m_quad_error.data();
    k.quad_solid_angle_rule = m_solid_angle_rule.data();
    k.quad_centre = m_quad_centre.data();
    k.quad_near_distance2 = m_quad_near_distance2.data();
    if (s.light_selection == LightSelection::Power && scene.lights.size() > 1) {
        const LightSampler& chooser = scene.light_sampler(LightSelection::Power);
        for (size_t i = 0; i < chooser.size(); ++i) {
            m_light_pmf.push_back(chooser.pmf(uint32_t(i)));
            // As a float: the kernel compares it with a float fraction.
            m_light_keep.push_back(float(chooser.keep(i)));
            m_light_alias.push_back(chooser.alias(i));
        }
        k.light_pmf = m_light_pmf.data(), k.light_keep = m_light_keep.data();
        k.light_alias = m_light_alias.data();
    }
    k.min_spherical_solid_angle = kMinSphericalSolidAngle;
    k.max_spherical_solid_angle = kMaxSphericalSolidAngle;
    k.light_samples = std::max(s.light_samples, 1);
    k.delta_lights = scene.delta_lights.data();
    k.delta_light_count = int(scene.delta_lights.size());
    if (s.light_stratify && k.light_samples > 1) {
        k.light_stratum = light_stratum_for_kernel;
        k.light_strata_side = strata_side(k.light_samples);
    }
    k.max_bounces = s.max_depth < 0 ? kMaxPathBounces : s.max_depth;
    k.nee_off = s.nee == NeeMode::Off;
    k.mis = s.nee == NeeMode::Mis;
    k.balance = s.mis_heuristic == MisHeuristic::Balance;
    k.mis_power = s.mis_power;
    k.brdf_sampling = s.importance_sampling == DirectionSampling::Brdf;
    k.hemisphere_sampling = s.importance_sampling == DirectionSampling::Hemisphere;
    k.russian_roulette = s.russian_roulette;
    k.rr_depth = s.rr_depth;
    k.centered_first_sample = s.sampler == SamplerKind::Centered;
    if (s.sampler == SamplerKind::Sobol)
        k.sobol_dim1_reversed = detail::kSobolDim1ReversedTable.data();
    k.seed = uint32_t(s.seed ^ (s.seed >> 32));
}

}  // namespace mist
