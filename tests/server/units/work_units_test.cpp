// How a job is split into work units: the units cover every pixel's samples exactly once, in
// sample-range-major order, and sizes follow UnitSizing.
#include <gtest/gtest.h>

#include <vector>

#include "server/units/work_units.h"

namespace mist::server {
namespace {

/// Samples per pixel that the units give each pixel, and whether each pixel's ranges come in
/// sample order without gaps.
void check_cover(const std::vector<WorkUnit>& units, int w, int h, uint32_t spp) {
    std::vector<uint32_t> next(size_t(w) * size_t(h), 0);
    for (size_t i = 0; i < units.size(); ++i) {
        const WorkUnit& u = units[i];
        ASSERT_EQ(u.index, int(i));
        ASSERT_EQ(u.x0 % 16, 0) << "a unit's tile starts on the renderer's 16 px grid";
        ASSERT_EQ(u.y0 % 16, 0);
        for (int y = u.y0; y < u.y1; ++y)
            for (int x = u.x0; x < u.x1; ++x) {
                uint32_t& n = next[size_t(y) * size_t(w) + size_t(x)];
                ASSERT_EQ(n, u.first_sample) << "pixel " << x << "," << y << " unit " << i;
                n = u.end_sample;
            }
    }
    for (uint32_t n : next) ASSERT_EQ(n, spp);
}

TEST(WorkUnits, CoverEveryPixelsSamplesOnceInSampleOrder) {
    for (const auto& [w, h, spp] : std::vector<std::tuple<int, int, uint32_t>>{
             {640, 480, 64}, {100, 37, 1000}, {16, 16, 1}}) {
        for (const bool adaptive : {false, true}) {
            UnitSizing sizing;
            sizing.target_samples = 20000;
            check_cover(plan_units(w, h, spp, adaptive, sizing), w, h, spp);
        }
    }
}

TEST(WorkUnits, SizesFollowTheTargetAndAdaptiveKeepsWholeRanges) {
    UnitSizing sizing;
    sizing.tile = 64;
    sizing.target_samples = 64 * 64 * 16;
    const std::vector<WorkUnit> u = plan_units(128, 128, 64, false, sizing);
    ASSERT_EQ(u.size(), 4u * 4u) << "4 tiles x 4 ranges of 16 spp";
    EXPECT_EQ(u[0].end_sample - u[0].first_sample, 16u);
    EXPECT_EQ(u[4].first_sample, 16u) << "range-major: all tiles of range 0 come first";
    for (const WorkUnit& x : u) EXPECT_LE(x.samples(), sizing.target_samples);
    const std::vector<WorkUnit> a = plan_units(128, 128, 64, true, sizing);
    ASSERT_EQ(a.size(), 4u) << "adaptive: one unit per tile";
    EXPECT_EQ(a[0].end_sample, 64u);
    // One tile whose samples would fit one unit still comes in min_units ranges.
    const std::vector<WorkUnit> small = plan_units(32, 32, 1000, false, {});
    EXPECT_EQ(small.size(), 8u);
    EXPECT_EQ(small[0].end_sample, 125u);
    EXPECT_EQ(plan_units(32, 32, 3, false, {}).size(), 3u) << "never below 1 spp a unit";
}

TEST(WorkUnits, JsonRoundTripAndBadSpecsAreRefused) {
    const std::vector<WorkUnit> u = plan_units(100, 50, 10, false, {});
    for (const WorkUnit& x : u) {
        const WorkUnit y = work_unit_from_json(to_json(x));
        EXPECT_EQ(y.index, x.index);
        EXPECT_EQ(y.x1, x.x1);
        EXPECT_EQ(y.end_sample, x.end_sample);
    }
    EXPECT_THROW(work_unit_from_json({{"index", 0}}), std::runtime_error);
    EXPECT_THROW(work_unit_from_json({{"index", 0}, {"rect", {0, 0, 0, 4}}, {"samples", {0, 1}}}),
                 std::runtime_error)
        << "an empty rectangle";
    EXPECT_THROW(plan_units(0, 10, 4, false), std::invalid_argument);
}

}  // namespace
}  // namespace mist::server
