#pragma once
/**
 * Material: a closed set of BSDFs behind one tag, dispatched with a switch (no virtual calls in
 * the sample loop; STYLE.md section 2).
 *
 * Conventions, used by every material and integrator:
 *  - Directions are in the shading frame: +z is the surface normal, which the integrator has
 *    turned towards `wo` (all surfaces are two-sided; reflection only).
 *  - `wo` points towards the viewer, `wi` towards the light; both away from the surface.
 *  - eval(wo, wi) returns f(wo, wi) * cos(theta_i), zero below the horizon.
 *  - pdf(wo, wi) is the solid-angle density that sample() generates wi with.
 *  - sample() returns wi, weight = eval / pdf and pdf; pdf == 0 marks a failed sample.
 *
 * Besides the BSDF a material carries what the course attaches to a surface: `emission`
 * (radiance leaving it in every direction, both sides) and `ambient` (raytracer only).
 */
#include <cstdint>

#include "renderer/materials/ggx.h"
#include "renderer/materials/lambert.h"
#include "renderer/materials/phong.h"

namespace mist {

enum class MaterialType : uint8_t {
    Black,    ///< reflects nothing (quad lights' surfaces)
    Lambert,  ///< Phong with ks = 0, specialised
    Phong,
    Ggx,
};

struct Material {
    MaterialType type = MaterialType::Black;
    Lambert lambert;
    Phong phong;
    Ggx ggx;
    Rgb emission;
    Rgb ambient;
    /// Course raytracer (hw1) shading parameters, kept as given.
    Rgb kd, ks;
    float shininess = 1;

    /// Constructors for the BSDF part (what scene_build.cpp and the tests use).
    static Material make_lambert(Rgb kd) {
        Material m;
        m.type = MaterialType::Lambert;
        m.lambert = {kd};
        m.kd = kd;
        return m;
    }
    static Material make_phong(Rgb kd, Rgb ks, float shininess) {
        Material m;
        m.type = MaterialType::Phong;
        m.phong = Phong::make(kd, ks, shininess);
        m.kd = kd, m.ks = ks, m.shininess = shininess;
        return m;
    }
    static Material make_ggx(Rgb kd, Rgb ks, float roughness) {
        Material m;
        m.type = MaterialType::Ggx;
        m.ggx = Ggx::make(kd, ks, roughness);
        m.kd = kd, m.ks = ks;
        return m;
    }

    bool is_emissive() const { return !is_black(emission); }
    bool reflects() const { return type != MaterialType::Black; }
    /// Whether sample() reads u_lobe: a Phong or GGX material with both a diffuse and a
    /// specular lobe (specular_probability strictly between 0 and 1).
    bool chooses_lobe() const {
        const float p = type == MaterialType::Phong ? phong.specular_probability
                        : type == MaterialType::Ggx ? ggx.specular_probability
                                                    : 0.0f;
        return p > 0 && p < 1;
    }

    Rgb eval(Vec3f wo, Vec3f wi) const {
        switch (type) {
            case MaterialType::Black:
                return {};
            case MaterialType::Lambert:
                return lambert.eval(wo, wi);
            case MaterialType::Phong:
                return phong.eval(wo, wi);
            case MaterialType::Ggx:
                return ggx.eval(wo, wi);
        }
        return {};
    }

    float pdf(Vec3f wo, Vec3f wi) const {
        switch (type) {
            case MaterialType::Black:
                return 0.0f;
            case MaterialType::Lambert:
                return lambert.pdf(wo, wi);
            case MaterialType::Phong:
                return phong.pdf(wo, wi);
            case MaterialType::Ggx:
                return ggx.pdf(wo, wi);
        }
        return 0.0f;
    }

    /// \param u_lobe chooses a lobe; \param u places the direction inside it.
    BsdfSample sample(Vec3f wo, float u_lobe, Vec2f u) const {
        switch (type) {
            case MaterialType::Black:
                return {};
            case MaterialType::Lambert:
                return lambert.sample(wo, u);
            case MaterialType::Phong:
                return phong.sample(wo, u_lobe, u);
            case MaterialType::Ggx:
                return ggx.sample(wo, u_lobe, u);
        }
        return {};
    }
};

}  // namespace mist
