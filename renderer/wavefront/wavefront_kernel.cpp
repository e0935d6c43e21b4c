// The wavefront kernel (settings kernel=wavefront): 8 paths in lockstep, shaded all 8 at once with
// GCC's vector extensions and AVX2 gathers (this file only is compiled with -mavx2 -mfma; written
// lane by lane instead, GCC vectorised none of it), their rays traced as rtcIntersect8 /
// rtcOccluded8 packets. A lane whose path ends takes the tile's next sample (path regeneration), so
// the packets stay full until the tile runs out of samples.
//
// It renders what mist's path tracer renders for the scenes it accepts (wavefront_scene.cpp
// checks them): the same estimator (emission found by a ray, weighted against light sampling
// under MIS; NEE to light_samples lights picked uniformly or by power, point and directional
// lights, quad lights sampled by area or, where mist's rule says so, by solid angle as mist's
// spherical_rectangle.h does it (in double, 4 lanes at a time: spherical_rectangle_lanes.h);
// under NEE off every delta light; hemisphere, cosine or BSDF bounces with weight
// f cos / pdf in the shading normal's frame; mist's roulette; under NEE on, with nothing emissive
// but the lights, the last bounce's ray not traced), the same hit-point rebuild and ray offsets
// (pbrt-v4 section 6.8.6; spheres through mist's own sphere_hit), but its own random numbers (a
// counter hash per sample and dimension, or under sampler=sobol its own hashes seeding mist's
// padded Owen-scrambled Sobol'), so its image agrees with mist's within noise, not bit for bit.
#include "renderer/wavefront/wavefront_kernel.h"

#include <immintrin.h>

#include "renderer/wavefront/spherical_rectangle_lanes.h"

namespace mist_wavefront {
namespace {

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

/// Chris Wellons' lowbias32 integer hash (bias 0.17): a counter-based random number per
/// (sample, dimension), which vectorises where PCG's 64-bit state would not.
inline vu hash32(vu x) {
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}
inline vf to_unit(vu x) {
    return __builtin_convertvector(vi(x >> 8), vf) * (1.0f / 16777216.0f);
}

/// Sample `key`'s random number in [0, 1) for dimension `dim`.
inline vf uniform(vu key, vu dim) {
    return to_unit(hash32(key + 0x9e3779b9u * dim));
}

/// The 32 bits of each lane reversed: bytes by a shuffle, then each byte's nibbles through a
/// 16-entry table of reversed nibbles.
inline vu reverse_bits(vu x) {
    const __m256i byte_swap =
        _mm256_setr_epi8(3, 2, 1, 0, 7, 6, 5, 4, 11, 10, 9, 8, 15, 14, 13, 12, 3, 2, 1, 0, 7, 6, 5,
                         4, 11, 10, 9, 8, 15, 14, 13, 12);
    const __m256i nibble = _mm256_setr_epi8(0x0, 0x8, 0x4, 0xc, 0x2, 0xa, 0x6, 0xe, 0x1, 0x9, 0x5,
                                            0xd, 0x3, 0xb, 0x7, 0xf, 0x0, 0x8, 0x4, 0xc, 0x2, 0xa,
                                            0x6, 0xe, 0x1, 0x9, 0x5, 0xd, 0x3, 0xb, 0x7, 0xf);
    const vu b = vu(_mm256_shuffle_epi8(__m256i(x), byte_swap));
    const vu lo = vu(_mm256_shuffle_epi8(nibble, __m256i(b & 0x0f0f0f0fu)));
    const vu hi = vu(_mm256_shuffle_epi8(nibble, __m256i((b >> 4) & 0x0f0f0f0fu)));
    return (lo << 4) | hi;
}

/// mist's laine_karras_permutation (owen_scrambling.h), 8 lanes: output bit k is input bit k
/// XOR a function of the bits below it and the seed.
inline vu laine_karras(vu x, vu seed) {
    x ^= x * 0x3d20adeau;
    x += seed;
    x *= (seed >> 16) | 1u;
    x ^= x * 0x05526c56u;
    x ^= x * 0x53a22864u;
    return x;
}

/// A sample's random numbers: the independent counter hash, or padded, shuffled,
/// Owen-scrambled Sobol' (mist's sampler.h and sobol.h, Burley 2020) with 32-bit hashes of the
/// pixel's key and the dimension as the seeds. The same dimensions as the independent numbers:
/// 2D draws are one Sobol' pair (dimensions d and d + 1), 1D draws one van der Corput dimension.
struct SampleNumbers {
    vu key;  ///< independent: hash of (seed, pixel, sample); sobol: of (seed, pixel)
    vu rev;  ///< sobol: the sample index, bit-reversed
    const uint32_t* dim1 = nullptr;  ///< sobol: KernelScene::sobol_dim1_reversed; else null

    vf get1(vu dim) const {
        if (!dim1) return uniform(key, dim);
        const vu h = hash32(key + 0x9e3779b9u * (dim + 1u));
        const vu j = reverse_bits(laine_karras(rev, h));  // the shuffled index
        return to_unit(reverse_bits(laine_karras(j, hash32(h ^ 0x68e31da4u))));
    }
    void get2(vu dim, vf& a, vf& b) const {
        if (!dim1) {
            a = uniform(key, dim), b = uniform(key, dim + 1u);
            return;
        }
        const vu h = hash32(key + 0x9e3779b9u * (dim + 1u));
        const vu j = reverse_bits(laine_karras(rev, h));
        const vu y = gather(dim1, j & 0xffu) ^ gather(dim1, 256u + ((j >> 8) & 0xffu)) ^
                     gather(dim1, 512u + ((j >> 16) & 0xffu)) ^ gather(dim1, 768u + (j >> 24));
        a = to_unit(reverse_bits(laine_karras(j, hash32(h ^ 0x68e31da4u))));
        b = to_unit(reverse_bits(laine_karras(y, hash32(h ^ 0xb5297a4du))));
    }
};

/// sin and cos of 2 pi u for u in [0, 1): quadrant from 4u, odd and even Taylor polynomials on
/// [0, pi/2) to degree 11 and 10 (error under 4e-7), branch-free.
inline void sincos_2pi(vf u, vf& s, vf& c) {
    const vi qi = __builtin_convertvector(u * 4.0f, vi);
    const vf a = (u * 4.0f - __builtin_convertvector(qi, vf)) * (0.5f * kPi);
    const vf a2 = a * a;
    const vf sa =
        a *
        (1.0f + a2 * (-1.0f / 6 +
                      a2 * (1.0f / 120 +
                            a2 * (-1.0f / 5040 + a2 * (1.0f / 362880 + a2 * (-1.0f / 39916800))))));
    const vf ca =
        1.0f +
        a2 * (-0.5f +
              a2 * (1.0f / 24 + a2 * (-1.0f / 720 + a2 * (1.0f / 40320 + a2 * (-1.0f / 3628800)))));
    // Rotate (ca, sa) by qi quarter turns.
    const vi odd = (qi & 1) != 0, half = (qi & 2) != 0;
    const vf c1 = odd ? -sa : ca;
    const vf s1 = odd ? ca : sa;
    c = half ? -c1 : c1;
    s = half ? -s1 : s1;
}

/// log2 for x > 0: exponent from the bits, the mantissa brought into [sqrt(1/2), sqrt(2)), then
/// ln m = 2 atanh(t), t = (m - 1) / (m + 1), to t^11 (|t| < 0.172: error under 1e-9).
inline vf vlog2(vf x) {
    vi bits = vi(x);
    vi e = ((bits >> 23) & 0xff) - 127;
    vf m = vf((bits & 0x007fffff) | 0x3f800000);  // [1, 2)
    const vi big = m > 1.41421356f;
    m = big ? m * 0.5f : m;
    e = big ? e + 1 : e;
    const vf t = (m - 1.0f) / (m + 1.0f), t2 = t * t;
    const vf ln_m =
        2.0f * t *
        (1.0f + t2 * (1.0f / 3 + t2 * (1.0f / 5 + t2 * (1.0f / 7 + t2 * (1.0f / 9 + t2 / 11)))));
    return __builtin_convertvector(e, vf) + ln_m * 1.44269504f;
}

/// 2^y: the nearest integer n into the exponent bits, 2^f for f = y - n in [-1/2, 1/2] by
/// its degree-5 Chebyshev interpolant (relative error under 1.1e-7); 0 below 2^-126 (flushed,
/// as FTZ would).
inline vf vexp2(vf y) {
    y = y < 127.0f ? y : vf{} + 127.0f;
    const vi under = y < -126.0f;
    y = under ? vf{} : y;
    const vf n = vf(_mm256_round_ps(__m256(y), _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC));
    const vf f = y - n;
    const vf p = 1.0000000755f +
                 f * (0.69314718803f +
                      f * (0.24022107485f +
                           f * (0.055503571142f + f * (0.0096760319183f + f * 0.0013390863363f))));
    const vf scale = vf((__builtin_convertvector(n, vi) + 127) << 23);
    return under ? vf{} : p * scale;
}

/// x^s for x >= 0, s > 0 (0 where x is 0).
inline vf vpow(vf x, vf s) {
    return x > 0 ? vexp2(s * vlog2(x > 0 ? x : vf{} + 1.0f)) : vf{};
}

/// MIS weight of technique f against g, one sample each (mist's balance_heuristic and
/// power_heuristic, 1 / (1 + (g / f)^beta)): 0 where pdf_f is 0, 1 where pdf_g is 0.
inline vf mis_weight(vf pdf_f, vf pdf_g, bool balance, float beta) {
    const vf ratio = pdf_g / (pdf_f > 0 ? pdf_f : vf{} + 1.0f);
    const vf r = balance ? ratio : beta == 2.0f ? ratio * ratio : vpow(ratio, vf{} + beta);
    const vf w = 1.0f / (1.0f + r);
    return pdf_f > 0 ? (pdf_g > 0 ? w : vf{} + 1.0f) : vf{};
}

inline bool any(vi mask) {
    return _mm256_movemask_ps(__m256(mask)) != 0;
}

/// One column of a scene table, read per lane. Where the table has at most 8 rows (lights,
/// materials and geometries usually do) the column sits in a register and a lane's row is one
/// permute (vpermps); else each read is a gather, which costs about eight loads.
class Column {
  public:
    /// Column `offset` of `rows` rows of `stride` 32-bit values each.
    void init(const void* table, uint32_t rows, uint32_t stride, uint32_t offset) {
        m_base = static_cast<const float*>(table) + offset;
        m_stride = stride;
        m_small = rows <= uint32_t(kLanes);
        for (uint32_t r = 0; r < uint32_t(kLanes); ++r)
            m_rows[r] = m_small && r < rows ? m_base[r * stride] : 0.0f;
    }
    vf operator()(vu row) const {
        if (m_small) return vf(_mm256_permutevar8x32_ps(__m256(ldf(m_rows)), __m256i(row)));
        return gather(m_base, row * m_stride);
    }
    vi as_int(vu row) const { return vi((*this)(row)); }

