#pragma once
// Numeric sanity of scene descriptions, shared by the readers in formats/ (which locate the problem
// in the user's file) and build_scene() (the last line of defence). Every input number is
// already finite when these run; what they catch is finite input whose products are not floats:
// a transform taking a vertex, sphere or light to infinity, a light whose area or power
// overflows, a sphere whose radius^2 overflows (its intersection would silently miss). Each
// returns nullptr when the object is fine, or what is wrong with it.
#include <cmath>

#include "renderer/math/rgb.h"
#include "renderer/scene/scene_desc.h"

namespace mist {

inline bool is_finite(const Mat4& m) {
    for (const auto& row : m.m)
        for (float v : row)
            if (!std::isfinite(v)) return false;
    return true;
}

inline const char* vertex_problem(Vec3f world) {
    return is_finite(world) ? nullptr : "vertex position is not finite (the transform overflows)";
}

inline const char* sphere_problem(const SphereDesc& s) {
    if (!is_finite(s.world_from_object)) return "sphere transform is not finite (overflow)";
    // The intersection squares the radius and object-space distances.
    if (!std::isfinite(4 * s.radius * s.radius)) return "sphere radius is not finite squared";
    for (int corner = 0; corner < 8; ++corner) {
        const Vec3f p =
            s.center + Vec3f{corner & 1 ? s.radius : -s.radius, corner & 2 ? s.radius : -s.radius,
                             corner & 4 ? s.radius : -s.radius};
        if (!is_finite(s.world_from_object.apply_point(p)))
            return "sphere extent is not finite in world space (the transform overflows)";
    }
    return nullptr;
}

inline const char* quad_light_problem(const QuadLightDesc& q) {
    const Vec3f far = q.corner + q.edge_ab + q.edge_ac;
    if (!is_finite(q.corner) || !is_finite(q.edge_ab) || !is_finite(q.edge_ac) || !is_finite(far))
        return "quad light corners are not finite (overflow)";
    const float area = length(cross(q.edge_ab, q.edge_ac));
    if (!std::isfinite(area)) return "quad light area is not finite (overflow)";
    if (!std::isfinite(luminance(q.radiance) * area * kPi))
        return "quad light power (radiance x area x pi) is not finite";
    return nullptr;
}

inline const char* point_light_problem(const PointLightDesc& p) {
    if (!is_finite(p.position)) return "point light position is not finite (overflow)";
    if (!std::isfinite(4 * kPi * luminance(p.intensity)))
        return "point light power (4 pi x intensity) is not finite";
    return nullptr;
}

inline const char* directional_light_problem(const DirectionalLightDesc& d) {
    if (!std::isfinite(length(d.direction)))
        return "directional light direction is not finite in length (overflow)";
    return nullptr;
}

inline const char* camera_problem(const CameraDesc& c) {
    if (!is_finite(c.eye) || !is_finite(c.look_at) || !is_finite(c.up))
        return "camera is not finite (overflow)";
    if (!std::isfinite(length(c.look_at - c.eye)) || !std::isfinite(length(c.up)))
        return "camera eye, look-at point and up vector overflow (too far apart or too long)";
    return nullptr;
}

}  // namespace mist
