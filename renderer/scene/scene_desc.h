#pragma once
// Plain description of a scene, as the readers in formats/ produce it (the course .test format and
// mist's JSON format). Nothing here is built for rendering: scene_build.cpp turns a
// SceneDesc into the immutable runtime Scene. Everything is in world space except spheres,
// which keep an object-to-world transform so that ellipsoids are exact.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "renderer/math/mat4.h"
#include "renderer/math/rgb.h"
#include "renderer/math/vec.h"

namespace mist {

/// Where a description came from, for error messages ("scene.test:12"). line 0 = unknown.
struct SourceLocation {
    std::string file;
    int line = 0;
};

struct CameraDesc {
    Vec3f eye{0, 0, 5};
    Vec3f look_at{0, 0, 0};
    Vec3f up{0, 1, 0};
    float fovy_degrees = 45;  ///< vertical field of view
    int width = 640;
    int height = 480;
};

enum class BrdfKind : uint8_t { Phong, Ggx };

/// Surface appearance. Defaults are the course's (CSE 167/168 homework specs).
struct MaterialDesc {
    BrdfKind brdf = BrdfKind::Phong;
    Rgb diffuse{0, 0, 0};           ///< kd
    Rgb specular{0, 0, 0};          ///< ks (Phong) or F0 (GGX)
    float shininess = 1;            ///< Phong exponent s
    float roughness = 1;            ///< GGX alpha, used directly
    Rgb emission{0, 0, 0};          ///< radiance emitted by the surface (both sides)
    Rgb ambient{0.2f, 0.2f, 0.2f};  ///< raytracer only
    std::string name;               ///< as the scene file names it (JSON); may be empty

    bool operator==(const MaterialDesc&) const = default;
};

/// Triangles in world space. Winding is counter-clockwise: the geometric normal is
/// cross(v1 - v0, v2 - v0). `normals` is empty or holds one unit normal per position.
struct MeshDesc {
    std::vector<Vec3f> positions;
    std::vector<Vec3f> normals;
    std::vector<std::array<uint32_t, 3>> triangles;
    std::vector<uint32_t> triangle_materials;  ///< one index into SceneDesc::materials per triangle
    SourceLocation location;
};

/// Sphere `center`, `radius` in object space, placed by `world_from_object` (ellipsoids allowed).
struct SphereDesc {
    Vec3f center;
    float radius = 1;
    Mat4 world_from_object;
    uint32_t material = 0;
    SourceLocation location;
};

/// Parallelogram light with corners a, a+ab, a+ac, a+ab+ac and constant radiance. It emits on
/// one side only, towards -normalize(ab x ac), for every kind of ray; it is also geometry that
/// camera and bounce rays hit (a black, non-reflecting surface).
struct QuadLightDesc {
    Vec3f corner;
    Vec3f edge_ab;
    Vec3f edge_ac;
    Rgb radiance;
    SourceLocation location;
};

/// Point light: intensity / (c + l d + q d^2), the course's attenuation (default 1 0 0 = the
/// physically plain 1 / const; the inverse-square law is 0 0 1).
struct PointLightDesc {
    Vec3f position;
    Rgb intensity;
    Vec3f attenuation{1, 0, 0};  ///< constant, linear, quadratic
    SourceLocation location;
};

/// Directional light: `direction` points towards the light; irradiance-like colour, no falloff.
struct DirectionalLightDesc {
    Vec3f direction;
    Rgb radiance;
    SourceLocation location;
};

struct SceneDesc {
    CameraDesc camera;
    std::vector<MaterialDesc> materials;
    std::vector<MeshDesc> meshes;
    std::vector<SphereDesc> spheres;
    std::vector<QuadLightDesc> quad_lights;
    std::vector<PointLightDesc> point_lights;
    std::vector<DirectionalLightDesc> directional_lights;
    std::string output;  ///< default output file name, may be empty
    SourceLocation location;
};

}  // namespace mist
