#pragma once
/**
 * Chooses one light for next-event estimation: uniformly (the course's "simple normalization",
 * P = 1 / number of lights) or in proportion to each light's power. The probability of the light
 * a BSDF ray hit is needed for its MIS weight, so pmf(i) must match sample() exactly.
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
        double total = 0;
        for (float p : powers) total += std::max(0.0f, p);
        if (selection == LightSelection::Power && total > 0) {
            for (size_t i = 0; i < n; ++i) m_pmf[i] = float(std::max(0.0f, powers[i]) / total);
        }
        // The cdf is kept in double: in float, a light of relative power 1e-9 would have a
        // positive pmf but an empty interval of u.
        m_cdf.resize(n);
        double acc = 0;
        for (size_t i = 0; i < n; ++i) m_cdf[i] = acc += double(m_pmf[i]);
        if (n) m_cdf.back() = 1.0;
    }

    bool empty() const { return m_pmf.empty(); }
    size_t size() const { return m_pmf.size(); }
    float pmf(uint32_t light) const { return m_pmf[light]; }

    /// Returns the chosen light for u in [0,1); lights of zero probability are never chosen.
    uint32_t sample(float u) const {
        const auto it = std::upper_bound(m_cdf.begin(), m_cdf.end(), double(u));
        uint32_t i = uint32_t(std::min<size_t>(it - m_cdf.begin(), m_cdf.size() - 1));
        while (i > 0 && m_pmf[i] == 0) --i;  // cdf plateaus: step back to a light that has mass
        return i;
    }

  private:
    std::vector<float> m_pmf;
    std::vector<double> m_cdf;
};

}  // namespace mist
