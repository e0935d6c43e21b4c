// The wavefront kernel's BSDF lanes (bsdf_lanes.h: eval = f cos and the BSDF-sampling pdf, in
// world space around the shading normal) against mist's Phong, Lambert and Ggx (materials/),
// evaluated in the local frame that mist's shading point uses (Frame::from_normal), on random
// materials, normals and directions. Directions stay at least 0.05 in cosine from the horizon on
// both sides, so that both codes take the same branch at every cos > 0 test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "renderer/materials/ggx.h"
#include "renderer/materials/lambert.h"
#include "renderer/materials/phong.h"
#include "renderer/sampling/warp.h"
#include "tests/renderer/wavefront/lane_test_support.h"

namespace mist {
namespace {

using mist_wavefront::BsdfProbe;
using test::lane;
using test::rel_error;
using test::set_lane;

constexpr int kRounds = 4000;  // 32,000 lanes per material family
constexpr float kMinCos = 0.05f;

void set_material(BsdfProbe& p, int l, Rgb kd, Rgb ks, float shininess, float specular_p,
                  float alpha, bool ggx) {
    for (int c = 0; c < 3; ++c) p.kd[c][l] = kd[c], p.ks[c][l] = ks[c];
    p.shininess[l] = shininess, p.specular_probability[l] = specular_p;
    p.alpha[l] = alpha, p.is_ggx[l] = ggx ? 1 : 0;
}

Rgb random_rgb(std::mt19937& rng, float hi) {
    std::uniform_real_distribution<float> c(0.0f, hi);
    return {c(rng), c(rng), c(rng)};
}

/// A shading point per lane: a normal, wo and wi above the surface (wi near the mirror
/// direction of wo in half the lanes, where Phong's and GGX's lobes peak), written to `p`.
struct Point {
    Frame frame;
    Vec3f wo, wi;  ///< world space
};
Point random_point(std::mt19937& rng, BsdfProbe& p, float wi_sign, int l) {
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    Point s;
    s.frame = Frame::from_normal(test::random_unit(rng));
    s.wo = test::random_above(rng, s.frame, kMinCos);
    for (;;) {
        Vec3f wi = test::random_above(rng, s.frame, kMinCos);
        if (l % 2) {
            const Vec3f r = s.frame.n * (2.0f * dot(s.wo, s.frame.n)) - s.wo;
            wi = normalize(r + test::random_unit(rng) * (0.3f * unit(rng)));
        }
        if (dot(wi, s.frame.n) >= kMinCos) {
            s.wi = wi_sign > 0 ? wi : wi - s.frame.n * (2.0f * dot(wi, s.frame.n));
            break;
        }
    }
    set_lane(p.n, l, s.frame.n);
    set_lane(p.d, l, -s.wo);
    return s;
}

/// The worst relative errors, each divided by its lane's `scale` (1 unless the test says).
struct Worst {
    double f = 0, pdf = 0;
    void add(const float f_lane[3], float pdf_lane, Rgb f_ref, float pdf_ref, double floor,
             double scale) {
        for (int c = 0; c < 3; ++c) f = std::max(f, rel_error(f_lane[c], f_ref[c], floor) / scale);
        pdf = std::max(pdf, rel_error(pdf_lane, pdf_ref, floor) / scale);
    }
};

/// Runs `rounds` of 8 lanes: `make` fills lane l's material, returns the scalar twin's
/// (eval, pdf) for local wo, wi, and the lane's error scale.
template <class Make>
Worst compare(std::mt19937& rng, float wi_sign, double floor, Make make) {
    Worst w;
    for (int r = 0; r < kRounds; ++r) {
        BsdfProbe p{};
        float wi[3][8], f[3][8], pdf[8];
        Rgb f_ref[8];
        float pdf_ref[8];
        double scale[8];
        for (int l = 0; l < 8; ++l) {
            const Point s = random_point(rng, p, wi_sign, l);
            set_lane(wi, l, s.wi);
            scale[l] =
                make(p, l, s.frame.to_local(s.wo), s.frame.to_local(s.wi), f_ref[l], pdf_ref[l]);
        }
        EXPECT_TRUE(mist_wavefront::bsdf_eval_probe(p, wi, f, pdf));
        for (int l = 0; l < 8; ++l) {
            const float fl[3] = {f[0][l], f[1][l], f[2][l]};
            w.add(fl, pdf[l], f_ref[l], pdf_ref[l], floor, scale[l]);
        }
    }
    return w;
}

TEST(WavefrontBsdfLanes, PhongEvalAndPdfAreMists) {
    MIST_SKIP_WITHOUT_WAVEFRONT();
    std::mt19937 rng(21);
    std::uniform_real_distribution<float> log_s(0.0f, 3.0f);
    const Worst w =
        compare(rng, 1, 1e-6, [&](BsdfProbe& p, int l, Vec3f wo, Vec3f wi, Rgb& f, float& pdf) {
            // Shininess 1 to 1000; ks black in one lane of 8 (no lobe: the pdf is the cosine's).
            const Phong m =
                Phong::make(random_rgb(rng, 0.5f), l == 0 ? Rgb{} : random_rgb(rng, 0.5f),
                            std::pow(10.0f, log_s(rng)));
            set_material(p, l, m.kd, m.ks, m.shininess, m.specular_probability, 1.0f, false);
            f = m.eval(wo, wi), pdf = m.pdf(wo, wi);
            // The lanes take cos_r = r . wi from world-space vectors, mist from local ones: an
            // error e in cos_r is s e / cos_r relative in cos_r^s.
            const float cos_r = dot(Phong::mirror(wo), wi);
            return 1e-5 + 1e-6 * double(m.shininess) / std::max(double(cos_r), 1e-3);
        });
    // Relative error at most 1e-5 + 1e-6 s / cos_r (measured: under 0.3 of that).
    EXPECT_LE(w.f, 1.0);
    EXPECT_LE(w.pdf, 1.0);
    std::printf("phong: worst relative f %.3g, pdf %.3g of the bound\n", w.f, w.pdf);
}

TEST(WavefrontBsdfLanes, LambertIsPhongWithoutLobe) {
    MIST_SKIP_WITHOUT_WAVEFRONT();
    std::mt19937 rng(22);
    const Worst w =
        compare(rng, 1, 1e-6, [&](BsdfProbe& p, int l, Vec3f wo, Vec3f wi, Rgb& f, float& pdf) {
            // As wavefront_scene.cpp writes a Lambert material: Phong with ks = 0, no lobe.
            const Lambert m{random_rgb(rng, 0.9f)};
            set_material(p, l, m.kd, Rgb{}, 1.0f, 0.0f, 1.0f, false);
            f = m.eval(wo, wi), pdf = m.pdf(wo, wi);
            return 1.0;
        });
    // kd / pi cos, the cosine from world-space dot products (measured 1.1e-6).
    EXPECT_LE(w.f, 1e-5);
    EXPECT_LE(w.pdf, 1e-5);
    std::printf("lambert: worst relative f %.3g, pdf %.3g\n", w.f, w.pdf);
}

TEST(WavefrontBsdfLanes, GgxEvalAndPdfAreMists) {
    MIST_SKIP_WITHOUT_WAVEFRONT();
    std::mt19937 rng(23);
    std::uniform_real_distribution<float> log_a(-2.0f, 0.0f);
    for (const float wi_sign : {1.0f, -1.0f}) {
        const Worst w = compare(
            rng, wi_sign, 1e-6, [&](BsdfProbe& p, int l, Vec3f wo, Vec3f wi, Rgb& f, float& pdf) {
                // Roughness 0.01 to 1, F0 black in one lane of 8 (Fresnel alone at grazing angles).
                const Ggx m =
                    Ggx::make(random_rgb(rng, 0.5f), l == 0 ? Rgb{} : random_rgb(rng, 0.5f),
                              std::pow(10.0f, log_a(rng)));
                set_material(p, l, m.kd, m.ks, 1.0f, m.specular_probability, m.alpha, true);
                f = m.eval(wo, wi), pdf = m.pdf(wo, wi);
                return 1.0;
            });
        if (wi_sign < 0) {
            // Below the surface both are exactly 0.
            EXPECT_EQ(w.f, 0.0);
            EXPECT_EQ(w.pdf, 0.0);
        } else {
            // D near its peak at roughness 0.01 magnifies the half vector's rounding (the lanes
            // build it in world space): measured 5.8e-5 relative.
            EXPECT_LE(w.f, 2e-4);
            EXPECT_LE(w.pdf, 2e-4);
        }
        std::printf("ggx (wi %s): worst relative f %.3g, pdf %.3g\n",
                    wi_sign > 0 ? "above" : "below", w.f, w.pdf);
    }
}

TEST(WavefrontBsdfLanes, GgxMaskingAndDistributionAreMists) {
    MIST_SKIP_WITHOUT_WAVEFRONT();
    std::mt19937 rng(24);
    std::uniform_real_distribution<float> log_a(-3.5f, 0.0f), unit(-1.0f, 1.0f);
    double g1_worst = 0, d_worst = 0;
    for (int r = 0; r < kRounds; ++r) {
        BsdfProbe p{};
        float c[8], sin2[8], g1[8], d[8];
        Ggx m[8];
        Vec3f h[8];
        for (int l = 0; l < 8; ++l) {
            m[l] = Ggx::make({0.2f, 0.2f, 0.2f}, {0.5f, 0.5f, 0.5f}, std::pow(10.0f, log_a(rng)));
            set_material(p, l, m[l].kd, m[l].ks, 1.0f, m[l].specular_probability, m[l].alpha, true);
            // Half vectors up to the pole (the lanes' sin^2 from x and y, as mist's ggx_d).
            h[l] = test::random_unit(rng);
            if (l % 2) h[l] = normalize(Vec3f{h[l].x * 1e-3f, h[l].y * 1e-3f, h[l].z});
            c[l] = h[l].z, sin2[l] = h[l].x * h[l].x + h[l].y * h[l].y;
            if (l == 7) c[l] = unit(rng) * 0.01f;  // grazing and below: G1 and D are 0 below
        }
        ASSERT_TRUE(mist_wavefront::ggx_terms_probe(p, c, sin2, g1, d));
        for (int l = 0; l < 8; ++l) {
            const float g1_ref = m[l].g1(c[l]);
            const float d_ref = ggx_d(Vec3f{h[l].x, h[l].y, c[l]}, m[l].alpha);
            if (c[l] <= 0) {
                EXPECT_EQ(g1[l], 0.0f);
                EXPECT_EQ(d[l], 0.0f);
                continue;
            }
            g1_worst = std::max(g1_worst, rel_error(g1[l], g1_ref));
            d_worst = std::max(d_worst, rel_error(d[l], d_ref));
        }
    }
    // The same formulas on the same floats: only FMA contraction differs.
    EXPECT_LE(g1_worst, 1e-6);
    EXPECT_LE(d_worst, 1e-6);
    std::printf("ggx: worst relative G1 %.3g, D %.3g\n", g1_worst, d_worst);
}

}  // namespace
}  // namespace mist
