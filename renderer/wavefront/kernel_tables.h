#pragma once
// The scene's per-geometry, per-material and per-light tables as columns read per lane, and the
// light pick (uniform or by power through mist's alias table) that reads them.
#include "renderer/wavefront/simd_lanes.h"
#include "renderer/wavefront/wavefront_kernel.h"

namespace mist_wavefront {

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

}  // namespace mist_wavefront
