#pragma once
// What every integrator shares: the per-sample result, the shading point set-up and the
// sampling of bounce directions (uniform hemisphere, cosine or the BSDF's own). The
// integrators themselves live beside this file, one per header, chosen once per render pass.
#include "renderer/film/film.h"
#include "renderer/math/frame.h"
#include "renderer/render_settings.h"
#include "renderer/sampling/mis.h"
#include "renderer/sampling/sampler.h"
#include "renderer/scene/scene.h"

namespace mist {

/// One camera sample's radiance and, for the technique AOVs, the MIS-weighted contributions of
/// light sampling (`nee`) and BSDF sampling (`bsdf`). L = directly seen emission + nee + bsdf.
struct RadianceSample {
    Rgb L;
    Rgb nee;
    Rgb bsdf;
};

/// A camera ray and what it hit. The tile loop traces camera rays in packets
/// (Scene::intersect_packet), so every integrator starts from here rather than from a ray.
struct CameraHit {
    Ray ray;
    bool found = false;
    SurfaceHit hit;  ///< meaningful when found
};

/// State an integrator needs besides the ray: read-only scene and settings, per-thread
/// counters.
struct IntegratorContext {
    const Scene& scene;
    const RenderSettings& settings;
    TraceCounters& counters;
};

/// A surface point ready for shading: normals turned towards the viewer, frame around the
/// shading normal, wo in that frame.
struct ShadingPoint {
    Vec3f p;
    Vec3f p_error;  ///< see SurfaceHit::p_error
    Vec3f ng;       ///< geometric normal on the viewer's side
    Frame frame;
    Vec3f wo;  ///< local
    const Material* material = nullptr;
};

inline ShadingPoint make_shading_point(const Scene& scene, const SurfaceHit& hit, Vec3f wo_world) {
    ShadingPoint sp;
    sp.p = hit.p;
    sp.p_error = hit.p_error;
    const bool flip = dot(hit.ng, wo_world) < 0;
    sp.ng = flip ? -hit.ng : hit.ng;
    Vec3f ns = flip ? -hit.ns : hit.ns;
    // An interpolated normal can face away from the viewer near silhouettes; fall back to the
    // geometric normal there rather than shade a back face.
    if (dot(ns, wo_world) <= 0) ns = sp.ng;
    sp.frame = Frame::from_normal(ns);
    sp.wo = sp.frame.to_local(wo_world);
    sp.material = &scene.materials[hit.material];
    return sp;
}

/// Radiance emitted by the hit surface towards `w` (w points away from the surface).
inline Rgb surface_emission(const Scene& scene, const SurfaceHit& hit, Vec3f w) {
    if (hit.light >= 0) return scene.lights[uint32_t(hit.light)].quad.emitted(w);
    return scene.materials[hit.material].emission;
}

/// How the path kernels call the BSDF: through the material's type switch (AnyBsdf), or, when
/// the scene analysis found only Lambertian reflectors, straight into Lambert (LambertBsdf).
struct AnyBsdf {
    static Rgb eval(const Material& m, Vec3f wo, Vec3f wi) { return m.eval(wo, wi); }
    static float pdf(const Material& m, Vec3f wo, Vec3f wi) { return m.pdf(wo, wi); }
    static BsdfSample sample(const Material& m, Vec3f wo, float u_lobe, Vec2f u) {
        return m.sample(wo, u_lobe, u);
    }
};
struct LambertBsdf {
    static Rgb eval(const Material& m, Vec3f wo, Vec3f wi) { return m.lambert.eval(wo, wi); }
    static float pdf(const Material& m, Vec3f wo, Vec3f wi) { return m.lambert.pdf(wo, wi); }
    static BsdfSample sample(const Material& m, Vec3f wo, float, Vec2f u) {
        return m.lambert.sample(wo, u);
    }
};

struct DirectionSample {
    Vec3f wi;    ///< local
    Rgb weight;  ///< eval / pdf
    float pdf = 0;
};

/// Solid-angle pdf of the bounce-direction technique `s` for local `wi`.
template <class Bsdf = AnyBsdf>
inline float direction_pdf(DirectionSampling s, const Material& m, Vec3f wo, Vec3f wi) {
    switch (s) {
        case DirectionSampling::Hemisphere:
            return uniform_hemisphere_pdf(wi.z);
        case DirectionSampling::Cosine:
            return cosine_hemisphere_pdf(wi.z);
        case DirectionSampling::Brdf:
            return Bsdf::pdf(m, wo, wi);
    }
    return 0.0f;
}

/// Draws a bounce direction with technique `s`. Always consumes three dimensions.
template <class Bsdf = AnyBsdf>
inline DirectionSample sample_direction(DirectionSampling s, const Material& m, Vec3f wo,
                                        Sampler& sampler) {
    const float u_lobe = sampler.next_1d_if(s == DirectionSampling::Brdf && m.chooses_lobe());
    const Vec2f u = sampler.next_2d();
    DirectionSample d;
    switch (s) {
        case DirectionSampling::Hemisphere:
            d.wi = sample_uniform_hemisphere(u);
            d.pdf = uniform_hemisphere_pdf(d.wi.z);
            break;
        case DirectionSampling::Cosine:
            d.wi = sample_cosine_hemisphere(u);
            d.pdf = cosine_hemisphere_pdf(d.wi.z);
            break;
        case DirectionSampling::Brdf: {
            const BsdfSample bs = Bsdf::sample(m, wo, u_lobe, u);
            return {bs.wi, bs.weight, bs.pdf};
        }
    }
    if (d.pdf > 0) d.weight = Bsdf::eval(m, wo, d.wi) / d.pdf;
    return d;
}

inline float mis_weight(const RenderSettings& s, float pdf_this, float pdf_other) {
    return s.mis_heuristic == MisHeuristic::Balance
               ? balance_heuristic(pdf_this, pdf_other)
               : power_heuristic(pdf_this, pdf_other, s.mis_power);
}

}  // namespace mist
