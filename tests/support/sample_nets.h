#pragma once
// Stratification checks for low-discrepancy samples: whether 2^k 2D points form a (0, k, 2)-net
// in base 2, and whether 2^k 1D values fall one in each interval of length 2^-k.
#include <string>
#include <vector>

#include "renderer/math/vec.h"

namespace mist::test {

/// Empty string when every elementary interval [i 2^-a, (i+1) 2^-a) x [j 2^-(k-a), ...) holds
/// exactly one of the 2^k points, else a description of the first failure.
inline std::string net_failure(const std::vector<Vec2f>& p, int k) {
    const size_t n = size_t(1) << k;
    if (p.size() != n) return "wrong point count";
    for (int a = 0; a <= k; ++a) {
        std::vector<int> cells(n, 0);
        for (const Vec2f& q : p) {
            const size_t i = size_t(double(q.x) * double(1u << a));
            const size_t j = size_t(double(q.y) * double(1u << (k - a)));
            if (++cells[(i << (k - a)) | j] > 1)
                return "two points in interval " + std::to_string(i) + "/2^" + std::to_string(a) +
                       " x " + std::to_string(j) + "/2^" + std::to_string(k - a);
        }
    }
    return "";
}

/// Empty string when the 2^k values fall one in each interval [i 2^-k, (i+1) 2^-k).
inline std::string strata_failure(const std::vector<float>& v, int k) {
    std::vector<int> cells(size_t(1) << k, 0);
    for (float x : v)
        if (++cells[size_t(double(x) * double(1u << k))] > 1)
            return "two points in one interval of length 2^-" + std::to_string(k);
    return "";
}

}  // namespace mist::test
