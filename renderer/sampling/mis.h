#pragma once
// Multiple importance sampling weights (Veach & Guibas, SIGGRAPH 1995, section 3). Both take
// one sample from each of two techniques. A zero pdf on the evaluated side gives weight 0 and
// two zero pdfs give 0: never 0/0. Infinite pdfs (delta distributions) are handled by callers.
#include <cmath>

namespace mist {

/// Balance heuristic w_f = f / (f + g) (Veach 95, eq. 7 with one sample each).
inline float balance_heuristic(float pdf_f, float pdf_g) {
    if (!(pdf_f > 0)) return 0.0f;
    if (!(pdf_g > 0)) return 1.0f;
    return 1.0f / (1.0f + pdf_g / pdf_f);  // no overflow of pdf_f + pdf_g for huge pdfs
}

/// Power heuristic w_f = f^beta / (f^beta + g^beta) (Veach 95, eq. 9); beta = 2 is the
/// lecture's choice. Computed as 1 / (1 + (g/f)^beta) so large pdfs do not overflow.
inline float power_heuristic(float pdf_f, float pdf_g, float beta) {
    if (!(pdf_f > 0)) return 0.0f;
    if (!(pdf_g > 0)) return 1.0f;
    const float ratio = pdf_g / pdf_f;
    if (beta == 2.0f) return 1.0f / (1.0f + ratio * ratio);
    return 1.0f / (1.0f + std::pow(ratio, beta));
}

}  // namespace mist
