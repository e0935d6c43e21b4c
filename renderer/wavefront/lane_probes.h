#pragma once
// Entry points into the wavefront kernel's lane functions, 8 lanes per call, for the unit tests
// that hold each against its scalar twin (tests/renderer/wavefront/*_lanes_test.cpp,
// lane_math_test.cpp). Plain data only, as wavefront_kernel.h: lane_probes.cpp is compiled for
// AVX2 and FMA. Call only where wavefront_available() (wavefront_render.h) is true; in a build
// without the kernel each returns false and writes nothing.
#include <cstdint>

#include "renderer/wavefront/wavefront_kernel.h"

namespace mist_wavefront {

enum class LaneMathOp { SinCos2Pi, Log2, Exp2, Pow };

/// SinCos2Pi: out0 = sin(2 pi x), out1 = cos(2 pi x) (sincos_2pi); Log2: out0 = log2(x);
/// Exp2: out0 = 2^x; Pow: out0 = x^y (lane_math.h).
bool lane_math_probe(LaneMathOp op, const float x[8], const float y[8], float out0[8],
                     float out1[8]);

/// w = mis_weight(pdf_f, pdf_g, balance, beta) (lane_math.h).
bool mis_weight_probe(const float pdf_f[8], const float pdf_g[8], bool balance, float beta,
                      float w[8]);

/// One material and shading point per lane, as the kernel reads them (KernelScene's
/// per-material columns; Lambert is ks = 0 with specular_probability 0).
struct BsdfProbe {
    float kd[3][8], ks[3][8];
    float shininess[8], specular_probability[8], alpha[8];
    int32_t is_ggx[8];  ///< 1 for GGX, 0 for Phong
    float n[3][8];      ///< unit shading normal
    float d[3][8];      ///< unit direction of the ray that hit (wo = -d)
};

/// The BSDF's f cos and BSDF-sampling pdf for world direction wi (BsdfLanes::eval, with
/// cos_i = wi . n).
bool bsdf_eval_probe(const BsdfProbe& p, const float wi[3][8], float f[3][8], float pdf[8]);

/// GGX's G1(cos) and D for a half vector of cosine c and squared sine sin2 (BsdfLanes::g1,
/// ::ggx_d) for roughness p.alpha.
bool ggx_terms_probe(const BsdfProbe& p, const float cos_v[8], const float sin2[8], float g1[8],
                     float d[8]);

/// A bounce as the kernel samples it (sample_bounce_direction, bounce_weight): its world
/// direction wi, the lobe (0: diffuse, cosine or uniform; 1: Phong's power-cosine lobe; 2: GGX's
/// visible normals), the weight f cos / pdf and the pdf.
bool bounce_probe(const BsdfProbe& p, bool brdf_sampling, bool hemisphere_sampling,
                  const float u1[8], const float u2[8], const float u_lobe[8], float wi[3][8],
                  int32_t lobe[8], float weight[3][8], float pdf[8]);

/// Russian roulette (russian_roulette) on the lanes where played is not 0, with throughput
/// beta and bounce weight w (scaled in place): go_on is 1 where the path continues.
bool roulette_probe(const int32_t played[8], const float u_rr[8], const float beta[3][8],
                    float w[3][8], int32_t go_on[8]);

/// The light NEE picks for u (Tables::pick_light) and its probability (pick_probability).
bool light_pick_probe(const KernelScene& scene, const float u[8], uint32_t light[8], float pmf[8]);

/// NEE's light sample (sample_light_point, nee_lanes.h) of light row `light` from point p with
/// numbers u, picked with probability 1, every lane taking light: the unit direction wi towards
/// the light, the distance, a point light's falloff, a quad light's solid-angle pdf and whether
/// the sample is usable (ok: 1 or 0).
bool light_sample_probe(const KernelScene& scene, const uint32_t light[8], const float p[3][8],
                        const float u[2][8], float wi[3][8], float dist[8], float falloff[8],
                        float pdf[8], int32_t ok[8]);

}  // namespace mist_wavefront
