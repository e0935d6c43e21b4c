#pragma once
/**
 * Chooses one light for next-event estimation: uniformly (the course's "simple normalization",
 * P = 1 / number of lights) or in proportion to each light's power. The probability of the light
 * a BSDF ray hit is needed for its MIS weight, so pmf(i) must match sample() exactly.
 *
 * Sampling is O(1) whatever the number of lights: Walker's alias method with Vose's stable
 * construction ("A Linear Algorithm for Generating Random Numbers with a Given Distribution",
 * IEEE TSE 1991). u picks a bucket, its fractional part decides between the bucket's own light
 * and its alias. Built in double so that a light of relative power 1e-9 keeps its share.
 */
#include <algorithm>
#include <cstdint>
#include <vector>

#include "renderer/render_settings.h"

namespace mist {

class LightSampler {
  public:
    LightSampler() = default;
    LightSampler(const std::vector<float>& powers, LightSelection selection) {
        const size_t n = powers.size();
        m_pmf.assign(n, n ? 1.0f / float(n) : 0.0f);
        std::vector<double> p(n, n ? 1.0 / double(n) : 0.0);
        double total = 0;
        for (float w : powers) total += std::max(0.0f, w);
        if (selection == LightSelection::Power && total > 0) {
            for (size_t i = 0; i < n; ++i) {
                p[i] = double(std::max(0.0f, powers[i])) / total;
                m_pmf[i] = float(p[i]);
            }
        }
        build_alias_table(p);
    }

    bool empty() const { return m_pmf.empty(); }
    size_t size() const { return m_pmf.size(); }
    float pmf(uint32_t light) const { return m_pmf[light]; }
    /// The alias table (for the wavefront kernel's own copy): bucket i keeps light i with
    /// probability keep(i), else gives alias(i).
    double keep(size_t bucket) const { return m_bucket[bucket].keep; }
    uint32_t alias(size_t bucket) const { return m_bucket[bucket].alias; }

    /// Returns the chosen light for u in [0,1); lights of zero probability are never chosen.
    uint32_t sample(float u) const {
        const double scaled = double(u) * double(m_bucket.size());
        const size_t i = std::min(size_t(scaled), m_bucket.size() - 1);
        const Bucket& b = m_bucket[i];
        return scaled - double(i) < b.keep ? uint32_t(i) : b.alias;
    }

  private:
    struct Bucket {
        double keep = 1;  ///< probability, within the bucket, of its own light
        uint32_t alias = 0;
    };

    void build_alias_table(const std::vector<double>& p) {
        const size_t n = p.size();
        m_bucket.assign(n, Bucket{});
        std::vector<double> scaled(n);
        std::vector<uint32_t> small, large;
        for (size_t i = 0; i < n; ++i) {
            scaled[i] = p[i] * double(n);
            (scaled[i] < 1.0 ? small : large).push_back(uint32_t(i));
        }
        while (!small.empty() && !large.empty()) {
            const uint32_t s = small.back(), l = large.back();
            small.pop_back();
            m_bucket[s] = {scaled[s], l};
            scaled[l] -= 1.0 - scaled[s];  // l gives the rest of s's bucket
            if (scaled[l] < 1.0) {
                large.pop_back();
                small.push_back(l);
            }
        }
        // What is left has scaled ~ 1 up to rounding: those buckets keep their own light. A
        // zero-probability light can only be left here through rounding; never return it.
        for (uint32_t i : large) m_bucket[i] = {1.0, i};
        for (uint32_t i : small) {
            m_bucket[i] = {1.0, i};
            if (p[i] == 0) m_bucket[i] = {0.0, largest(p)};
        }
    }

    static uint32_t largest(const std::vector<double>& p) {
        return uint32_t(std::max_element(p.begin(), p.end()) - p.begin());
    }

    std::vector<float> m_pmf;
    std::vector<Bucket> m_bucket;
};

}  // namespace mist
