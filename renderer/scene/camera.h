#pragma once
/**
 * Pinhole camera of the course: eye, look-at point, up vector and vertical field of view.
 * Pixel (i, j) covers [i, i+1] x [j, j+1] with row 0 at the top; a film position (x, y) maps
 * to the direction  a u + b v - w  with  a = tan(fovx/2) (x - W/2) / (W/2),
 * b = tan(fovy/2) (H/2 - y) / (H/2),  w = normalize(eye - look_at), u = normalize(up x w),
 * v = w x u, and tan(fovx/2) = tan(fovy/2) W / H.
 */
#include <cmath>

#include "renderer/scene/ray.h"
#include "renderer/scene/scene_desc.h"

namespace mist {

struct Camera {
    Vec3f eye, u, v, w;
    float tan_half_x = 1, tan_half_y = 1;
    int width = 1, height = 1;

    static Camera make(const CameraDesc& d) {
        Camera c;
        c.eye = d.eye;
        c.w = normalize(d.eye - d.look_at);
        c.u = normalize(cross(d.up, c.w));
        c.v = cross(c.w, c.u);
        c.width = d.width;
        c.height = d.height;
        c.tan_half_y = std::tan(d.fovy_degrees * (kPi / 360.0f));
        c.tan_half_x = c.tan_half_y * float(d.width) / float(d.height);
        return c;
    }

    /// Primary ray through film position (x, y) in pixels.
    Ray generate_ray(float x, float y) const {
        const float half_w = 0.5f * float(width), half_h = 0.5f * float(height);
        const float a = tan_half_x * (x - half_w) / half_w;
        const float b = tan_half_y * (half_h - y) / half_h;
        return {eye, normalize(u * a + v * b - w)};
    }
};

}  // namespace mist
