#pragma once
// mist's scene and settings as the flat tables that the 8-wide wavefront kernel reads
// (wavefront_kernel.h), and what that kernel cannot render.
#include <cstdint>
#include <string>
#include <vector>

#include "renderer/render_settings.h"
#include "renderer/scene/scene.h"
#include "renderer/wavefront/wavefront_kernel.h"

namespace mist {

/// Why the wavefront kernel cannot render `scene` with `settings` the way mist's path tracer
/// does, or empty when it can. (It also needs a CPU with AVX2 and FMA: wavefront_available().)
std::string wavefront_unsupported(const Scene& scene, const RenderSettings& settings);

/// The kernel's tables for one scene and one set of settings, and the KernelScene that points
/// into them (and at `scene`, which must outlive this).
class WavefrontScene {
  public:
    WavefrontScene(const Scene& scene, const RenderSettings& settings);
    WavefrontScene(const WavefrontScene&) = delete;
    WavefrontScene& operator=(const WavefrontScene&) = delete;

    const mist_wavefront::KernelScene& kernel() const { return m_kernel; }
    mist_wavefront::KernelScene& kernel() { return m_kernel; }

  private:
    std::vector<uint32_t> m_geom_offset, m_triangle_vertices, m_triangle_material;
    std::vector<int32_t> m_geom_kind, m_material_is_ggx, m_material_reflects, m_solid_angle_rule,
        m_light_directional;
    std::vector<float> m_vx, m_vy, m_vz, m_nx, m_ny, m_nz, m_kd_r, m_kd_g, m_kd_b, m_ks_r, m_ks_g,
        m_ks_b, m_shininess, m_spec_p, m_alpha, m_light_position, m_light_intensity,
        m_light_attenuation, m_quad_ab, m_quad_ac, m_quad_normal, m_quad_area, m_quad_error,
        m_quad_centre, m_quad_near_distance2, m_light_pmf, m_light_keep, m_emission;
    std::vector<uint32_t> m_light_alias, m_sphere_material;
    mist_wavefront::KernelScene m_kernel;
};

}  // namespace mist
