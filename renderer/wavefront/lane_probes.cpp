// The lane functions of the wavefront kernel called 8 lanes at a time for tests (lane_probes.h).
// Compiled with -mavx2 -mfma where the build has the kernel (CMakeLists.txt), as
// wavefront_kernel.cpp is; elsewhere every probe returns false.
#include "renderer/wavefront/lane_probes.h"

#ifdef MIST_HAS_WAVEFRONT_KERNEL
#include <immintrin.h>

#include "renderer/wavefront/bounce_lanes.h"
#include "renderer/wavefront/bsdf_lanes.h"
#include "renderer/wavefront/kernel_tables.h"
#include "renderer/wavefront/lane_math.h"
#include "renderer/wavefront/nee_lanes.h"
#include "renderer/wavefront/simd_lanes.h"
#endif

namespace mist_wavefront {

#ifdef MIST_HAS_WAVEFRONT_KERNEL
namespace {

// The callers' arrays need not be 32-byte aligned.
vf load(const float* p) {
    return vf(_mm256_loadu_ps(p));
}
vi load(const int32_t* p) {
    return vi(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)));
}
void store(float* p, vf v) {
    _mm256_storeu_ps(p, __m256(v));
}
void store(int32_t* p, vi v) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), __m256i(v));
}

MaterialLanes materials(const BsdfProbe& p) {
    return {load(p.kd[0]), load(p.kd[1]),      load(p.kd[2]),     load(p.ks[0]),
            load(p.ks[1]), load(p.ks[2]),      load(p.shininess), load(p.specular_probability),
            load(p.alpha), load(p.is_ggx) != 0};
}

/// The probe's BSDFs, every lane on a surface.
BsdfLanes bsdfs(const BsdfProbe& p) {
    return make_bsdf_lanes(materials(p), vi{} - 1, load(p.n[0]), load(p.n[1]), load(p.n[2]),
                           load(p.d[0]), load(p.d[1]), load(p.d[2]));
}

}  // namespace

bool lane_math_probe(LaneMathOp op, const float x[8], const float y[8], float out0[8],
                     float out1[8]) {
    const vf a = load(x), b = load(y);
    vf r0 = vf{}, r1 = vf{};
    switch (op) {
        case LaneMathOp::SinCos2Pi:
            sincos_2pi(a, r0, r1);
            break;
        case LaneMathOp::Log2:
            r0 = vlog2(a);
            break;
        case LaneMathOp::Exp2:
            r0 = vexp2(a);
            break;
        case LaneMathOp::Pow:
            r0 = vpow(a, b);
            break;
    }
    store(out0, r0), store(out1, r1);
    return true;
}

bool mis_weight_probe(const float pdf_f[8], const float pdf_g[8], bool balance, float beta,
                      float w[8]) {
    store(w, mis_weight(load(pdf_f), load(pdf_g), balance, beta));
    return true;
}

bool bsdf_eval_probe(const BsdfProbe& p, const float wi[3][8], float f[3][8], float pdf[8]) {
    const BsdfLanes b = bsdfs(p);
    const vf wx = load(wi[0]), wy = load(wi[1]), wz = load(wi[2]);
    const vf cos_i = wx * b.nsx + wy * b.nsy + wz * b.nsz;
    vf fr, fg, fb, pdf_v;
    b.eval(wx, wy, wz, cos_i, fr, fg, fb, pdf_v);
    store(f[0], fr), store(f[1], fg), store(f[2], fb), store(pdf, pdf_v);
    return true;
}

bool ggx_terms_probe(const BsdfProbe& p, const float cos_v[8], const float sin2[8], float g1[8],
                     float d[8]) {
    const BsdfLanes b = bsdfs(p);
    const vf c = load(cos_v);
    store(g1, b.g1(c));
    store(d, b.ggx_d(load(sin2), c));
    return true;
}

bool bounce_probe(const BsdfProbe& p, bool brdf_sampling, bool hemisphere_sampling,
                  const float u1[8], const float u2[8], const float u_lobe[8], float wi[3][8],
                  int32_t lobe[8], float weight[3][8], float pdf[8]) {
    const BsdfLanes b = bsdfs(p);
    const BounceDirection d = sample_bounce_direction(
        b, vi{} - 1, brdf_sampling, hemisphere_sampling, load(u1), load(u2), load(u_lobe));
    const BounceWeight w = bounce_weight(b, d, brdf_sampling, hemisphere_sampling);
    store(wi[0], d.nx), store(wi[1], d.ny), store(wi[2], d.nz);
    store(lobe, d.specular ? vi{} + 1 : d.ggx_specular ? vi{} + 2 : vi{});
    store(weight[0], w.wr), store(weight[1], w.wg), store(weight[2], w.wb);
    store(pdf, w.pdf_dir);
    return true;
}

bool roulette_probe(const int32_t played[8], const float u_rr[8], const float beta[3][8],
                    float w[3][8], int32_t go_on[8]) {
    vf wr = load(w[0]), wg = load(w[1]), wb = load(w[2]);
    const vi on = russian_roulette(load(played) != 0, load(u_rr), load(beta[0]), load(beta[1]),
                                   load(beta[2]), wr, wg, wb);
    store(w[0], wr), store(w[1], wg), store(w[2], wb);
    store(go_on, on & 1);
    return true;
}

bool light_pick_probe(const KernelScene& scene, const float u[8], uint32_t light[8], float pmf[8]) {
    const Tables t(scene);
    const vu l = t.pick_light(scene, load(u));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(light), __m256i(l));
    store(pmf, t.pick_probability(scene, l));
    return true;
}

bool light_sample_probe(const KernelScene& scene, const uint32_t light[8], const float p[3][8],
                        const float u[2][8], float wi[3][8], float dist[8], float falloff[8],
                        float pdf[8], int32_t ok[8]) {
    const Tables t(scene);
    const vu row = vu(load(reinterpret_cast<const int32_t*>(light)));
    const LightPointLanes s = sample_light_point(scene, t, row, splat(1.0f), vi{} - 1, load(p[0]),
                                                 load(p[1]), load(p[2]), load(u[0]), load(u[1]));
    store(wi[0], s.wx), store(wi[1], s.wy), store(wi[2], s.wz);
    store(dist, s.dist), store(falloff, s.falloff), store(pdf, s.pdf_quad);
    store(ok, vi{} - (s.ok != 0));  // 1 or 0
    return true;
}

#else

bool lane_math_probe(LaneMathOp, const float*, const float*, float*, float*) {
    return false;
}
bool mis_weight_probe(const float*, const float*, bool, float, float*) {
    return false;
}
bool bsdf_eval_probe(const BsdfProbe&, const float (*)[8], float (*)[8], float*) {
    return false;
}
bool ggx_terms_probe(const BsdfProbe&, const float*, const float*, float*, float*) {
    return false;
}
bool bounce_probe(const BsdfProbe&, bool, bool, const float*, const float*, const float*,
                  float (*)[8], int32_t*, float (*)[8], float*) {
    return false;
}
bool roulette_probe(const int32_t*, const float*, const float (*)[8], float (*)[8], int32_t*) {
    return false;
}
bool light_pick_probe(const KernelScene&, const float*, uint32_t*, float*) {
    return false;
}
bool light_sample_probe(const KernelScene&, const uint32_t*, const float (*)[8], const float (*)[8],
                        float (*)[8], float*, float*, float*, int32_t*) {
    return false;
}

#endif

}  // namespace mist_wavefront
