// Cost of one quad-light sample (next-event estimation) under each quad_light_sampling rule,
// from points spread over a box below the light: area samples, spherical-rectangle (solid
// angle) samples, and the auto rule, which picks one of the two per point.
#include <benchmark/benchmark.h>

#include <vector>

#include "renderer/lights/quad_light.h"
#include "renderer/sampling/rng.h"

namespace {

void BM_QuadLightSample(benchmark::State& state) {
    const auto mode = static_cast<mist::QuadLightSampling>(state.range(0));
    const mist::QuadLight light =
        mist::QuadLight::make({-0.25f, 1.0f, -0.25f}, {0.5f, 0, 0}, {0, 0, 0.5f}, {10, 10, 10});
    mist::Pcg32 rng(1, 2);
    std::vector<mist::Vec3f> points(1024);
    for (mist::Vec3f& p : points)
        p = {2 * rng.next_float() - 1, 0.99f * rng.next_float(), 2 * rng.next_float() - 1};
    size_t i = 0;
    for (auto _ : state) {
        const mist::Vec2f u{rng.next_float(), rng.next_float()};
        benchmark::DoNotOptimize(light.sample(points[i], u, mode));
        i = (i + 1) & 1023;
    }
    state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_QuadLightSample)
    ->ArgName("mode")
    ->Arg(int(mist::QuadLightSampling::Area))
    ->Arg(int(mist::QuadLightSampling::SolidAngle))
    ->Arg(int(mist::QuadLightSampling::Auto));

}  // namespace
