// The wavefront kernel's bounce lanes (bounce_lanes.h) against mist's scalar sampling: the
// warps of sampling/warp.h (uniform and cosine hemisphere, power cosine, GGX visible normals)
// and the materials' sample() (Lambert, Phong, Ggx), with the same random numbers: the same
// lobe, the same direction, weight and pdf within a stated tolerance, and the same decision
// whether the path goes on. Then mist's Russian roulette (integrators/russian_roulette.h, which
// path_tracer.h applies).
//
// The kernel's cosine warp takes z = sqrt(1 - u1) where mist's takes sqrt(u1): the scalar twin is
// called with 1 - u1 there (exact in float for the kernel's 24-bit u).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "renderer/integrators/russian_roulette.h"
#include "renderer/materials/ggx.h"
#include "renderer/materials/lambert.h"
#include "renderer/materials/phong.h"
#include "renderer/math/rgb.h"
#include "renderer/sampling/warp.h"
#include "tests/renderer/wavefront/lane_test_support.h"

namespace mist {
namespace {

using mist_wavefront::BsdfProbe;
using test::lane;
using test::random_u;
using test::rel_error;
using test::set_lane;

constexpr int kRounds = 4000;  // 32,000 lanes per case

enum class Family { Lambert, Phong, Ggx };
enum class Sampling { Hemisphere, Cosine, Bsdf };

struct Result {
    Vec3f wi;
    Rgb weight;
    float pdf = 0;
    bool valid = false;  ///< the path goes on (the kernel's bounce conditions)
};

/// Worst errors: of the direction (|wi|: GGX's lobe; wi_scaled: the warps', divided by their
/// bound 3e-6 + 6e-7 / rho), of the weight and of the pdf (relative).
struct Worst {
    double wi = 0, wi_scaled = 0, weight = 0, pdf = 0;
    int compared = 0, specular = 0, killed = 0;
};

/// One case: lanes of random materials of `family` and shading points, sampled by the kernel
/// and by mist. `z_normal`: every normal +z (world = local), where mist's Phong::sample builds
/// the lobe's frame around the same vector as the kernel.
Worst run(Family family, Sampling sampling, bool z_normal, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> c(0.0f, 0.5f), log_s(0.0f, 3.0f), log_a(-2.0f, 0.0f);
    Worst w;
    for (int r = 0; r < kRounds; ++r) {
        BsdfProbe p{};
        Frame frame[8];
        Vec3f wo[8];
        Phong phong[8];
        Ggx ggx[8];
        Lambert lambert[8];
        float u1[8], u2[8], u_lobe[8];
        for (int l = 0; l < 8; ++l) {
            const Rgb kd{c(rng), c(rng), c(rng)}, ks{c(rng), c(rng), c(rng)};
            frame[l] = Frame::from_normal(z_normal ? Vec3f{0, 0, 1} : test::random_unit(rng));
            wo[l] = test::random_above(rng, frame[l], 0.05f);
            set_lane(p.n, l, frame[l].n);
            set_lane(p.d, l, -wo[l]);
            u1[l] = random_u(rng), u2[l] = random_u(rng), u_lobe[l] = random_u(rng);
            p.alpha[l] = 1, p.shininess[l] = 1, p.is_ggx[l] = family == Family::Ggx;
            Rgb lane_ks = ks;
            float spec_p = 0;
            if (family == Family::Lambert) {
                lambert[l] = {kd};
                lane_ks = {};
            } else if (family == Family::Phong) {
                phong[l] = Phong::make(kd, ks, std::pow(10.0f, log_s(rng)));
                p.shininess[l] = phong[l].shininess, spec_p = phong[l].specular_probability;
            } else {
                ggx[l] = Ggx::make(kd, ks, std::pow(10.0f, log_a(rng)));
                p.alpha[l] = ggx[l].alpha, spec_p = ggx[l].specular_probability;
            }
            for (int ch = 0; ch < 3; ++ch) p.kd[ch][l] = kd[ch], p.ks[ch][l] = lane_ks[ch];
            p.specular_probability[l] = spec_p;
        }
        float wi[3][8], weight[3][8], pdf[8];
        int32_t lobe[8];
        EXPECT_TRUE(mist_wavefront::bounce_probe(p, sampling == Sampling::Bsdf,
                                                 sampling == Sampling::Hemisphere, u1, u2, u_lobe,
                                                 wi, lobe, weight, pdf));
        for (int l = 0; l < 8; ++l) {
            const Frame& f = frame[l];
            const Vec3f wo_l = f.to_local(wo[l]);
            // mist's choice of lobe, and its sample for the same numbers.
            bool specular = false;
            Result ref;
            auto eval = [&](Vec3f v) {
                return family == Family::Phong ? phong[l].eval(wo_l, v)
                       : family == Family::Ggx ? ggx[l].eval(wo_l, v)
                                               : lambert[l].eval(wo_l, v);
            };
            if (sampling == Sampling::Bsdf) {
                BsdfSample s;
                const Vec2f cosine_u{1.0f - u1[l], u2[l]};
                if (family == Family::Lambert) {
                    s = lambert[l].sample(wo_l, cosine_u);
                } else if (family == Family::Phong) {
                    specular = u_lobe[l] < phong[l].specular_probability;
                    const Vec2f u = specular ? Vec2f{u1[l], u2[l]} : cosine_u;
                    if (specular && !z_normal) {
                        // The kernel's lobe frame is built around the world mirror direction,
                        // mist's around the local one: the same warp in a frame turned about the
                        // axis. The twin here is the warp around the world mirror direction.
                        const Vec3f r = f.to_world(Phong::mirror(wo_l));
                        s.wi = f.to_local(Frame::from_normal(r).to_world(
                            sample_power_cosine(u, phong[l].shininess)));
                        s.pdf = s.wi.z > 0 ? phong[l].pdf(wo_l, s.wi) : 0.0f;
                        if (s.pdf > 0) s.weight = phong[l].eval(wo_l, s.wi) / s.pdf;
                    } else {
                        s = phong[l].sample(wo_l, u_lobe[l], u);
                    }
                } else {
                    specular = u_lobe[l] < ggx[l].specular_probability;
                    s = ggx[l].sample(wo_l, u_lobe[l], specular ? Vec2f{u1[l], u2[l]} : cosine_u);
                }
                ref = {f.to_world(s.wi), s.weight, s.pdf, s.pdf > 0 && !is_black(s.weight)};
            } else {
                const Vec3f v = sampling == Sampling::Hemisphere
                                    ? sample_uniform_hemisphere({u1[l], u2[l]})
                                    : sample_cosine_hemisphere({1.0f - u1[l], u2[l]});
                const float pdf_v = sampling == Sampling::Hemisphere ? uniform_hemisphere_pdf(v.z)
                                                                     : cosine_hemisphere_pdf(v.z);
                ref.wi = f.to_world(v), ref.pdf = pdf_v;
                if (pdf_v > 0) ref.weight = eval(v) / pdf_v;
                ref.valid = pdf_v > 0 && !is_black(ref.weight);
            }
            // sin theta of mist's direction about its lobe's axis: the kernel takes
            // rho = sqrt(1 - z^2) from z = sqrt(1 - u1) (cosine) or u1^(1 / (s + 1)) (power
            // cosine), and 1 - z^2 cancels near the axis: an error e in z^2 is e / (2 rho) in
            // rho (mist's cosine warp takes rho = sqrt(u1) directly).
            const double u1d = double(u1[l]);
            double rho = std::sqrt(u1d);
            if (sampling == Sampling::Hemisphere) rho = std::sqrt(std::max(0.0, 1.0 - u1d * u1d));
            if (specular && family == Family::Phong) {
                const double z = std::pow(u1d, 1.0 / (double(phong[l].shininess) + 1.0));
                rho = std::sqrt(std::max(0.0, 1.0 - z * z));
            }
            const int want_lobe =
                specular ? (family == Family::Ggx ? 2 : 1) : 0;  // the lobe mist picked
            EXPECT_EQ(lobe[l], want_lobe) << "u_lobe " << u_lobe[l];
            w.specular += specular;
            const Vec3f k_wi = lane(wi, l);
            const float cos_n = dot(k_wi, f.n);
            const Rgb k_weight{weight[0][l], weight[1][l], weight[2][l]};
            const bool k_valid = cos_n > 0 && pdf[l] > 0 && !is_black(k_weight);
            // Within 1e-4 of the horizon the two directions may fall on either side of it.
            const float local_z = f.to_local(ref.wi).z;
            if (std::abs(local_z) < 1e-4f) continue;
            EXPECT_EQ(k_valid, ref.valid) << "lane " << l << " wi.z " << local_z;
            const double wi_error = double(length(k_wi - ref.wi));
            if (family == Family::Ggx && specular) {
                w.wi = std::max(w.wi, wi_error);
            } else {
                w.wi_scaled = std::max(w.wi_scaled, wi_error / (3e-6 + 6e-7 / std::max(rho, 1e-6)));
            }
            if (!ref.valid) {
                ++w.killed;
                continue;
            }
            ++w.compared;
            w.pdf = std::max(w.pdf, rel_error(pdf[l], ref.pdf, 1e-6));
            for (int ch = 0; ch < 3; ++ch)
                w.weight = std::max(w.weight, rel_error(k_weight[ch], ref.weight[ch], 1e-6));
        }
    }
    return w;
}

void report(const char* name, const Worst& w) {
    std::printf(
        "%s: %d compared (%d specular, %d killed); worst |wi| %.3g (GGX lobe), %.3g of the "
        "warps' bound; weight %.3g, pdf %.3g\n",
        name, w.compared, w.specular, w.killed, w.wi, w.wi_scaled, w.weight, w.pdf);
}

TEST(WavefrontBounceLanes, HemisphereAndCosineWarpsAreMists) {
    MIST_SKIP_WITHOUT_WAVEFRONT();
    for (const Sampling s : {Sampling::Hemisphere, Sampling::Cosine}) {
        const Worst w = run(Family::Phong, s, false, s == Sampling::Hemisphere ? 31 : 32);
        report(s == Sampling::Hemisphere ? "hemisphere" : "cosine", w);
        // Directions: sincos_2pi's 8e-7, the frame's rounding and rho's cancellation.
        EXPECT_LE(w.wi_scaled, 1.0);
        // Weights: f cos / pdf, f of shininess up to 1000 at directions that far apart.
        EXPECT_LE(w.weight, 5e-3);
        EXPECT_LE(w.pdf, 5e-5);  // cos / pi or 1 / (2 pi): near the horizon cos is relative
        EXPECT_GT(w.compared, 30000);
    }
}

TEST(WavefrontBounceLanes, LambertSampleIsMists) {
    MIST_SKIP_WITHOUT_WAVEFRONT();
    const Worst w = run(Family::Lambert, Sampling::Bsdf, false, 33);
    report("lambert", w);
    EXPECT_EQ(w.specular, 0);
    EXPECT_LE(w.wi_scaled, 1.0);
    EXPECT_LE(w.weight, 1e-5);  // kd: (kd / pi cos) / (cos / pi)
    EXPECT_LE(w.pdf, 5e-5);
}

TEST(WavefrontBounceLanes, PhongSampleIsMists) {
    MIST_SKIP_WITHOUT_WAVEFRONT();
    for (const bool z_normal : {true, false}) {
        const Worst w = run(Family::Phong, Sampling::Bsdf, z_normal, z_normal ? 34 : 35);
        report(z_normal ? "phong, normal +z (Phong::sample)" : "phong (power-cosine warp)", w);
        EXPECT_GT(w.specular, 5000);
        // The power-cosine warp's u1^(1 / (s + 1)) through vpow, and sincos_2pi.
        EXPECT_LE(w.wi_scaled, 1.0);
        // Near the lobe's peak at shininess 1000, a direction 1e-6 off moves cos^s by 1e-3.
        EXPECT_LE(w.weight, 5e-3);
        EXPECT_LE(w.pdf, 5e-3);
    }
}

TEST(WavefrontBounceLanes, GgxSampleIsMists) {
    MIST_SKIP_WITHOUT_WAVEFRONT();
    const Worst w = run(Family::Ggx, Sampling::Bsdf, false, 36);
    report("ggx", w);
    EXPECT_GT(w.specular, 5000);
    // Heitz's visible normals at roughness 0.01 to 1, reflected: measured under 1e-5.
    EXPECT_LE(w.wi, 5e-5);
    EXPECT_LE(w.weight, 5e-3);
    EXPECT_LE(w.pdf, 5e-3);
}

TEST(WavefrontBounceLanes, RussianRouletteIsMists) {
    MIST_SKIP_WITHOUT_WAVEFRONT();
    std::mt19937 rng(37);
    std::uniform_real_distribution<float> log_b(-8.0f, 1.5f);
    int decided = 0, went_on = 0;
    double worst = 0;
    for (int r = 0; r < kRounds; ++r) {
        int32_t played[8], go_on[8];
        float u[8], beta[3][8], w[3][8], w_in[3][8];
        for (int l = 0; l < 8; ++l) {
            played[l] = (rng() & 3) != 0;
            u[l] = random_u(rng);
            for (int c = 0; c < 3; ++c) {
                beta[c][l] = std::exp2(log_b(rng));
                w[c][l] = w_in[c][l] = std::exp2(log_b(rng) * 0.5f);
            }
        }
        ASSERT_TRUE(mist_wavefront::roulette_probe(played, u, beta, w, go_on));
        for (int l = 0; l < 8; ++l) {
            // mist's path_tracer.h: beta *= weight; survive = roulette_survival(beta); the
            // path ends unless u < survive; beta /= survive.
            Rgb b{beta[0][l] * w_in[0][l], beta[1][l] * w_in[1][l], beta[2][l] * w_in[2][l]};
            bool on = true;
            if (played[l]) {
                const float survive = roulette_survival(b);
                on = u[l] < survive;
                b = b / survive;
                ++decided;
            }
            EXPECT_EQ(go_on[l], on ? 1 : 0);
            went_on += on && played[l];
            if (!on) continue;
            // The kernel scales the weight by 1 / survive, mist divides the throughput.
            for (int c = 0; c < 3; ++c)
                worst = std::max(worst, rel_error(double(beta[c][l]) * w[c][l], b[c]));
        }
    }
    EXPECT_LE(worst, 3.6e-7);  // within 3 float steps
    EXPECT_GT(went_on, decided / 20);
    EXPECT_LT(went_on, decided);
    std::printf("roulette: %d played, %d went on; worst relative throughput %.3g\n", decided,
                went_on, worst);
}

}  // namespace
}  // namespace mist
