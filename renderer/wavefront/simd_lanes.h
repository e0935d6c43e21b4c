#pragma once
// The wavefront kernel's 8-lane vectors (GCC's vector extensions over AVX2) and the constants it
// shares with mist's scalar code. Like every *_lanes.h header here, included only by the files
// compiled with -mavx2 -mfma (wavefront_kernel.cpp, lane_probes.cpp) and including nothing of
// mist's but templates that they instantiate for vectors only (sampling/ggx_terms.h): an inline
// function of mist's compiled with AVX2 and FMA could be the copy the linker keeps for the
// scalar code too (wavefront_kernel.h).
#include <immintrin.h>

#include <cstdint>

namespace mist_wavefront {

constexpr int kLanes = 8;
constexpr float kPi = 3.14159265358979323846f;
constexpr float kInvPi = 1.0f / kPi;
constexpr float kMachineEpsilon = 0.5f * 1.1920929e-7f;
constexpr float kGamma7 = (7.0f * kMachineEpsilon) / (1.0f - 7.0f * kMachineEpsilon);
constexpr float kSpawnErrorMargin = 16.0f;  // mist's, renderer/scene/ray.h
constexpr float kShadowEpsilon = 1e-4f;     // mist's
constexpr float kInfinity = __builtin_inff();

// 8-lane vectors (GCC's vector extensions; may_alias so that they load from float[8] arrays).
// Comparisons give vi masks (-1 or 0 per lane); `mask ? a : b` selects per lane.
typedef float vf __attribute__((vector_size(32), __may_alias__));
typedef int32_t vi __attribute__((vector_size(32), __may_alias__));
typedef uint32_t vu __attribute__((vector_size(32), __may_alias__));

inline vf ldf(const float* p) {
    return *reinterpret_cast<const vf*>(p);
}
inline vi ldi(const int* p) {
    return *reinterpret_cast<const vi*>(p);
}
inline vu ldu(const unsigned* p) {
    return *reinterpret_cast<const vu*>(p);
}
inline void st(float* p, vf v) {
    *reinterpret_cast<vf*>(p) = v;
}
inline void st(int* p, vi v) {
    *reinterpret_cast<vi*>(p) = v;
}
inline void st(unsigned* p, vu v) {
    *reinterpret_cast<vu*>(p) = v;
}
inline vf splat(float x) {
    return vf{} + x;
}
/// Adds (r, g, b) to three per-lane sums (a path's radiance or one technique's).
inline void accumulate(float* sum_r, float* sum_g, float* sum_b, vf r, vf g, vf b) {
    st(sum_r, ldf(sum_r) + r), st(sum_g, ldf(sum_g) + g), st(sum_b, ldf(sum_b) + b);
}
inline vf vsqrt(vf x) {
    return vf(_mm256_sqrt_ps(__m256(x)));
}
inline vf vabs(vf x) {
    return vf(vu(x) & 0x7fffffffu);
}
inline vf vmax(vf a, vf b) {
    return a > b ? a : b;
}
inline vf vmin(vf a, vf b) {
    return a < b ? a : b;
}
/// -1 where x is finite (not NaN or infinite), 0 elsewhere.
inline vi finite(vf x) {
    return vabs(x) < kInfinity;
}
inline vf gather(const float* base, vu index) {
    return vf(_mm256_i32gather_ps(base, __m256i(index), 4));
}
inline vu gather(const uint32_t* base, vu index) {
    return vu(_mm256_i32gather_epi32(reinterpret_cast<const int*>(base), __m256i(index), 4));
}

inline bool any(vi mask) {
    return _mm256_movemask_ps(__m256(mask)) != 0;
}

}  // namespace mist_wavefront
