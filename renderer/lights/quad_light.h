#pragma once
/**
 * Parallelogram area light with corners a, a+ab, a+ac, a+ab+ac and constant radiance Le,
 * emitting on one side only, towards n = -normalize(ab x ac) (the course convention), for light
 * samples and BSDF-sampled hits alike.
 *
 * Sampling is uniform in area; the area density 1/A becomes a solid-angle density
 * pdf = d^2 / (|cos theta_l| A) at the reference point (pbrt-v4 eq. 4.9 change of measure;
 * Embree tutorials/common/lights/quad_light.cpp).
 */
#include <cmath>

#include "renderer/lights/light_sample.h"
#include "renderer/math/float_error.h"
#include "renderer/util/force_inline.h"

namespace mist {

struct QuadLight {
    Vec3f corner, edge_ab, edge_ac;
    Vec3f normal;  ///< emitting direction
    float area = 0;
    Rgb radiance;
    /// How far along `normal` the traced quad lies in front of this one (a light flush with a
    /// wall, renderer/scene/scene_build.cpp); shadow rays must end short of it. Set it with
    /// set_trace_offset(), which keeps sample_error in step.
    float trace_offset = 0;
    /// The error bound of every sampled point: the rounding of the point (3 operations) and of
    /// the traced triangles' corners (1), plus the trace offset. A per-light constant.
    Vec3f sample_error;

    static QuadLight make(Vec3f a, Vec3f ab, Vec3f ac, Rgb radiance) {
        const Vec3f c = cross(ab, ac);
        const float len = length(c);
        QuadLight q{a, ab, ac, -c / len, len, radiance, 0, {}};
        q.set_trace_offset(0);
        return q;
    }

    void set_trace_offset(float offset) {
        trace_offset = offset;
        sample_error = gamma_bound(4) * (abs(corner) + abs(edge_ab) + abs(edge_ac)) +
                       abs(normal) * trace_offset;
    }

    /// Le leaving the light's surface along `w` (w points away from the light).
    Rgb emitted(Vec3f w) const { return dot(w, normal) > 0 ? radiance : Rgb{}; }

    /// Solid-angle density of sampling `y` on the light from `p`.
    float pdf_solid_angle(Vec3f p, Vec3f y) const {
        const Vec3f d = y - p;
        const float dist2 = dot(d, d);
        if (!(dist2 > 0)) return 0.0f;
        const float cos_l = -dot(d, normal) / std::sqrt(dist2);
        return cos_l > 0 ? dist2 / (cos_l * area) : 0.0f;
    }

    /// \param u uniform point in [0,1)^2 (possibly stratified by the caller).
    MIST_FORCE_INLINE LightSample sample(Vec3f p, Vec2f u) const {
        LightSample s;
        s.position = corner + edge_ab * u.x + edge_ac * u.y;
        s.position_error = sample_error;
        const Vec3f d = s.position - p;
        const float dist2 = dot(d, d);
        if (!(dist2 > 0)) return {};
        s.distance = std::sqrt(dist2);
        s.wi = d / s.distance;
        const float cos_l = -dot(s.wi, normal);
        if (!(cos_l > 0)) return {};
        s.normal = normal;
        s.radiance = radiance;
        s.pdf = dist2 / (cos_l * area);
        return s;
    }

    float power() const { return luminance(radiance) * area * kPi; }
};

}  // namespace mist
