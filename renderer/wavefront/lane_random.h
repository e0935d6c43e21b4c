#pragma once
// The wavefront kernel's random numbers: a counter hash per (seed, pixel, sample, dimension),
// or, under sampler=sobol, mist's padded Owen-scrambled Sobol' seeded by the kernel's own hashes.
// wavefront_sobol_test.cpp holds them against mist's sampler.
#include "renderer/wavefront/simd_lanes.h"
#include "renderer/wavefront/wavefront_kernel.h"

namespace mist_wavefront {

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

/// The random numbers of samples `sample` of pixels `pixel`.
inline SampleNumbers numbers_for(const KernelScene& sc, vu pixel, vu sample) {
    // The sample index is hashed before it meets the pixel's base: with base + sample, two
    // pixels whose bases differ by less than the spp shared a run of samples (expected: about 3
    // pixel pairs of a 144 x 96 image at 64 spp).
    const vu base = hash32((vu{} + sc.seed) ^ hash32(pixel + 0x9e3779b9u));
    if (sc.sobol_dim1_reversed) return {base, reverse_bits(sample), sc.sobol_dim1_reversed};
    return {hash32(base ^ hash32(sample + 0x632be5abu)), vu{}, nullptr};
}

}  // namespace mist_wavefront
