#pragma once
// The runtime scene: immutable flat arrays plus the Embree BVH. Built once from a SceneDesc by
// build_scene() (scene_build.cpp) and shared read-only by every render thread.
#include <embree3/rtcore.h>

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "renderer/lights/light.h"
#include "renderer/lights/light_sampler.h"
#include "renderer/materials/material.h"
#include "renderer/scene/camera.h"
#include "renderer/scene/ray.h"
#include "renderer/scene/ray_log.h"
#include "renderer/scene/scene_desc.h"
#include "renderer/scene/surface_hit.h"

namespace mist {

struct MeshData {
    std::vector<Vec3f> positions;
    std::vector<Vec3f> normals;  ///< empty, or one per position
    std::vector<std::array<uint32_t, 3>> triangles;
    std::vector<uint32_t> triangle_materials;
    /// Unit geometric normal per triangle, normalize(cross(v1 - v0, v2 - v0)), computed once at
    /// build time rather than at every hit.
    std::vector<Vec3f> face_normals;
};

struct SphereData {
    Mat4 world_from_object;
    Mat4 object_from_world;
    Vec3f center;
    float radius = 1;
    uint32_t material = 0;
};

enum class GeometryKind : uint8_t { Mesh, Spheres, QuadLights };

/// What one Embree geomID refers to.
struct GeometryRecord {
    GeometryKind kind = GeometryKind::Mesh;
    uint32_t index = 0;  ///< mesh index for meshes; unused otherwise
};

/// Which features a scene uses, so the integrators can skip work it does not need.
struct SceneFeatures {
    bool has_area_lights = false;
    bool has_delta_lights = false;
    bool has_emissive_surfaces = false;  ///< emission on ordinary geometry (not light-sampled)
    bool only_lambert = false;           ///< every material that reflects is Lambertian
    size_t triangle_count = 0;
};

/// Counters a render thread accumulates; merged per tile.
struct TraceCounters {
    uint64_t rays = 0;
    RayLog* log = nullptr;  ///< not null: every ray traced is appended (mist bench's replay)
};

class Scene {
  public:
    Scene() = default;
    ~Scene();
    Scene(const Scene&) = delete;
    Scene& operator=(const Scene&) = delete;

    Camera camera;
    std::vector<Material> materials;
    std::vector<Light> lights;  ///< quad lights first: light k is quad light k
    uint32_t quad_light_count = 0;
    std::vector<uint32_t> delta_lights;  ///< indices of point and directional lights
    SceneFeatures features;
    float bounding_radius = 1;

    const LightSampler& light_sampler(LightSelection s) const {
        return s == LightSelection::Power ? m_power_sampler : m_uniform_sampler;
    }

    /// Closest hit. `coherent` marks camera rays (Embree's coherent context hint).
    bool intersect(const Ray& ray, SurfaceHit& hit, TraceCounters& counters,
                   bool coherent = false) const;
    /// Closest hits of `count` (1 to kPacketSize) coherent rays, traced as one rtcIntersect8
    /// packet: found[i] tells whether rays[i] hit, and then hits[i] is what intersect() gives.
    static constexpr int kPacketSize = kRayPacketSize;
    void intersect_packet(const Ray* rays, int count, SurfaceHit* hits, bool* found,
                          TraceCounters& counters) const;
    /// Any hit in (tnear, tfar).
    bool occluded(const Ray& ray, TraceCounters& counters) const;

    // Data the Embree callbacks and hit reconstruction read.
    std::vector<MeshData> meshes;
    std::vector<SphereData> spheres;
    std::vector<GeometryRecord> geometries;  ///< by geomID
    uint32_t light_surface_material = 0;
    RTCScene rtc_scene() const { return m_rtc; }  ///< for tracing without shading (mist bench)

  private:
    friend std::unique_ptr<Scene> build_scene(const SceneDesc& desc);
    /// The hit on primitive `prim` of geometry `geom_id` at (u, v), t along `ray`.
    void rebuild_hit(const Ray& ray, uint32_t geom_id, uint32_t prim, float u, float v, float t,
                     SurfaceHit& hit) const;
    RTCScene m_rtc = nullptr;
    LightSampler m_uniform_sampler;
    LightSampler m_power_sampler;
};

/// Builds the runtime scene. Throws std::invalid_argument for an inconsistent description (the
/// formats/ readers validate first, so this is a last line of defence) and std::runtime_error when
/// Embree fails.
std::unique_ptr<Scene> build_scene(const SceneDesc& desc);

/// Registers the sphere user geometry with Embree (sphere_geometry.cpp).
RTCGeometry make_sphere_geometry(RTCDevice device, const std::vector<SphereData>& spheres);

/// Rebuilds the hit point and normal on sphere `prim` for a ray that hit it at `t`.
void sphere_hit(const SphereData& s, const Ray& ray, float t, SurfaceHit& hit);

}  // namespace mist
