#pragma once
// The interface of the 8-wide wavefront kernel (wavefront_kernel.cpp and its stage headers,
// renderer/wavefront/*_lanes.h; settings kernel=wavefront, wavefront_render.h). Plain data only:
// that file is compiled for AVX2 and FMA and includes nothing of mist's but templates it
// instantiates for its vectors only (sampling/ggx_terms.h), so that no inline function of
// mist's, the standard library's or TBB's is ever compiled twice with different instruction sets
// (the linker would keep one copy for both translation units).
#include <embree3/rtcore.h>

#include <cstddef>
#include <cstdint>

namespace mist_wavefront {

/// What the kernel can render: triangle meshes (flat, or shaded with interpolated vertex
/// normals) and spheres, modified Phong, GGX and Lambert materials, point lights (the course's
/// attenuation), directional lights and quad lights (sampled by area, or by solid angle as
/// mist's spherical_rectangle.h does it where mist's rule says so), picked uniformly or by power, a
/// pinhole camera, NEE off, on or MIS (balance or power heuristic) with any number of light
/// samples, stratified or not (under NEE off, every delta light once per vertex), hemisphere,
/// cosine or BSDF bounces, Russian roulette, independent or Sobol' samples, emissive surfaces
/// (found by rays only, as in mist: they are not lights to sample), technique AOVs (TileFilms).
struct KernelScene {
    RTCScene rtc = nullptr;
    /// By geomID: first triangle in the tables, and what the geometry is (GeometryKindCode:
    /// the quad lights' primitives 2k and 2k + 1 are light k).
    const uint32_t* geom_triangle_offset = nullptr;
    const int32_t* geom_kind = nullptr;
    int geometry_count = 0;
    const uint32_t* triangle_vertices = nullptr;  ///< 3 global vertex indices per triangle
    const float* vertex_x = nullptr;
    const float* vertex_y = nullptr;
    const float* vertex_z = nullptr;
    /// Per vertex, its shading normal (unit, or zero where its mesh has none: flat there), as
    /// mist's Scene::rebuild_hit interpolates it. Null: no mesh has vertex normals.
    const float* vertex_normal_x = nullptr;
    const float* vertex_normal_y = nullptr;
    const float* vertex_normal_z = nullptr;
    const uint32_t* triangle_material = nullptr;  ///< per triangle
    /// Per material: mist's modified Phong (Lambert is ks = 0): kd, ks, the exponent and the
    /// probability of sampling the specular lobe (Phong::make's).
    const float* kd_r = nullptr;
    const float* kd_g = nullptr;
    const float* kd_b = nullptr;
    const float* ks_r = nullptr;
    const float* ks_g = nullptr;
    const float* ks_b = nullptr;
    const float* shininess = nullptr;
    const float* specular_probability = nullptr;
    /// Per material: 1 for mist's GGX (kd, ks = F0, specular_probability as Ggx::make's, and
    /// alpha), 0 for Phong.
    const int32_t* material_is_ggx = nullptr;
    const int32_t* material_reflects = nullptr;  ///< mist's Material::reflects(): not black
    const float* alpha = nullptr;
    /// Per material, 3 floats: its emitted radiance (mist's Material::emission). Null: nothing
    /// is emissive but the quad lights.
    const float* material_emission = nullptr;
    int material_count = 0;
    float eye[3], cam_u[3], cam_v[3], cam_w[3];
    float tan_half_x = 1, tan_half_y = 1;
    int width = 1, height = 1;
    /// Lights, 3 floats per light and field unless said: quad lights first (light k is quad
    /// light k, as in mist), then point and directional lights in the scene's order.
    int light_count = 0;
    int quad_light_count = 0;
    /// point: position; directional: unit direction towards the light; quad: corner
    const float* light_position = nullptr;
    const float* light_intensity = nullptr;      ///< point: intensity; otherwise radiance
    const float* light_attenuation = nullptr;    ///< point: constant, linear, quadratic
    const int32_t* light_directional = nullptr;  ///< 1 per light: 1 for a directional light
    const float* quad_edge_ab = nullptr;
    const float* quad_edge_ac = nullptr;
    const float* quad_normal = nullptr;        ///< the emitting side
    const float* quad_area = nullptr;          ///< 1 per quad light
    const float* quad_sample_error = nullptr;  ///< mist's bound on a sampled point's error
    /// Per quad light, where mist samples it by solid angle (quad_light.h): kSolidAngleNever,
    /// kSolidAngleAlways, or kSolidAngleNear (QuadLightSampling::Auto: on the emitting side
    /// within sqrt(quad_near_distance2) of quad_centre).
    const int32_t* quad_solid_angle_rule = nullptr;
    const float* quad_centre = nullptr;
    const float* quad_near_distance2 = nullptr;
    /// Light selection by power (mist's LightSampler, Walker's alias table): per light its
    /// probability, and per bucket the probability of keeping its own light and the light it
    /// gives the rest to. Null: lights picked uniformly.
    const float* light_pmf = nullptr;
    const float* light_keep = nullptr;
    const uint32_t* light_alias = nullptr;
    /// quad_light.h's kMinSphericalSolidAngle and kMaxSphericalSolidAngle: where the rule above
    /// applies but the solid angle is outside them, mist samples the light by area.
    float min_spherical_solid_angle = 0;
    float max_spherical_solid_angle = 0;
    /// A sphere's hit rebuilt by mist's own sphere_hit (a scalar call per lane that hit one):
    /// point, its error bound, unit normal, material.
    void (*sphere_hit)(const void* user, uint32_t prim, const float origin[3],
                       const float direction[3], float t, float p[3], float p_error[3],
                       float normal[3], uint32_t* material) = nullptr;
    const void* sphere_user = nullptr;
    /// Per sphere (the primitives of the one sphere geometry), its material: for the emission of
    /// the last bounce's hits, which are not rebuilt. Null where material_emission is.
    const uint32_t* sphere_material = nullptr;
    /// Light samples per vertex (NEE on or MIS). With light_stratify and more than one, mist's
    /// stratified_2d: sample k < side^2 (side^2 the largest square not above light_samples; the
    /// rest are not stratified) lies in cell (k mod side, k / side) of a side x side grid, and
    /// light_stratum gives that cell's column and row and the bounds (lo, hi) of its x and y,
    /// once per sample and round. Null: not stratified.
    int light_samples = 1;
    /// Under NEE off, the rows of the delta (point and directional) lights, each sampled once
    /// at every vertex as mist does there.
    const uint32_t* delta_lights = nullptr;
    int delta_light_count = 0;
    void (*light_stratum)(int side, int k, float cell[6]) = nullptr;
    int light_strata_side = 1;
    int max_bounces = 5;
    bool nee_off = false;              ///< no light samples: emission found by bounces counts fully
    bool mis = false;                  ///< MIS (else NEE on: emission found by bounces counts 0)
    bool balance = false;              ///< MIS weights: balance heuristic (else power)
    float mis_power = 2.0f;            ///< the power heuristic's beta
    bool brdf_sampling = false;        ///< bounces by the BSDF's own sampling (else cosine)
    bool hemisphere_sampling = false;  ///< bounces uniform over the hemisphere (else cosine)
    bool russian_roulette = false;     ///< after each bounce from depth rr_depth on
    int rr_depth = 0;
    bool centered_first_sample = false;  ///< sample 0 of a pixel through its centre
    /// sampler=sobol: mist's table of Sobol' dimension 1, bit-reversed, per index byte (sobol.h,
    /// 1024 entries); null: the independent counter hash.
    const uint32_t* sobol_dim1_reversed = nullptr;
    uint32_t seed = 0;
    /// Trace each lane's ray alone (rtcIntersect1 / rtcOccluded1) instead of as an 8-ray
    /// packet: the shading stays 8-wide, so this separates the two.
    bool single_rays = false;
};

/// Per-pixel sample count, sum and sum of squares, in double: an update is three adds and
/// three fused multiply-adds, with no division in the chain of one pixel's updates (the lanes
/// of a packet mostly hold samples of the same pixel). wavefront_render.cpp turns them into
/// mist's mean and M2.
struct PixelAccumulator {
    uint32_t count;
    double sum[3];
    double sum_sq[3];
};

enum GeometryKindCode : int32_t {
    kGeometryMesh = 0,
    kGeometryQuadLights = 1,
    kGeometrySpheres = 2
};

enum SolidAngleRule : int32_t { kSolidAngleNever = 0, kSolidAngleAlways = 1, kSolidAngleNear = 2 };

enum RecordedKind : uint8_t { kRecordedCamera = 0, kRecordedBounce = 1, kRecordedShadow = 2 };

/// Rays recorded for the replay, into storage the caller owns (no allocation in the kernel).
struct RayRecord {
    RTCRay* rays = nullptr;
    uint8_t* kinds = nullptr;
    size_t capacity = 0;
    size_t size = 0;
};

/// One tile's share of a pass: samples [first_sample, first_sample + sample_count) of the
/// pixels of [x0, x1) x [y0, y1) (image coordinates) that `active` sets. `active` (null: all)
/// covers the film's window, row-major, `active_width` wide from image pixel
/// (active_x0, active_y0).
struct TileRequest {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    uint32_t first_sample = 0, sample_count = 0;
    const uint8_t* active = nullptr;
    int active_x0 = 0, active_y0 = 0, active_width = 0;
};

struct TileResult {
    uint64_t rays = 0;
    uint64_t samples = 0;  ///< camera samples taken, valid or not
    /// Samples dropped (not finite and non-negative), by kind, as mist's tile loop counts them,
    /// and the first of them in (sample, pixel) order (pixel -1: none).
    uint64_t nan = 0, inf = 0, negative = 0;
    int64_t first_invalid_pixel = -1;
    uint32_t first_invalid_sample = 0;
};

/// A tile's films, each the tile's pixels, row-major, x1 - x0 wide, zeroed by the caller: the
/// radiance, and the technique AOVs (mist's RadianceSample::nee and ::bsdf: light samples, and
/// emission found by bounces) or null for none.
struct TileFilms {
    PixelAccumulator* radiance = nullptr;
    PixelAccumulator* nee = nullptr;
    PixelAccumulator* bsdf = nullptr;
};

/// Renders `request` into `films`, 8 paths at a time; a lane whose path ends takes the tile's
/// next sample. Each sample's random numbers depend only on (seed, pixel, sample index).
/// `record`, when not null, gets every ray traced until it is full.
TileResult render_tile(const KernelScene& scene, const TileRequest& request, const TileFilms& films,
                       RayRecord* record);

/// The random numbers that render_tile draws for samples `sample` of `pixel` (y * width + x)
/// at dimension `dim`: a 2D draw (dimensions dim and dim + 1) in x and y, or with `pair` false
/// a 1D draw in x (y = 0). For tests of the Sobol' nets.
void sample_numbers(const KernelScene& scene, uint32_t pixel, const uint32_t sample[8],
                    uint32_t dim, bool pair, float x[8], float y[8]);

/// The solid angle by which render_tile samples quad light `light[l]` from point
/// (px[l], py[l], pz[l]) for each of 8 lanes l where the light's rule (quad_solid_angle_rule)
/// says so, 0 where it samples the light by area, and (u1[l], u2[l]) warped there to the
/// sample's fractions of the edges ab and ac. For tests against mist's spherical_rectangle.h.
void quad_solid_angle_lanes(const KernelScene& scene, const int32_t light[8], const float px[8],
                            const float py[8], const float pz[8], float u1[8], float u2[8],
                            float solid_angle[8]);

}  // namespace mist_wavefront