  private:
    alignas(32) float m_rows[kLanes];
    const float* m_base = nullptr;
    uint32_t m_stride = 1;
    bool m_small = false;
};

/// The scene's per-light, per-material and per-geometry tables as Columns (built per tile).
struct Tables {
    Column geom_kind, geom_triangle_offset;
    Column kd[3], ks[3], shininess, specular_probability, is_ggx, reflects, alpha;
    Column light_position[3], light_intensity[3], light_attenuation[3], light_directional;
    Column quad_ab[3], quad_ac[3], quad_normal[3], quad_error[3], quad_centre[3];
    Column quad_area, quad_near_distance2, quad_rule;
    Column light_pmf, light_keep, light_alias;  ///< by power only (KernelScene::light_pmf)
    Column emission[3];  ///< only with emissive surfaces (KernelScene::material_emission)

    explicit Tables(const KernelScene& sc) {
        const uint32_t g = uint32_t(sc.geometry_count), m = uint32_t(sc.material_count);
        const uint32_t l = uint32_t(sc.light_count);
        // The quad tables have one dummy row where there is no quad light.
        const uint32_t q = uint32_t(sc.quad_light_count > 0 ? sc.quad_light_count : 1);
        geom_kind.init(sc.geom_kind, g, 1, 0);
        geom_triangle_offset.init(sc.geom_triangle_offset, g, 1, 0);
        const float* kd_[3] = {sc.kd_r, sc.kd_g, sc.kd_b};
        const float* ks_[3] = {sc.ks_r, sc.ks_g, sc.ks_b};
        for (uint32_t c = 0; c < 3; ++c) {
            kd[c].init(kd_[c], m, 1, 0), ks[c].init(ks_[c], m, 1, 0);
            light_position[c].init(sc.light_position, l, 3, c);
            light_intensity[c].init(sc.light_intensity, l, 3, c);
            light_attenuation[c].init(sc.light_attenuation, l, 3, c);
            quad_ab[c].init(sc.quad_edge_ab, q, 3, c), quad_ac[c].init(sc.quad_edge_ac, q, 3, c);
            quad_normal[c].init(sc.quad_normal, q, 3, c);
            quad_error[c].init(sc.quad_sample_error, q, 3, c);
            quad_centre[c].init(sc.quad_centre, q, 3, c);
        }
        light_directional.init(sc.light_directional, l, 1, 0);
        shininess.init(sc.shininess, m, 1, 0);
        specular_probability.init(sc.specular_probability, m, 1, 0);
        is_ggx.init(sc.material_is_ggx, m, 1, 0), reflects.init(sc.material_reflects, m, 1, 0);
        alpha.init(sc.alpha, m, 1, 0);
        quad_area.init(sc.quad_area, q, 1, 0);
        quad_near_distance2.init(sc.quad_near_distance2, q, 1, 0);
        quad_rule.init(sc.quad_solid_angle_rule, q, 1, 0);
        if (sc.material_emission)
            for (uint32_t c = 0; c < 3; ++c) emission[c].init(sc.material_emission, m, 3, c);
        if (sc.light_pmf) {
            light_pmf.init(sc.light_pmf, l, 1, 0), light_keep.init(sc.light_keep, l, 1, 0);
            light_alias.init(sc.light_alias, l, 1, 0);
        }
    }

