// Cost of one camera sample's random numbers: the dimensions a 5-bounce path with next-event
// estimation draws (pixel offset, then per bounce a light pick, a light point, a lobe choice,
// a direction and a roulette draw), for each sampler kind; 64 samples per pixel.
#include <benchmark/benchmark.h>

#include "renderer/sampling/sampler.h"

namespace {

constexpr int kBounces = 5;
constexpr int kDimensionsPerPath = 2 + kBounces * (1 + 2 + 1 + 2 + 1);

void BM_SamplerPath(benchmark::State& state) {
    const auto kind = static_cast<mist::SamplerKind>(state.range(0));
    uint64_t pixel = 0;
    uint32_t index = 0;
    for (auto _ : state) {
        mist::Sampler sampler(kind, 7, pixel, index);
        const mist::Vec2f offset = sampler.pixel_offset(kind, index);
        float sum = offset.x + offset.y;
        for (int b = 0; b < kBounces; ++b) {
            sum += sampler.next_1d();
            const mist::Vec2f light = sampler.next_2d();
            sum += sampler.next_1d();
            const mist::Vec2f direction = sampler.next_2d();
            sum += sampler.next_1d() + light.x * light.y + direction.x * direction.y;
        }
        benchmark::DoNotOptimize(sum);
        if (++index == 64) index = 0, ++pixel;
    }
    state.SetItemsProcessed(state.iterations() * kDimensionsPerPath);
    state.SetLabel("items = dimensions");
}
BENCHMARK(BM_SamplerPath)
    ->ArgName("kind")
    ->Arg(int(mist::SamplerKind::Independent))
    ->Arg(int(mist::SamplerKind::Sobol));

}  // namespace
