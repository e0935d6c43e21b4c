#pragma once
/**
 * Parallelogram area light with corners a, a+ab, a+ac, a+ab+ac and constant radiance Le,
 * emitting on one side only, towards n = -normalize(ab x ac) (the course convention), for light
 * samples and BSDF-sampled hits alike.
 *
 * Sampling is uniform in area; the area density 1/A becomes a solid-angle density
 * pdf = d^2 / (|cos theta_l| A) at the reference point (pbrt-v4 eq. 4.9 change of measure;
 * Embree tutorials/common/lights/quad_light.cpp). With QuadLightSampling::SolidAngle a
 * rectangular light is sampled uniformly in the solid angle it subtends instead
 * (spherical_rectangle.h), pdf = 1 / solid angle, where that angle is between
 * kMinSphericalSolidAngle and kMaxSphericalSolidAngle (pbrt-v4's limits: below, float
 * precision of the construction; above, nearly a hemisphere); elsewhere, and for
 * parallelograms that are not rectangles, by area. QuadLightSampling::Auto pays for the
 * solid-angle set-up only where it matters: at points on the emitting side within one longest
 * edge L of the light's centre. Farther away the area density in solid angle, d^3 / (h A) at
 * height h, varies by less than 1.5^1.5 ~ 1.8x over a square light seen from its axis, and
 * area samples cost half as much (Cycles makes a similar near/far choice for its triangle
 * lights: solid angle where the longest edge exceeds the distance to the light's plane).
 * sample() and pdf_solid_angle() apply the same rule, so MIS sees the density that was sampled.
 */
#include <algorithm>
#include <cmath>

#include "renderer/lights/light_sample.h"
#include "renderer/lights/spherical_rectangle.h"
#include "renderer/math/float_error.h"
#include "renderer/util/force_inline.h"

namespace mist {

/// How a quad light is sampled for next-event estimation (the `quad_light_sampling` setting).
enum class QuadLightSampling : uint8_t { Area, SolidAngle, Auto };

inline constexpr float kMinSphericalSolidAngle = 3e-4f;
inline constexpr float kMaxSphericalSolidAngle = 6.22f;

struct QuadLight {
    Vec3f corner, edge_ab, edge_ac;
    Vec3f normal;  ///< emitting direction
    float area = 0;
    Rgb radiance;
    /// Edges orthogonal (to float precision): QuadLightSampling::SolidAngle applies.
    bool rectangle = false;
    /// QuadLightSampling::Auto samples solid angle within sqrt(near_distance2) (the longest
    /// edge) of the centre (file comment).
    Vec3f centre;
    float near_distance2 = 0;

    static QuadLight make(Vec3f a, Vec3f ab, Vec3f ac, Rgb radiance) {
        const Vec3f c = cross(ab, ac);
        const float len = length(c);
        QuadLight q;
        q.corner = a, q.edge_ab = ab, q.edge_ac = ac;
        q.normal = -c / len;
        q.area = len;
        q.radiance = radiance;
        q.rectangle = std::abs(dot(ab, ac)) <= 1e-6f * length(ab) * length(ac);
        q.centre = a + 0.5f * (ab + ac);
        q.near_distance2 = std::max(dot(ab, ab), dot(ac, ac));
        q.set_trace_offset(0);
        return q;
    }

    /// How far along `normal` the traced quad lies in front of this one (a light flush with a
    /// wall, renderer/scene/scene_build.cpp); shadow rays must end short of it.
    float trace_offset() const { return m_trace_offset; }
    /// The error bound of every sampled point (see m_sample_error).
    const Vec3f& sample_error() const { return m_sample_error; }
    /// Sets trace_offset() and the sample error bound, which includes it.
    void set_trace_offset(float offset) {
        m_trace_offset = offset;
        m_sample_error = gamma_bound(4) * (abs(corner) + abs(edge_ab) + abs(edge_ac)) +
                         abs(normal) * m_trace_offset;
    }

    /// Le leaving the light's surface along `w` (w points away from the light).
    Rgb emitted(Vec3f w) const { return dot(w, normal) > 0 ? radiance : Rgb{}; }

    /// The spherical-rectangle set-up from `p` when `mode` samples solid angle there (see the
    /// file comment), else solid_angle 0 (sample by area).
    SphericalRectangle solid_angle_setup(Vec3f p, QuadLightSampling mode) const {
        if (mode == QuadLightSampling::Area || !rectangle) return {};
        if (mode == QuadLightSampling::Auto) {
            const Vec3f from_centre = p - centre;
            if (!(dot(p - corner, normal) > 0 && dot(from_centre, from_centre) < near_distance2))
                return {};
        }
        SphericalRectangle r = spherical_rectangle(p, corner, edge_ab, edge_ac);
        if (!(r.solid_angle >= kMinSphericalSolidAngle && r.solid_angle <= kMaxSphericalSolidAngle))
            r.solid_angle = 0;
        return r;
    }

    /// Solid-angle density of sampling `y` on the light from `p`.
    float pdf_solid_angle(Vec3f p, Vec3f y, QuadLightSampling mode) const {
        const Vec3f d = y - p;
        const float dist2 = dot(d, d);
        if (!(dist2 > 0)) return 0.0f;
        const float cos_l = -dot(d, normal) / std::sqrt(dist2);
        if (!(cos_l > 0)) return 0.0f;
        const SphericalRectangle r = solid_angle_setup(p, mode);
        return r.solid_angle > 0 ? 1.0f / r.solid_angle : dist2 / (cos_l * area);
    }

    /// \param u uniform point in [0,1)^2 (possibly stratified by the caller).
    /// \param mode the job's quad_light_sampling: required, so that no caller samples by one
    /// rule while pdf_solid_angle() weights by another.
    MIST_FORCE_INLINE LightSample sample(Vec3f p, Vec2f u, QuadLightSampling mode) const {
        LightSample s;
        const SphericalRectangle r = solid_angle_setup(p, mode);
        if (r.solid_angle > 0) u = sample_spherical_rectangle(r, u);
        // The point on the exact quad for both rules, so its error bound is the same.
        s.position = corner + edge_ab * u.x + edge_ac * u.y;
        s.position_error = m_sample_error;
        const Vec3f d = s.position - p;
        const float dist2 = dot(d, d);
        if (!(dist2 > 0)) return {};
        s.distance = std::sqrt(dist2);
        s.wi = d / s.distance;
        const float cos_l = -dot(s.wi, normal);
        if (!(cos_l > 0)) return {};
        s.normal = normal;
        s.radiance = radiance;
        s.pdf = r.solid_angle > 0 ? 1.0f / r.solid_angle : dist2 / (cos_l * area);
        return s;
    }

    float power() const { return luminance(radiance) * area * kPi; }

  private:
    float m_trace_offset = 0;
    /// The error bound of every sampled point: the rounding of the point (3 operations) and of
    /// the traced triangles' corners (1), plus the trace offset. A per-light constant, kept in
    /// step with m_trace_offset by set_trace_offset().
    Vec3f m_sample_error;
};

}  // namespace mist