    /// The probability that NEE picks light `light` (of the rows `light`).
    vf pick_probability(const KernelScene& sc, vu light) const {
        return sc.light_pmf ? light_pmf(light)
                            : splat(1.0f / float(sc.light_count > 0 ? sc.light_count : 1));
    }
    /// The light NEE picks for u in [0, 1): uniformly, or by power through the alias table
    /// (bucket floor(n u); its own light where the rest n u - floor(n u) is under its keep
    /// probability). Both in double, which holds n u exactly (u has 24 bits; fewer than 2^29
    /// lights): in float n u rounds to a grid of n 2^-24, 1/16 at a million lights, which
    /// misplaces buckets and, with a rest of 0 under every keep, picks lights of keep 1e-18
    /// one time in 16 (a bias the 1e6-light stress test measured).
    vu pick_light(const KernelScene& sc, vf u) const {
        const __m256d n = _mm256_set1_pd(double(sc.light_count));
        const __m256d lo = _mm256_mul_pd(_mm256_cvtps_pd(_mm256_castps256_ps128(__m256(u))), n);
        const __m256d hi = _mm256_mul_pd(_mm256_cvtps_pd(_mm256_extractf128_ps(__m256(u), 1)), n);
        const __m256d floor_lo = _mm256_floor_pd(lo), floor_hi = _mm256_floor_pd(hi);
        vi bucket =
            vi(_mm256_set_m128i(_mm256_cvttpd_epi32(floor_hi), _mm256_cvttpd_epi32(floor_lo)));
        bucket = bucket < sc.light_count - 1 ? bucket : vi{} + (sc.light_count - 1);
        if (!sc.light_pmf) return vu(bucket);
        const vu b = vu(bucket);
        const __m256 keep = __m256(light_keep(b));
        const __m256d keep_lo = _mm256_cvtps_pd(_mm256_castps256_ps128(keep));
        const __m256d keep_hi = _mm256_cvtps_pd(_mm256_extractf128_ps(keep, 1));
        const int kept_bits =
            _mm256_movemask_pd(_mm256_cmp_pd(_mm256_sub_pd(lo, floor_lo), keep_lo, _CMP_LT_OQ)) |
            (_mm256_movemask_pd(_mm256_cmp_pd(_mm256_sub_pd(hi, floor_hi), keep_hi, _CMP_LT_OQ))
             << 4);
        const vi lane_bit = {1, 2, 4, 8, 16, 32, 64, 128};
        return (lane_bit & kept_bits) != 0 ? b : vu(light_alias.as_int(b));
    }
};

/// The lanes of `mask` where mist may sample quad light `light` by solid angle from p (its
/// rule, quad_light.h's solid_angle_setup); spherical_solid_angle() decides the rest (the
/// solid angle's limits).
vi solid_angle_lanes(const Tables& t, vi mask, vu light, vf px, vf py, vf pz) {
    const vi rule = t.quad_rule.as_int(light);
    mask &= rule != int32_t(kSolidAngleNever);
    if (!any(mask)) return mask;
    const vf dx = px - t.light_position[0](light), dy = py - t.light_position[1](light),
             dz = pz - t.light_position[2](light);
    const vi front = (dx * t.quad_normal[0](light) + dy * t.quad_normal[1](light) +
                      dz * t.quad_normal[2](light)) > 0;
    const vf cx = px - t.quad_centre[0](light), cy = py - t.quad_centre[1](light),
             cz = pz - t.quad_centre[2](light);
    const vi near = (cx * cx + cy * cy + cz * cz) < t.quad_near_distance2(light);
    return mask & ((rule == int32_t(kSolidAngleAlways)) | (front & near));
}

/// The low and high 4 lanes of x in double.
inline void to_double(vf x, spherical_lanes::vd& lo, spherical_lanes::vd& hi) {
    lo = spherical_lanes::vd(_mm256_cvtps_pd(_mm256_castps256_ps128(__m256(x))));
    hi = spherical_lanes::vd(_mm256_cvtps_pd(_mm256_extractf128_ps(__m256(x), 1)));
}
inline vf to_float(spherical_lanes::vd lo, spherical_lanes::vd hi) {
    return vf(_mm256_set_m128(_mm256_cvtpd_ps(__m256d(hi)), _mm256_cvtpd_ps(__m256d(lo))));
}

/// Quad lights' geometry per lane: the corner, the edges ab and ac, the emitting normal.
struct QuadLanes {
    vf cx, cy, cz, abx, aby, abz, acx, acy, acz, nx, ny, nz;
};

/// The quad lights of rows `quad` (the corner from the light table's rows `corner`, which for a
/// quad light are the same: quad lights come first there).
inline QuadLanes quad_lanes(const Tables& t, vu corner, vu quad) {
    return {t.light_position[0](corner), t.light_position[1](corner), t.light_position[2](corner),
            t.quad_ab[0](quad),          t.quad_ab[1](quad),          t.quad_ab[2](quad),
            t.quad_ac[0](quad),          t.quad_ac[1](quad),          t.quad_ac[2](quad),
            t.quad_normal[0](quad),      t.quad_normal[1](quad),      t.quad_normal[2](quad)};
}

/// mist's solid-angle sampling of the quad lights `q` from p on the lanes of `mask`
/// (solid_angle_lanes), as its QuadLight::sample and pdf_solid_angle do it: the solid angle
/// sampled, 0 where mist samples by area instead (outside `mask` or its limits); with `u1` not
/// null, (u1, u2) warped where it is not 0 to the sample's fractions of the edges ab and ac. In
/// double, 4 lanes at a time.
vf spherical_solid_angle(const KernelScene& sc, vi mask, const QuadLanes& q, vf px, vf py, vf pz,
                         vf* u1, vf* u2) {
    using spherical_lanes::vd;
    vd o[2][3], s[2][3], ex[2][3], ey[2][3];
    const vf p[3] = {px, py, pz}, corner[3] = {q.cx, q.cy, q.cz};
    const vf ab[3] = {q.abx, q.aby, q.abz}, ac[3] = {q.acx, q.acy, q.acz};
    for (int c = 0; c < 3; ++c) {
        to_double(p[c], o[0][c], o[1][c]);
        to_double(corner[c], s[0][c], s[1][c]);
        to_double(ab[c], ex[0][c], ex[1][c]);
        to_double(ac[c], ey[0][c], ey[1][c]);
    }
    spherical_lanes::Rectangle r[2];
    for (int h = 0; h < 2; ++h) r[h] = spherical_lanes::setup(o[h], s[h], ex[h], ey[h]);
    // mist keeps the solid angle as a float, and samples with that float.
    vf omega = to_float(r[0].solid_angle, r[1].solid_angle);
    const vi within =
        (omega >= sc.min_spherical_solid_angle) & (omega <= sc.max_spherical_solid_angle);
    omega = (mask & within) ? omega : vf{};
    if (u1 && any(omega > 0)) {
        vd omega_d[2], v1[2], v2[2], a[2], b[2];
        to_double(omega, omega_d[0], omega_d[1]);
        to_double(*u1, v1[0], v1[1]);
        to_double(*u2, v2[0], v2[1]);
        for (int h = 0; h < 2; ++h)
            spherical_lanes::sample(r[h], omega_d[h], v1[h], v2[h], a[h], b[h]);
        const vi sampled = omega > 0;
        *u1 = sampled ? to_float(a[0], a[1]) : *u1;
        *u2 = sampled ? to_float(b[0], b[1]) : *u2;
    }
    return omega;
}

/// A ray that found quad light emission: the hit (lanes light_hit, prim, u, v), the ray's
/// direction, the vertex it left with the solid-angle pdf of its direction there, its depth and
/// the path throughput.
struct EmissionQuery {
    vi light_hit;
    vu prim;
    vf u, v;
    vf dx, dy, dz;
    vf from_x, from_y, from_z, from_pdf;
    vi depth;
    vf beta_r, beta_g, beta_b;
};
struct Emission {
    vf r, g, b;
};

/// The emission a ray found, times the throughput: counted at the camera and under NEE off,
/// weighted against light sampling from the vertex it left under MIS, 0 under NEE on.
__attribute__((always_inline)) inline Emission emission(const KernelScene& sc, const Tables& t,
                                                        const EmissionQuery& q) {
    const vf zero = vf{}, one = splat(1.0f);
    const vu light = q.light_hit ? q.prim >> 1 : vu{};
    // Light sampling's density, n light samples in all (mist's path_trace: n pmf pdf).
    const vf pmf = t.pick_probability(sc, light) * float(sc.light_samples);
    const QuadLanes ql = quad_lanes(t, light, light);
    const vf cx = ql.cx, cy = ql.cy, cz = ql.cz, abx = ql.abx, aby = ql.aby, abz = ql.abz;
    const vf acx = ql.acx, acy = ql.acy, acz = ql.acz, nlx = ql.nx, nly = ql.ny, nlz = ql.nz;
    // Triangles (a, b, c) and (a, c, d) of the quad a, a+ab, a+ab+ac, a+ac.
    const vi odd = (q.prim & 1u) != 0;
    const vf wab = odd ? q.u : q.u + q.v, wac = odd ? q.u + q.v : q.v;
    const vf lx = cx + abx * wab + acx * wac, ly = cy + aby * wab + acy * wac,
             lz = cz + abz * wab + acz * wac;
    const vi front = (q.dx * nlx + q.dy * nly + q.dz * nlz) < 0;
    const vf qx = lx - q.from_x, qy = ly - q.from_y, qz = lz - q.from_z;
    const vf dist2 = qx * qx + qy * qy + qz * qz;
    const vf cos_l = -(qx * nlx + qy * nly + qz * nlz) / vsqrt(vmax(dist2, splat(1e-30f)));
    const vf area = t.quad_area(light);
    vf pdf_light =
        ((cos_l > 0) & (dist2 > 0)) ? pmf * dist2 / (vmax(cos_l, splat(1e-30f)) * area) : zero;
    if (sc.mis) {
        // Where light sampling from the vertex before would have been by solid angle.
        const vi near = solid_angle_lanes(t, q.light_hit & front & (q.depth > 0) & (pdf_light > 0),
                                          light, q.from_x, q.from_y, q.from_z);
        if (any(near)) {
            const vf omega =
                spherical_solid_angle(sc, near, ql, q.from_x, q.from_y, q.from_z, nullptr, nullptr);
            pdf_light = omega > 0 ? pmf / vmax(omega, splat(1e-30f)) : pdf_light;
        }
    }
    const vf w = q.depth == 0 || sc.nee_off ? one
                 : sc.mis ? mis_weight(q.from_pdf, pdf_light, sc.balance, sc.mis_power)
                          : zero;
    const vf e = (q.light_hit & front) ? w : zero;
    return {q.beta_r * t.light_intensity[0](light) * e, q.beta_g * t.light_intensity[1](light) * e,
            q.beta_b * t.light_intensity[2](light) * e};
}

/// The lanes' path state, structure of arrays.
struct Lanes {
    alignas(32) float ox[kLanes], oy[kLanes], oz[kLanes];
    alignas(32) float dx[kLanes], dy[kLanes], dz[kLanes];
    alignas(32) float beta_r[kLanes], beta_g[kLanes], beta_b[kLanes];
    alignas(32) float l_r[kLanes], l_g[kLanes], l_b[kLanes];
    /// Technique AOVs (only with TileFilms::nee): the radiance found by NEE and by bounces.
    alignas(32) float nee_r[kLanes], nee_g[kLanes], nee_b[kLanes];
    alignas(32) float bsdf_r[kLanes], bsdf_g[kLanes], bsdf_b[kLanes];
    alignas(32) uint32_t key[kLanes];  ///< SampleNumbers::key
    alignas(32) uint32_t rev[kLanes];  ///< SampleNumbers::rev
    alignas(32) uint32_t dim[kLanes];  ///< next dimension
    alignas(32) int depth[kLanes];
    alignas(32) int pixel[kLanes];  ///< image index (y * width + x); -1: lane empty
    alignas(32) int slot[kLanes];   ///< index in the tile's film
    alignas(32) uint32_t sample[kLanes];
    alignas(32) int camera[kLanes];      ///< 1 while the lane's ray is its camera ray
    alignas(32) float prev_pdf[kLanes];  ///< solid-angle pdf of the direction that led here
    alignas(32) float prev_x[kLanes], prev_y[kLanes], prev_z[kLanes];  ///< the vertex it left
};

/// The tile's samples in the order mist's tile loop takes them (pixel-major, sample-minor),
/// skipping pixels that are not active: counters, not divisions.
class SampleCursor {
  public:
    SampleCursor(const TileRequest& r, int image_width)
        : m_r(r), m_width(image_width), m_x(r.x0), m_y(r.y0) {
        m_done = r.sample_count == 0 || r.x1 <= r.x0 || r.y1 <= r.y0;
        skip_inactive();
    }
    bool done() const { return m_done; }
    int x() const { return m_x; }
    int y() const { return m_y; }
    int slot() const { return m_slot; }  ///< index in the tile's film
    uint32_t sample() const { return m_r.first_sample + m_index; }
    void advance() {
        if (++m_index < m_r.sample_count) return;
        m_index = 0;
        next_pixel();
        skip_inactive();
    }

  private:
    void next_pixel() {
        ++m_slot;
        if (++m_x < m_r.x1) return;
        m_x = m_r.x0;
        m_done = ++m_y >= m_r.y1;
    }
    void skip_inactive() {
        while (!m_done && m_r.active && !m_r.active[size_t(m_y) * size_t(m_width) + size_t(m_x)])
            next_pixel();
    }

