// Cost of one BSDF sample (direction, weight, pdf) and of one eval + pdf (what a light sample
// with MIS pays), per material type, for directions spread over the hemisphere.
#include <benchmark/benchmark.h>

#include <vector>

#include "renderer/materials/material.h"
#include "renderer/sampling/rng.h"
#include "renderer/sampling/warp.h"

namespace {

mist::Material material(int type) {
    switch (type) {
        case 0:
            return mist::Material::make_lambert({0.7f, 0.6f, 0.5f});
        case 1:
            return mist::Material::make_phong({0.5f, 0.5f, 0.5f}, {0.3f, 0.3f, 0.3f}, 30.0f);
        default:
            return mist::Material::make_ggx({0.5f, 0.5f, 0.5f}, {0.3f, 0.3f, 0.3f}, 0.2f);
    }
}

std::vector<mist::Vec3f> hemisphere_directions(mist::Pcg32& rng) {
    std::vector<mist::Vec3f> d(1024);
    for (mist::Vec3f& w : d)
        w = mist::sample_cosine_hemisphere({rng.next_float(), rng.next_float()});
    return d;
}

void BM_BsdfSample(benchmark::State& state) {
    const mist::Material m = material(int(state.range(0)));
    mist::Pcg32 rng(3, 4);
    const std::vector<mist::Vec3f> wo = hemisphere_directions(rng);
    size_t i = 0;
    for (auto _ : state) {
        const float u_lobe = rng.next_float();
        const mist::Vec2f u{rng.next_float(), rng.next_float()};
        benchmark::DoNotOptimize(m.sample(wo[i], u_lobe, u));
        i = (i + 1) & 1023;
    }
    state.SetItemsProcessed(state.iterations());
}

void BM_BsdfEvalPdf(benchmark::State& state) {
    const mist::Material m = material(int(state.range(0)));
    mist::Pcg32 rng(5, 6);
    const std::vector<mist::Vec3f> wo = hemisphere_directions(rng);
    const std::vector<mist::Vec3f> wi = hemisphere_directions(rng);
    size_t i = 0;
    for (auto _ : state) {
        benchmark::DoNotOptimize(m.eval(wo[i], wi[(i * 7) & 1023]));
        benchmark::DoNotOptimize(m.pdf(wo[i], wi[(i * 7) & 1023]));
        i = (i + 1) & 1023;
    }
    state.SetItemsProcessed(state.iterations());
}

// 0 = Lambert, 1 = modified Phong, 2 = GGX (each with a diffuse and a specular lobe but Lambert).
BENCHMARK(BM_BsdfSample)->ArgName("material")->DenseRange(0, 2);
BENCHMARK(BM_BsdfEvalPdf)->ArgName("material")->DenseRange(0, 2);

}  // namespace
