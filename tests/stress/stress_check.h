#pragma once
// What every stress render is checked for, and how two stress renders are compared.
//  - render_checked(): the real progressive tile loop (render_progressive), keeping the
//    RenderResult so that the invalid-sample counts (NaN, Inf, negative: dropped and counted by
//    the tile loop) are reported and checked, and counting pixels whose mean or variance is not
//    finite (the film must never hold one).
//  - agreement(): the Z-test of tests/support/image_compare.h on b x b blocks (Šidák over
//    blocks, channels and `family` renders; pass at >= 99.75 % of blocks) and on the whole
//    image, plus compare/comparison.h's consistency_check() and its biased() flag.
#include <cstdint>
#include <string>

#include "compare/comparison.h"
#include "renderer/progressive.h"
#include "renderer/render_settings.h"
#include "renderer/scene/scene.h"
#include "tests/support/image_compare.h"

namespace mist::test {

struct CheckedRender {
    Film film;
    RenderResult result;
    size_t nonfinite_pixels = 0;  ///< mean or variance not finite in some channel
    size_t short_pixels = 0;      ///< pixels with fewer valid samples than spp
    double seconds = 0;
};

/// Renders `settings.spp` samples per pixel with the calling thread's TBB arena.
CheckedRender render_checked(const Scene& scene, const RenderSettings& settings);
CheckedRender render_checked(const SceneDesc& desc, const RenderSettings& settings);

/// gtest expectations: no non-finite pixel and, unless `allow_invalid`, no invalid sample.
/// Prints the counts either way.
void expect_clean(const CheckedRender& r, const std::string& label, bool allow_invalid = false);

/// A path tracer configuration: brdf + MIS (power heuristic), max_depth 5, Russian roulette,
/// independent sampler.
RenderSettings path_settings(int spp, uint64_t seed, NeeMode nee = NeeMode::Mis,
                             DirectionSampling sampling = DirectionSampling::Brdf,
                             int max_depth = 5);

struct Agreement {
    ZTestResult blocks, whole;
    Consistency consistency;
    /// Whether consistency().biased() counts (every stress case asserts it since the check
    /// became robust to heavy-tailed estimates; the option stays for diagnosis).
    bool require_consistency = true;
    bool passes() const;
    std::string describe() const;
};

inline constexpr double kRequiredPassFraction = 0.9975;

/// Compares render `a` against `reference` as described above; on failure writes the images
/// (write_comparison) under `name`.
Agreement agreement(const Film& a, const Film& reference, double family, const std::string& name,
                    int block = 4, bool require_consistency = true);

/// Number of pixels of `film` whose mean differs from `value` by more than `rel` relative.
size_t pixels_not_equal(const Film& film, double value, double rel);

}  // namespace mist::test
