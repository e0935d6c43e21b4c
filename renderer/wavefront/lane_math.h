#pragma once
// sin and cos of 2 pi u, log2, exp2 and pow for 8 lanes, and the MIS weight that uses pow: GCC
// has no vector form of std::sin or std::pow to call. lane_math_test.cpp holds them against
// std:: and mist's mis.h.
#include "renderer/wavefront/simd_lanes.h"

namespace mist_wavefront {

/// sin and cos of 2 pi u for u in [0, 1): quadrant from 4u, odd and even Taylor polynomials on
/// [0, pi/2) to degree 11 and 10 (truncation under 4.7e-7, cos's at pi/2; with float rounding
/// under 8e-7, lane_math_test.cpp), branch-free.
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

}  // namespace mist_wavefront