    const TileRequest& m_r;
    int m_width;
    int m_x, m_y, m_slot = 0;
    uint32_t m_index = 0;
    bool m_done = false;
};

/// The random numbers of samples `sample` of pixels `pixel`.
SampleNumbers numbers_for(const KernelScene& sc, vu pixel, vu sample) {
    // The sample index is hashed before it meets the pixel's base: with base + sample, two
    // pixels whose bases differ by less than the spp shared a run of samples (expected: about 3
    // pixel pairs of a 144 x 96 image at 64 spp).
    const vu base = hash32((vu{} + sc.seed) ^ hash32(pixel + 0x9e3779b9u));
    if (sc.sobol_dim1_reversed) return {base, reverse_bits(sample), sc.sobol_dim1_reversed};
    return {hash32(base ^ hash32(sample + 0x632be5abu)), vu{}, nullptr};
}

/// Starts the samples that the regeneration gave the `fresh` lanes (their pixel, slot and
/// sample set, and their pixel's coordinates in px, py): the sample's key, its camera ray
/// (mist's Camera::generate_ray, jittered by dimensions 0 and 1), an empty path.
void start_samples(const KernelScene& sc, Lanes& s, vi fresh, vf px, vf py) {
    const vu pixel = ldu(reinterpret_cast<const unsigned*>(s.pixel)), sample = ldu(s.sample);
    const SampleNumbers rn = numbers_for(sc, pixel, sample);
    const vi centre = sc.centered_first_sample ? sample == 0u : vi{};
    vf jx, jy;
    rn.get2(vu{}, jx, jy);
    const vf x = px + (centre ? splat(0.5f) : jx);
    const vf y = py + (centre ? splat(0.5f) : jy);
    const float half_w = 0.5f * float(sc.width), half_h = 0.5f * float(sc.height);
    const vf a = sc.tan_half_x * (x - half_w) / half_w;
    const vf b = sc.tan_half_y * (half_h - y) / half_h;
    const vf dx = sc.cam_u[0] * a + sc.cam_v[0] * b - sc.cam_w[0];
    const vf dy = sc.cam_u[1] * a + sc.cam_v[1] * b - sc.cam_w[1];
    const vf dz = sc.cam_u[2] * a + sc.cam_v[2] * b - sc.cam_w[2];
    const vf inv = 1.0f / vsqrt(dx * dx + dy * dy + dz * dz);
    const vf zero = vf{}, one = splat(1.0f);
    st(s.key, fresh ? rn.key : ldu(s.key));
    st(s.rev, fresh ? rn.rev : ldu(s.rev));
    st(s.dim, fresh ? vu{} + 2u : ldu(s.dim));
    st(s.ox, fresh ? splat(sc.eye[0]) : ldf(s.ox));
    st(s.oy, fresh ? splat(sc.eye[1]) : ldf(s.oy));
    st(s.oz, fresh ? splat(sc.eye[2]) : ldf(s.oz));
    st(s.dx, fresh ? dx * inv : ldf(s.dx));
    st(s.dy, fresh ? dy * inv : ldf(s.dy));
    st(s.dz, fresh ? dz * inv : ldf(s.dz));
    float* const starts_at_one[] = {s.beta_r, s.beta_g, s.beta_b};
    for (float* f : starts_at_one) st(f, fresh ? one : ldf(f));
    float* const starts_at_zero[] = {s.l_r,    s.l_g,    s.l_b,   s.prev_pdf, s.prev_x,
                                     s.prev_y, s.prev_z, s.nee_r, s.nee_g,    s.nee_b,
                                     s.bsdf_r, s.bsdf_g, s.bsdf_b};
    for (float* f : starts_at_zero) st(f, fresh ? zero : ldf(f));
    st(s.depth, fresh ? vi{} : ldi(s.depth));
    st(s.camera, fresh ? vi{} + 1 : ldi(s.camera));
}

/// One valid sample into its pixel.
inline void add_sample(PixelAccumulator& p, const float x[3]) {
    ++p.count;
    for (int c = 0; c < 3; ++c) {
        const double v = double(x[c]);
        p.sum[c] += v;
        p.sum_sq[c] += v * v;
    }
}

/// A sample that is not finite and non-negative, dropped as mist's tile loop drops it
/// (classify_sample): counted by kind, and the first in (sample, pixel) order kept.
void count_invalid(const float x[3], uint32_t sample, int pixel, TileResult& out) {
    bool nan = false, inf = false;
    for (int c = 0; c < 3; ++c) {
        nan |= x[c] != x[c];
        inf |= x[c] == kInfinity || x[c] == -kInfinity;
    }
    nan ? ++out.nan : inf ? ++out.inf : ++out.negative;
    if (out.first_invalid_pixel < 0 || sample < out.first_invalid_sample ||
        (sample == out.first_invalid_sample && pixel < out.first_invalid_pixel)) {
        out.first_invalid_pixel = pixel;
        out.first_invalid_sample = sample;
    }
}

/// The `ends` lanes' samples into the films (or counted as invalid: then into none of them,
/// as mist's tile loop does); the lanes are emptied.
void finish_samples(const TileFilms& films, Lanes& s, vi ends, TileResult& out) {
    const vf r = ldf(s.l_r), g = ldf(s.l_g), b = ldf(s.l_b);
    // Finite and non-negative in every channel (NaN fails x >= 0).
    const vi ok = finite(r) & finite(g) & finite(b) & (r >= 0) & (g >= 0) & (b >= 0);
    const unsigned end_bits = unsigned(_mm256_movemask_ps(__m256(ends)));
    const unsigned ok_bits = unsigned(_mm256_movemask_ps(__m256(ok)));
    out.samples += uint64_t(__builtin_popcount(end_bits));
    for (unsigned m = end_bits; m != 0; m &= m - 1) {
        const int k = __builtin_ctz(m);
        const float x[3] = {s.l_r[k], s.l_g[k], s.l_b[k]};
        if (ok_bits & (1u << k)) {
            add_sample(films.radiance[s.slot[k]], x);
            if (films.nee) {
                const float nee[3] = {s.nee_r[k], s.nee_g[k], s.nee_b[k]};
                const float bsdf[3] = {s.bsdf_r[k], s.bsdf_g[k], s.bsdf_b[k]};
                add_sample(films.nee[s.slot[k]], nee);
                add_sample(films.bsdf[s.slot[k]], bsdf);
            }
        } else {
            count_invalid(x, s.sample[k], s.pixel[k], out);
        }
        s.pixel[k] = -1;
    }
}

/// Lane k of a packet as one ray.
RTCRay lane_ray(const RTCRay8& r, int k) {
    RTCRay one;
    one.org_x = r.org_x[k], one.org_y = r.org_y[k], one.org_z = r.org_z[k];
    one.dir_x = r.dir_x[k], one.dir_y = r.dir_y[k], one.dir_z = r.dir_z[k];
    one.tnear = r.tnear[k], one.tfar = r.tfar[k], one.time = 0;
    one.mask = 0xffffffffu, one.id = 0, one.flags = 0;
    return one;
}

/// The valid lanes of `rays`, before they are traced, appended to `record` until it is full.
void record_rays(RayRecord* record, const RTCRay8& rays, const int* valid, const int* kind) {
    if (!record) return;
    for (int k = 0; k < kLanes; ++k) {
        if (!valid[k] || record->size == record->capacity) continue;
        record->rays[record->size] = lane_ray(rays, k);
        record->kinds[record->size++] = uint8_t(kind[k]);
    }
}

/// rtcIntersect8 of the valid lanes, or each of them with rtcIntersect1.
void intersect(const KernelScene& sc, const int* valid, RTCIntersectContext& context,
               RTCRayHit8& rh) {
    if (!sc.single_rays) {
        rtcIntersect8(valid, sc.rtc, &context, &rh);
        return;
    }
    for (int k = 0; k < kLanes; ++k) {
        if (!valid[k]) continue;
        RTCRayHit one;
        one.ray = lane_ray(rh.ray, k);
        one.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        one.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(sc.rtc, &context, &one);
        rh.hit.geomID[k] = one.hit.geomID, rh.hit.primID[k] = one.hit.primID;
        rh.hit.u[k] = one.hit.u, rh.hit.v[k] = one.hit.v;
        rh.hit.Ng_x[k] = one.hit.Ng_x, rh.hit.Ng_y[k] = one.hit.Ng_y;
        rh.hit.Ng_z[k] = one.hit.Ng_z, rh.ray.tfar[k] = one.ray.tfar;
    }
}

/// rtcOccluded8 of the valid lanes, or each of them with rtcOccluded1 (tfar < 0: occluded).
void occluded(const KernelScene& sc, const int* valid, RTCIntersectContext& context,
              RTCRay8& rays) {
    if (!sc.single_rays) {
        rtcOccluded8(valid, sc.rtc, &context, &rays);
        return;
    }
    for (int k = 0; k < kLanes; ++k) {
        if (!valid[k]) continue;
        RTCRay one = lane_ray(rays, k);
        rtcOccluded1(sc.rtc, &context, &one);
        rays.tfar[k] = one.tfar;
    }
}

/// Every lane of `r` set to the ray (o, d) over [0, tfar], as Embree wants a fresh ray.
inline void set_rays(RTCRay8& r, vf ox, vf oy, vf oz, vf dx, vf dy, vf dz, vf tfar) {
    st(r.org_x, ox), st(r.org_y, oy), st(r.org_z, oz);
    st(r.dir_x, dx), st(r.dir_y, dy), st(r.dir_z, dz);
    st(r.tnear, vf{}), st(r.tfar, tfar), st(r.time, vf{});
    st(r.mask, vu{} + 0xffffffffu), st(r.id, vu{}), st(r.flags, vu{});
}

/// Closest-hit rays (o, d) in every lane of `rh`, their hits cleared.
inline void set_closest_rays(RTCRayHit8& rh, vf ox, vf oy, vf oz, vf dx, vf dy, vf dz) {
    set_rays(rh.ray, ox, oy, oz, dx, dy, dz, splat(kInfinity));
    st(rh.hit.geomID, vu{} + RTC_INVALID_GEOMETRY_ID);
    st(rh.hit.instID[0], vu{} + RTC_INVALID_GEOMETRY_ID);
}

inline void init_context(RTCIntersectContext& c) {
    // rtcInitIntersectContext by hand: that inline function is not compiled in this file.
    c.flags = RTC_INTERSECT_CONTEXT_FLAG_INCOHERENT;
    c.filter = nullptr;
    c.instID[0] = RTC_INVALID_GEOMETRY_ID;
}

}  // namespace

TileResult render_tile(const KernelScene& sc, const TileRequest& request, const TileFilms& films,
                       RayRecord* record) {
    TileResult out;
    const bool aovs = films.nee != nullptr;
    Lanes s{};  // empty lanes are read (and masked) too
    for (int k = 0; k < kLanes; ++k) s.pixel[k] = -1;
    SampleCursor cursor(request, sc.width);

    alignas(32) RTCRayHit8 rh;
    alignas(32) RTCRay8 shadow;
    alignas(32) int valid[kLanes], shadow_valid[kLanes], kind[kLanes];
    alignas(32) float contrib_r[kLanes], contrib_g[kLanes], contrib_b[kLanes];
    const int shadow_kind[kLanes] = {kRecordedShadow, kRecordedShadow, kRecordedShadow,
                                     kRecordedShadow, kRecordedShadow, kRecordedShadow,
                                     kRecordedShadow, kRecordedShadow};
    const int bounce_kind[kLanes] = {kRecordedBounce, kRecordedBounce, kRecordedBounce,
                                     kRecordedBounce, kRecordedBounce, kRecordedBounce,
                                     kRecordedBounce, kRecordedBounce};
    RTCIntersectContext context;
    init_context(context);
    const Tables t(sc);

    for (;;) {
        // Regenerate: empty lanes take the tile's next samples.
        int active = 0;
        alignas(32) int fresh[kLanes];
        alignas(32) float fresh_x[kLanes], fresh_y[kLanes];
        for (int k = 0; k < kLanes; ++k) {
            fresh[k] = 0;
            if (s.pixel[k] < 0 && !cursor.done()) {
                fresh[k] = -1;
                fresh_x[k] = float(cursor.x()), fresh_y[k] = float(cursor.y());
                s.pixel[k] = cursor.y() * sc.width + cursor.x();
                s.slot[k] = cursor.slot();
                s.sample[k] = cursor.sample();
                cursor.advance();
            }
            active += s.pixel[k] >= 0;
        }
        if (active == 0) break;
        const vi fresh_lanes = ldi(fresh);
        if (any(fresh_lanes)) start_samples(sc, s, fresh_lanes, ldf(fresh_x), ldf(fresh_y));

        // Closest hits.
        for (int k = 0; k < kLanes; ++k) {
            valid[k] = s.pixel[k] >= 0 ? -1 : 0;
            kind[k] = s.camera[k] ? kRecordedCamera : kRecordedBounce;
        }
        set_closest_rays(rh, ldf(s.ox), ldf(s.oy), ldf(s.oz), ldf(s.dx), ldf(s.dy), ldf(s.dz));
        record_rays(record, rh.ray, valid, kind);
        intersect(sc, valid, context, rh);
        out.rays += uint64_t(active);

        // Shade all 8 lanes at once. Lanes that are empty, missed, or compute what does not
        // apply to them, do so on clamped indices, and their results are masked.
        const vf zero = vf{}, one = splat(1.0f);
        const vu zero_u = vu{};
        const vi live = ldi(valid) != 0;
        const vi hit = live & (ldu(rh.hit.geomID) != RTC_INVALID_GEOMETRY_ID);
        const vu geom = hit ? ldu(rh.hit.geomID) : zero_u;
        const vu prim = hit ? ldu(rh.hit.primID) : zero_u;
        const vi kind_code = t.geom_kind.as_int(geom);
        const vi light_hit = hit & (kind_code == int32_t(kGeometryQuadLights));
        const vi sphere_hit = hit & (kind_code == int32_t(kGeometrySpheres));
        const vi mesh_hit = hit & (kind_code == int32_t(kGeometryMesh));
        const vi surface_hit = mesh_hit | sphere_hit;
        const vu tri = mesh_hit ? vu(t.geom_triangle_offset.as_int(geom)) + prim : zero_u;
        const vu i0 = gather(sc.triangle_vertices, tri * 3u);
        const vu i1 = gather(sc.triangle_vertices, tri * 3u + 1u);
        const vu i2 = gather(sc.triangle_vertices, tri * 3u + 2u);
        const vf u = hit ? ldf(rh.hit.u) : zero, v = hit ? ldf(rh.hit.v) : zero;
        const vf b0 = 1.0f - u - v;
        const vf x0v = gather(sc.vertex_x, i0), y0v = gather(sc.vertex_y, i0),
                 z0v = gather(sc.vertex_z, i0);
        const vf x1v = gather(sc.vertex_x, i1), y1v = gather(sc.vertex_y, i1),
                 z1v = gather(sc.vertex_z, i1);
        const vf x2v = gather(sc.vertex_x, i2), y2v = gather(sc.vertex_y, i2),
                 z2v = gather(sc.vertex_z, i2);
        // Barycentric rebuild and its error bound (mist's triangle_point).
        vf px = x0v * b0 + x1v * u + x2v * v;
        vf py = y0v * b0 + y1v * u + y2v * v;
        vf pz = z0v * b0 + z1v * u + z2v * v;
        vf ex = kGamma7 * (vabs(x0v * b0) + vabs(x1v * u) + vabs(x2v * v));
        vf ey = kGamma7 * (vabs(y0v * b0) + vabs(y1v * u) + vabs(y2v * v));
        vf ez = kGamma7 * (vabs(z0v * b0) + vabs(z1v * u) + vabs(z2v * v));
        const vf dx = ldf(s.dx), dy = ldf(s.dy), dz = ldf(s.dz);
        // Embree's geometric normal for triangles; spheres are rebuilt one lane at a time by
        // mist's own sphere_hit (the divergent, scalar part of this kernel).
        vf gx = mesh_hit ? ldf(rh.hit.Ng_x) : zero, gy = mesh_hit ? ldf(rh.hit.Ng_y) : zero,
           gz = mesh_hit ? ldf(rh.hit.Ng_z) : one;
        vu material = gather(sc.triangle_material, tri);
        if (any(sphere_hit)) {
            for (int k = 0; k < kLanes; ++k) {
                if (!sphere_hit[k]) continue;
                const float o[3] = {s.ox[k], s.oy[k], s.oz[k]};
                const float d[3] = {s.dx[k], s.dy[k], s.dz[k]};
                float p[3], e[3], n[3];
                uint32_t m = 0;
                sc.sphere_hit(sc.sphere_user, rh.hit.primID[k], o, d, rh.ray.tfar[k], p, e, n, &m);
                px[k] = p[0], py[k] = p[1], pz[k] = p[2];
                ex[k] = e[0], ey[k] = e[1], ez[k] = e[2];
                gx[k] = n[0], gy[k] = n[1], gz[k] = n[2];
                material[k] = m;
            }
        }
        const vi depth = ldi(s.depth);
        const vf beta_r = ldf(s.beta_r), beta_g = ldf(s.beta_g), beta_b = ldf(s.beta_b);

        {
            const Emission e =
                emission(sc, t,
                         {light_hit, prim, u, v, dx, dy, dz, ldf(s.prev_x), ldf(s.prev_y),
                          ldf(s.prev_z), ldf(s.prev_pdf), depth, beta_r, beta_g, beta_b});
            vf er = e.r, eg = e.g, eb = e.b;
            if (sc.material_emission) {
                // An emissive surface's light, found by this ray: counted fully at every depth
                // under every NEE mode, as in mist's path_trace (it is not a light NEE samples).
                const vf zero_f = vf{};
                er += surface_hit ? beta_r * t.emission[0](material) : zero_f;
                eg += surface_hit ? beta_g * t.emission[1](material) : zero_f;
                eb += surface_hit ? beta_b * t.emission[2](material) : zero_f;
            }
            accumulate(s.l_r, s.l_g, s.l_b, er, eg, eb);
            if (aovs) {
                // The bounces' technique: emission found after at least one bounce.
                const vi bounced = depth > 0;
                const vf zero_f = vf{};
                accumulate(s.bsdf_r, s.bsdf_g, s.bsdf_b, bounced ? er : zero_f,
                           bounced ? eg : zero_f, bounced ? eb : zero_f);
            }
        }

        // The shading normal from the vertex normals, as mist's Scene::rebuild_hit: the
        // barycentric blend, unit, on the geometric normal's side (none where it is zero).
        vf nsx = zero, nsy = zero, nsz = zero;
        vi smooth = vi{};
        if (sc.vertex_normal_x && any(mesh_hit)) {
            const float* nxs = sc.vertex_normal_x;
            const float* nys = sc.vertex_normal_y;
            const float* nzs = sc.vertex_normal_z;
            nsx = gather(nxs, i0) * b0 + gather(nxs, i1) * u + gather(nxs, i2) * v;
            nsy = gather(nys, i0) * b0 + gather(nys, i1) * u + gather(nys, i2) * v;
            nsz = gather(nzs, i0) * b0 + gather(nzs, i1) * u + gather(nzs, i2) * v;
            const vf len = vsqrt(nsx * nsx + nsy * nsy + nsz * nsz);
            smooth = mesh_hit & (len > 0);
            const vf inv = 1.0f / vmax(len, splat(1e-30f));
            const vf orient = (nsx * gx + nsy * gy + nsz * gz) >= 0 ? inv : -inv;
            nsx *= orient, nsy *= orient, nsz *= orient;
        }
        // The geometric normal, unit, turned towards the viewer, and the shading normal with it.
        const vf ginv = 1.0f / vsqrt(vmax(gx * gx + gy * gy + gz * gz, splat(1e-30f)));
        const vf side = (gx * dx + gy * dy + gz * dz) > 0 ? -ginv : ginv;
        gx *= side, gy *= side, gz *= side;
        if (any(smooth)) {
            const vf flip = side < 0 ? splat(-1.0f) : one;
            nsx *= flip, nsy *= flip, nsz *= flip;
            // mist's make_shading_point: an interpolated normal that faces away from the viewer
            // (near silhouettes) is replaced by the geometric one.
            smooth &= (nsx * dx + nsy * dy + nsz * dz) < 0;
        }
        nsx = smooth ? nsx : gx, nsy = smooth ? nsy : gy, nsz = smooth ? nsz : gz;
        const vf offset = kSpawnErrorMargin * (vabs(gx) * ex + vabs(gy) * ey + vabs(gz) * ez);
        const vf ox = px + gx * offset, oy = py + gy * offset, oz = pz + gz * offset;
        const vf kr = t.kd[0](material), kg = t.kd[1](material), kb = t.kd[2](material);
        const vf sr = t.ks[0](material), sg = t.ks[1](material), sb = t.ks[2](material);
        const vf shin = t.shininess(material), spec_p = t.specular_probability(material);
        const vi is_ggx = t.is_ggx.as_int(material) != 0;
        const bool any_ggx = any(is_ggx & surface_hit);
        const bool any_phong = any(~is_ggx & surface_hit);
        // A GGX material's specular_probability is its own lobe's, not Phong's.
        const vi has_lobe = (spec_p > 0) & ~is_ggx;
        // Whether any lane has a Phong lobe: if none, its pow is skipped for all 8 (a uniform
        // branch, as a wavefront renderer would sort or skip per material).
        const bool any_lobe = any(has_lobe & surface_hit);
        // mist's Material::reflects(): every material but the lights' black one (a GGX lobe
        // with ks = 0 still has Schlick's Fresnel term at grazing angles).
        const vi reflects = surface_hit & (t.reflects.as_int(material) != 0);
        // The mirror direction of wo = -d about the normal, for the Phong lobe.
        // Shading is in the frame of the shading normal ns; the geometric normal g only
        // offsets rays and keeps them on the viewer's side of the surface.
        const vf cos_o = -(dx * nsx + dy * nsy + dz * nsz);
        const vf rx = 2.0f * cos_o * nsx + dx, ry = 2.0f * cos_o * nsy + dy,
                 rz = 2.0f * cos_o * nsz + dz;
        // mist's Phong::eval (times cos) and ::pdf for world direction w, cos_i = w . n > 0:
        // f cos = (kd / pi + ks (s + 2) / (2 pi) max(0, r . w)^s) cos_i,
        // pdf = (1 - t) cos_i / pi + t (s + 1) / (2 pi) max(0, r . w)^s.
        auto phong = [&](vf wx, vf wy, vf wz, vf cos_i, vf& fr, vf& fg, vf& fb, vf& pdf) {
            const vf cos_r = vmax(zero, rx * wx + ry * wy + rz * wz);
            const vf lobe =
                any_lobe ? (has_lobe ? vpow(cos_r, shin) * (0.5f * kInvPi) : zero) : zero;
            const vf spec = (shin + 2.0f) * lobe;
            fr = (kr * kInvPi + sr * spec) * cos_i;
            fg = (kg * kInvPi + sg * spec) * cos_i;
            fb = (kb * kInvPi + sb * spec) * cos_i;
            pdf = (1.0f - spec_p) * cos_i * kInvPi + spec_p * (shin + 1.0f) * lobe;
        };
        // mist's Ggx::eval (times cos) and ::pdf (Walter et al. 2007 with a diffuse base,
        // renderer/materials/ggx.h), in the frame (f1, f2, n) around the normal.
        const vf alpha = t.alpha(material), alpha2 = alpha * alpha;
        const vf nsign = nsz >= 0 ? one : splat(-1.0f);
        const vf na = -1.0f / (nsign + nsz), nb = nsx * nsy * na;
        const vf f1x = 1.0f + nsign * nsx * nsx * na, f1y = nsign * nb, f1z = -nsign * nsx;
        const vf f2x = nb, f2y = nsign + nsy * nsy * na, f2z = -nsy;
        const vf wo_x = -(dx * f1x + dy * f1y + dz * f1z), wo_y = -(dx * f2x + dy * f2y + dz * f2z);
        const vf wo_z = cos_o;
        auto g1 = [&](vf c) {
            const vf c2 = c * c;
            return c > 0 ? 2.0f * c / (c + vsqrt(c2 + alpha2 * (1.0f - c2))) : zero;
        };
        // D of the half vector with sin^2 from its x and y, as mist's ggx_d (warp.h: from the
        // cosine, sin^2 near the normal resolves only steps of 1.2e-7).
        auto ggx_d = [&](vf sin2, vf c) {
            const vf k = sin2 + c * c * alpha2;
            return c > 0 ? alpha2 / (kPi * k * k) : zero;
        };
        const vf g1_o = any_ggx ? g1(wo_z) : zero;
        auto ggx = [&](vf wx, vf wy, vf wz, vf cos_i, vf& fr, vf& fg, vf& fb, vf& pdf) {
            const vf wi_x = wx * f1x + wy * f1y + wz * f1z, wi_y = wx * f2x + wy * f2y + wz * f2z;
            const vf sx = wi_x + wo_x, sy = wi_y + wo_y, sz = cos_i + wo_z;
            const vf len = vsqrt(sx * sx + sy * sy + sz * sz);
            const vi has_h = len > 0;
            const vf inv_len = 1.0f / vmax(len, splat(1e-30f));
            const vf hz = sz * inv_len;
            const vf wi_h = vmax(zero, (wi_x * sx + wi_y * sy + cos_i * sz) * inv_len);
            const vf m = 1.0f - wi_h, m2 = m * m, schlick = m2 * m2 * m;
            const vf d = ggx_d((sx * sx + sy * sy) * inv_len * inv_len, hz);
            const vf spec = has_h ? g1(cos_i) * g1_o * d / (4.0f * cos_i * wo_z) : zero;
            fr = (kr * kInvPi + (sr + (1.0f - sr) * schlick) * spec) * cos_i;
            fg = (kg * kInvPi + (sg + (1.0f - sg) * schlick) * spec) * cos_i;
            fb = (kb * kInvPi + (sb + (1.0f - sb) * schlick) * spec) * cos_i;
            pdf = (1.0f - spec_p) * cos_i * kInvPi +
                  (has_h ? spec_p * g1_o * d / (4.0f * wo_z) : zero);
        };
        // The material's f cos and BSDF-sampling pdf, Phong or GGX per lane.
        // Each is skipped where no lane that hit a surface has it.
        auto bsdf = [&](vf wx, vf wy, vf wz, vf cos_i, vf& fr, vf& fg, vf& fb, vf& pdf) {
            if (any_phong) {
                phong(wx, wy, wz, cos_i, fr, fg, fb, pdf);
            } else {
                fr = fg = fb = pdf = zero;
            }
            if (!any_ggx) return;
            vf gr, gg, gb, gpdf;
            ggx(wx, wy, wz, cos_i, gr, gg, gb, gpdf);
            fr = is_ggx ? gr : fr, fg = is_ggx ? gg : fg, fb = is_ggx ? gb : fb;
            pdf = is_ggx ? gpdf : pdf;
            const vi above = (cos_i > 0) & (wo_z > 0);
            fr = above ? fr : zero, fg = above ? fg : zero, fb = above ? fb : zero;
            pdf = above ? pdf : zero;
        };

        // Random numbers (SampleNumbers: a counter hash, or Sobol'), per lane and dimension, in
        // mist's order: per light sample the light pick (when there are several lights) and the
        // point on the light, then the bounce and the roulette.
        const vu dim = ldu(s.dim);
        const SampleNumbers rn{ldu(s.key), ldu(s.rev), sc.sobol_dim1_reversed};
        const uint32_t light_dims = sc.light_count > 1 ? 3u : 2u;
        const vu bounce_dim = dim + uint32_t(sc.light_samples) * light_dims;
        vf u1, u2;
        rn.get2(bounce_dim, u1, u2);
        const vf u_lobe = rn.get1(bounce_dim + 2u);
        const vf u_rr = rn.get1(bounce_dim + 3u);
        st(s.dim, bounce_dim + 4u);

        // NEE: light_samples times one light picked uniformly or by power; a point or
        // directional light's one sample or a quad light's area sample, the shadow ray's ends
        // offset as mist's spawn_shadow_ray(_towards) does; each sample's shadow rays traced as
        // one packet. With n samples each counts 1 / n, and its MIS weight takes n times its
        // pdf (mist's direct_light_one_light: Veach 1997, eq. 9.13). Under NEE off, instead,
        // every delta light once, with weight 1 (mist's direct_light_delta_only: no ray can
        // find them).
        const float n_samples = sc.nee_off ? 1.0f : float(sc.light_samples);
        const int nee_rounds = sc.nee_off           ? sc.delta_light_count
                               : sc.light_count > 0 ? sc.light_samples
                                                    : 0;  // lit by emissive surfaces alone
        for (int k = 0; k < nee_rounds; ++k) {
            const vu dk = dim + uint32_t(k) * light_dims;
            vf u_light = zero, ul1 = zero, ul2 = zero;
            if (!sc.nee_off) {
                if (sc.light_count > 1) u_light = rn.get1(dk);
                rn.get2(sc.light_count > 1 ? dk + 1u : dk, ul1, ul2);
            }
            if (sc.light_stratum && k < sc.light_strata_side * sc.light_strata_side) {
                // mist's stratified_2d: sample k in cell (k mod side, k / side) of a side x side
                // grid, clamped to the floats whose exact values lie in the cell.
                float cell[6];
                sc.light_stratum(sc.light_strata_side, k, cell);
                const float side = float(sc.light_strata_side);
                ul1 = vmin(vmax((cell[0] + ul1) / side, splat(cell[2])), splat(cell[3]));
                ul2 = vmin(vmax((cell[1] + ul2) / side, splat(cell[4])), splat(cell[5]));
            }
            const vu lrow = sc.nee_off ? vu{} + sc.delta_lights[k] : t.pick_light(sc, u_light);
            const vi l = vi(lrow);
            const vf pmf = sc.nee_off ? one : t.pick_probability(sc, lrow);
            const vi is_quad = l < sc.quad_light_count;
            const vi is_directional = t.light_directional.as_int(lrow) != 0;
            const vu qrow = is_quad ? lrow : zero_u;  // quad tables: clamped for point lights
            // The point light's position, the directional light's direction (towards it), or the
            // quad light's corner, edges and normal.
            const QuadLanes ql = quad_lanes(t, lrow, qrow);
            const vf lpx = ql.cx, lpy = ql.cy, lpz = ql.cz, abx = ql.abx, aby = ql.aby,
                     abz = ql.abz;
            const vf acx = ql.acx, acy = ql.acy, acz = ql.acz, nlx = ql.nx, nly = ql.ny,
                     nlz = ql.nz;
            // Where mist samples the quad light by solid angle, (ul1, ul2) are warped as mist's.
            const vi wants_light = reflects & (depth < sc.max_bounces);
            const vi near = solid_angle_lanes(t, wants_light & is_quad, qrow, px, py, pz);
            vf s1 = ul1, s2 = ul2;
            const vf omega =
                any(near) ? spherical_solid_angle(sc, near, ql, px, py, pz, &s1, &s2) : zero;
            // The light point: the point light itself, or corner + s1 ab + s2 ac.
            const vf yx = is_quad ? lpx + abx * s1 + acx * s2 : lpx;
            const vf yy = is_quad ? lpy + aby * s1 + acy * s2 : lpy;
            const vf yz = is_quad ? lpz + abz * s1 + acz * s2 : lpz;
            const vf lx = is_directional ? lpx : yx - px, ly = is_directional ? lpy : yy - py,
                     lz = is_directional ? lpz : yz - pz;
            const vf dist2 = lx * lx + ly * ly + lz * lz;
            const vf inv_dist = 1.0f / vmax(vsqrt(dist2), splat(1e-30f));
            const vf wx = lx * inv_dist, wy = ly * inv_dist, wz = lz * inv_dist;
            // A directional light is infinitely far, with no falloff (mist's DirectionalLight).
            const vf dist = is_directional ? splat(kInfinity) : vsqrt(dist2);
            const vf cos_s = wx * nsx + wy * nsy + wz * nsz;     // at the surface
            const vf cos_l = -(wx * nlx + wy * nly + wz * nlz);  // at a quad light
            const vf falloff = is_directional ? one
                                              : t.light_attenuation[0](lrow) +
                                                    t.light_attenuation[1](lrow) * dist +
                                                    t.light_attenuation[2](lrow) * dist2;
            const vf area = t.quad_area(qrow);
            // Light sample density in solid angle, light choice included (1 for a point light:
            // its contribution is intensity / falloff, divided by the pmf).
            const vf pdf_quad = omega > 0 ? pmf / vmax(omega, splat(1e-30f))
                                          : pmf * dist2 / (vmax(cos_l, splat(1e-30f)) * area);
            const vi ok = is_quad ? (cos_l > 0) : (falloff > 0);
            // mist's light_sample_contribution: the light above the geometric surface too.
            vi lit =
                wants_light & (cos_s > 0) & ((wx * gx + wy * gy + wz * gz) > 0) & (dist > 0) & ok;
            vf fr, fg, fb, pdf_brdf;
            bsdf(wx, wy, wz, cos_s, fr, fg, fb, pdf_brdf);
            // mist traces no shadow ray where the BSDF is black for the light's direction.
            lit &= (fr > 0) | (fg > 0) | (fb > 0);
            const vf pdf_bsdf = sc.brdf_sampling         ? pdf_brdf
                                : sc.hemisphere_sampling ? splat(0.5f * kInvPi)
                                                         : cos_s * kInvPi;
            const vf w = sc.mis ? (is_quad ? mis_weight(n_samples * pdf_quad, pdf_bsdf, sc.balance,
                                                        sc.mis_power)
                                           : one)
                                : one;
            const vf scale =
                lit ? w / (n_samples * (is_quad ? pdf_quad : pmf * vmax(falloff, splat(1e-30f))))
                    : zero;
            st(contrib_r, beta_r * fr * t.light_intensity[0](lrow) * scale);
            st(contrib_g, beta_g * fg * t.light_intensity[1](lrow) * scale);
            st(contrib_b, beta_b * fb * t.light_intensity[2](lrow) * scale);
            // A quad light's end is moved off the light towards the surface (its normal faces
            // the surface wherever cos_l > 0) by mist's margin times its error bound.
            const vf eyx = t.quad_error[0](qrow), eyy = t.quad_error[1](qrow),
                     eyz = t.quad_error[2](qrow);
            const vf toff =
                kSpawnErrorMargin * (vabs(nlx) * eyx + vabs(nly) * eyy + vabs(nlz) * eyz);
            const vf tx = yx + nlx * toff - ox, ty = yy + nly * toff - oy,
                     tz = yz + nlz * toff - oz;
            const vf tlen = vsqrt(tx * tx + ty * ty + tz * tz);
            const vf tinv = 1.0f / vmax(tlen, splat(1e-30f));
            const vf sdx = is_quad ? tx * tinv : wx, sdy = is_quad ? ty * tinv : wy,
                     sdz = is_quad ? tz * tinv : wz;
            const vf tfar = (is_quad ? tlen : dist) * (1.0f - kShadowEpsilon);
            // mist's is_valid_ray: a NaN ray would walk the whole tree.
            lit &= finite(ox) & finite(oy) & finite(oz) & finite(sdx) & finite(sdy) & finite(sdz) &
                   ((sdx * sdx + sdy * sdy + sdz * sdz) > 0) & ~(tfar < 0);
            st(shadow_valid, lit);
            set_rays(shadow, ox, oy, oz, sdx, sdy, sdz, tfar);

            int shadows = 0;
            for (int lane = 0; lane < kLanes; ++lane) shadows += shadow_valid[lane] != 0;
            if (shadows > 0) {
                record_rays(record, shadow, shadow_valid, shadow_kind);
                occluded(sc, shadow_valid, context, shadow);
                out.rays += uint64_t(shadows);
                const vi add = ldi(shadow_valid) & (ldf(shadow.tfar) >= 0);
                const vf cr = add ? ldf(contrib_r) : zero, cg = add ? ldf(contrib_g) : zero,
                         cb = add ? ldf(contrib_b) : zero;
                accumulate(s.l_r, s.l_g, s.l_b, cr, cg, cb);
                if (aovs) accumulate(s.nee_r, s.nee_g, s.nee_b, cr, cg, cb);  // its technique
            }
        }

        // Bounce: a cosine sample around the normal, or (BSDF sampling, the specular lobe
        // chosen with probability t) a power-cosine sample around the mirror direction; weight
        // f cos / pdf. Not after the last bounce; under NEE on, with nothing emissive but the
        // lights, the last bounce's ray could find nothing that counts and is not traced.
        const vi specular_lobe = sc.brdf_sampling ? (u_lobe < spec_p) : vi{};
        const vi specular = specular_lobe & ~is_ggx & surface_hit;  // Phong's power-cosine lobe
        const vi ggx_specular = specular_lobe & is_ggx & surface_hit;
        vf sp, cp;
        sincos_2pi(u2, sp, cp);
        const bool any_specular = any(specular);
        const vf z_cosine = sc.hemisphere_sampling ? u1 : vsqrt(vmax(zero, 1.0f - u1));
        const vf z =
            any_specular ? (specular ? vpow(u1, 1.0f / (shin + 1.0f)) : z_cosine) : z_cosine;
        const vf rho = vsqrt(vmax(zero, 1.0f - z * z));
        const vf lxl = rho * cp, lyl = rho * sp, lzl = z;
        // Frame around the lobe's axis (Duff et al. 2017, branchless).
        const vf axx = specular ? rx : nsx, axy = specular ? ry : nsy, axz = specular ? rz : nsz;
        const vf sign = axz >= 0 ? one : splat(-1.0f);
        const vf a = -1.0f / (sign + axz);
        const vf b = axx * axy * a;
        const vf t1x = 1.0f + sign * axx * axx * a, t1y = sign * b, t1z = -sign * axx;
        const vf t2x = b, t2y = sign + axy * axy * a, t2z = -axy;
        vf nx = t1x * lxl + t2x * lyl + axx * lzl, ny = t1y * lxl + t2y * lyl + axy * lzl,
           nz = t1z * lxl + t2z * lyl + axz * lzl;
        if (any(ggx_specular)) {
            // GGX's specular lobe: a normal visible from wo (Heitz 2018; mist's
            // sample_ggx_visible_normal), wo reflected about it, back to world space.
            const vf vx0 = alpha * wo_x, vy0 = alpha * wo_y, vz0 = wo_z;
            const vf vinv = 1.0f / vsqrt(vmax(vx0 * vx0 + vy0 * vy0 + vz0 * vz0, splat(1e-30f)));
            const vf vhx = vx0 * vinv, vhy = vy0 * vinv, vhz = vz0 * vinv;
            const vf len2 = vhx * vhx + vhy * vhy;
            const vf tinv = 1.0f / vsqrt(vmax(len2, splat(1e-30f)));
            const vf e1x = len2 > 0 ? -vhy * tinv : one, e1y = len2 > 0 ? vhx * tinv : zero;
            // e2 = vh x e1 (e1.z = 0).
            const vf e2x = -vhz * e1y, e2y = vhz * e1x, e2z = vhx * e1y - vhy * e1x;
            const vf rr = vsqrt(u1);
            const vf p1 = rr * cp;
            const vf sw = 0.5f * (1.0f + vhz);
            const vf p2 = (1.0f - sw) * vsqrt(vmax(zero, 1.0f - p1 * p1)) + sw * rr * sp;
            const vf p3 = vsqrt(vmax(zero, 1.0f - p1 * p1 - p2 * p2));
            const vf nhx = e1x * p1 + e2x * p2 + vhx * p3, nhy = e1y * p1 + e2y * p2 + vhy * p3,
                     nhz = e2z * p2 + vhz * p3;
            const vf hx0 = alpha * nhx, hy0 = alpha * nhy, hz0 = vmax(zero, nhz);
            const vf hinv = 1.0f / vsqrt(vmax(hx0 * hx0 + hy0 * hy0 + hz0 * hz0, splat(1e-30f)));
            const vf hx = hx0 * hinv, hy = hy0 * hinv, hz = hz0 * hinv;
            const vf two_oh = 2.0f * (wo_x * hx + wo_y * hy + wo_z * hz);
            const vf lx = two_oh * hx - wo_x, ly = two_oh * hy - wo_y, lz = two_oh * hz - wo_z;
            nx = ggx_specular ? f1x * lx + f2x * ly + nsx * lz : nx;
            ny = ggx_specular ? f1y * lx + f2y * ly + nsy * lz : ny;
            nz = ggx_specular ? f1z * lx + f2z * ly + nsz * lz : nz;
        }
        const vf cos_n = nx * nsx + ny * nsy + nz * nsz;
        vf fr, fg, fb, pdf_brdf;
        bsdf(nx, ny, nz, cos_n, fr, fg, fb, pdf_brdf);
        const vf pdf_dir = sc.brdf_sampling         ? pdf_brdf
                           : sc.hemisphere_sampling ? splat(0.5f * kInvPi)
                                                    : cos_n * kInvPi;
        const vf inv_pdf = 1.0f / vmax(pdf_dir, splat(1e-30f));
        vf wr = fr * inv_pdf, wg = fg * inv_pdf, wb = fb * inv_pdf;
        // NEE on, and nothing but the lights emits.
        const bool last_ray_useless = !sc.nee_off && !sc.mis && !sc.material_emission;
        vi bounce = reflects &
                    (last_ray_useless ? depth + 1 < sc.max_bounces : depth < sc.max_bounces) &
                    (cos_n > 0) & (pdf_dir > 0) & ((wr > 0) | (wg > 0) | (wb > 0)) &
                    // mist's path_trace: no bounce below the geometric surface.
                    ((nx * gx + ny * gy + nz * gz) > 0) &
                    // mist's is_valid_ray: a path whose next ray is not finite ends there.
                    finite(ox) & finite(oy) & finite(oz) & finite(nx) & finite(ny) & finite(nz) &
                    ((nx * nx + ny * ny + nz * nz) > 0);
        if (sc.russian_roulette) {
            // mist's rule: continue with probability min(max component of throughput, 1).
            const vf tr = beta_r * wr, tg = beta_g * wg, tb = beta_b * wb;
            const vf survive =
                vmax(vmax(vmax(tr, tg), tb) > 1.0f ? one : vmax(vmax(tr, tg), tb), zero);
            const vi played = bounce & (depth >= sc.rr_depth);
            bounce &= ~played | (u_rr < survive);
            const vf inv_survive = played ? 1.0f / vmax(survive, splat(1e-30f)) : one;
            wr *= inv_survive, wg *= inv_survive, wb *= inv_survive;
        }
        st(s.ox, bounce ? ox : ldf(s.ox));
        st(s.oy, bounce ? oy : ldf(s.oy));
        st(s.oz, bounce ? oz : ldf(s.oz));
        st(s.dx, bounce ? nx : dx);
        st(s.dy, bounce ? ny : dy);
        st(s.dz, bounce ? nz : dz);
        st(s.beta_r, beta_r * (bounce ? wr : one));
        st(s.beta_g, beta_g * (bounce ? wg : one));
        st(s.beta_b, beta_b * (bounce ? wb : one));
        st(s.prev_pdf, pdf_dir);
        st(s.prev_x, px), st(s.prev_y, py), st(s.prev_z, pz);
        st(s.depth, depth - bounce);  // bounce is -1 where true
        st(s.camera, vi{});
        const vi ends = live & ~bounce;

        // A bounce whose ray is its path's last (traced under MIS and NEE off only) can find
        // nothing but emission: traced now, its lane's path ends in this round, instead of
        // taking a round of full shading for that alone (the same estimator, the same rays).
        const vi last = bounce & (depth + 1 >= sc.max_bounces);
        vi path_ends = ends;
        if (any(last)) {
            alignas(32) int last_valid[kLanes];
            st(last_valid, last);
            set_closest_rays(rh, ox, oy, oz, nx, ny, nz);
            record_rays(record, rh.ray, last_valid, bounce_kind);
            intersect(sc, last_valid, context, rh);
            out.rays += uint64_t(__builtin_popcount(unsigned(_mm256_movemask_ps(__m256(last)))));
            const vi found = last & (ldu(rh.hit.geomID) != RTC_INVALID_GEOMETRY_ID);
            const vu found_geom = found ? ldu(rh.hit.geomID) : zero_u;
            const vi found_kind = t.geom_kind.as_int(found_geom);
            const vi found_light = found & (found_kind == int32_t(kGeometryQuadLights));
            const Emission e = emission(
                sc, t,
                {found_light, found_light ? ldu(rh.hit.primID) : zero_u,
                 found_light ? ldf(rh.hit.u) : zero, found_light ? ldf(rh.hit.v) : zero, nx, ny, nz,
                 px, py, pz, pdf_dir, depth + 1, beta_r * wr, beta_g * wg, beta_b * wb});
            vf er = found_light ? e.r : zero, eg = found_light ? e.g : zero,
               eb = found_light ? e.b : zero;
            if (sc.material_emission) {
                // An emissive surface found by the last ray: its material without the rebuild.
                const vi found_mesh = found & (found_kind == int32_t(kGeometryMesh));
                const vi found_sphere = found & (found_kind == int32_t(kGeometrySpheres));
                const vu found_prim = found ? ldu(rh.hit.primID) : zero_u;
                const vu found_tri =
                    found_mesh ? vu(t.geom_triangle_offset.as_int(found_geom)) + found_prim
                               : zero_u;
                const vu m = found_sphere ? gather(sc.sphere_material, found_prim)
                                          : gather(sc.triangle_material, found_tri);
                const vi surface = found_mesh | found_sphere;
                er += surface ? beta_r * wr * t.emission[0](m) : zero;
                eg += surface ? beta_g * wg * t.emission[1](m) : zero;
                eb += surface ? beta_b * wb * t.emission[2](m) : zero;
            }
            accumulate(s.l_r, s.l_g, s.l_b, er, eg, eb);
            if (aovs) accumulate(s.bsdf_r, s.bsdf_g, s.bsdf_b, er, eg, eb);  // after a bounce
            path_ends |= last;
        }
        if (any(path_ends)) finish_samples(films, s, path_ends, out);
    }
    return out;
}

void sample_numbers(const KernelScene& sc, uint32_t pixel, const uint32_t sample[8], uint32_t dim,
                    bool pair, float x[8], float y[8]) {
    // The caller's arrays need not be 32-byte aligned: copied through aligned ones.
    alignas(32) uint32_t samples[kLanes];
    alignas(32) float out_x[kLanes], out_y[kLanes];
    __builtin_memcpy(samples, sample, sizeof samples);
    const SampleNumbers rn = numbers_for(sc, vu{} + pixel, ldu(samples));
    vf a = splat(0.0f), b = splat(0.0f);
    if (pair) {
        rn.get2(vu{} + dim, a, b);
    } else {
        a = rn.get1(vu{} + dim);
    }
    st(out_x, a), st(out_y, b);
    __builtin_memcpy(x, out_x, sizeof out_x);
    __builtin_memcpy(y, out_y, sizeof out_y);
}

void quad_solid_angle_lanes(const KernelScene& sc, const int32_t light[8], const float px[8],
                            const float py[8], const float pz[8], float u1[8], float u2[8],
                            float solid_angle[8]) {
    alignas(32) int32_t rows[kLanes];
    alignas(32) float p[3][kLanes], u[2][kLanes], out[kLanes];
    __builtin_memcpy(rows, light, sizeof rows);
    __builtin_memcpy(p[0], px, sizeof p[0]), __builtin_memcpy(p[1], py, sizeof p[1]);
    __builtin_memcpy(p[2], pz, sizeof p[2]);
    __builtin_memcpy(u[0], u1, sizeof u[0]), __builtin_memcpy(u[1], u2, sizeof u[1]);
    const Tables t(sc);
    const vu row = vu(ldi(rows));
    const vi mask = solid_angle_lanes(t, vi{} - 1, row, ldf(p[0]), ldf(p[1]), ldf(p[2]));
    vf a = ldf(u[0]), b = ldf(u[1]);
    st(out, spherical_solid_angle(sc, mask, quad_lanes(t, row, row), ldf(p[0]), ldf(p[1]),
                                  ldf(p[2]), &a, &b));
    st(u[0], a), st(u[1], b);
    __builtin_memcpy(u1, u[0], sizeof u[0]), __builtin_memcpy(u2, u[1], sizeof u[1]);
    __builtin_memcpy(solid_angle, out, sizeof out);
}

}  // namespace mist_wavefront
