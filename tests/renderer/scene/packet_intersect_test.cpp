// Scene::intersect_packet (camera rays traced 8 at a time with rtcIntersect8) against
// Scene::intersect (one rtcIntersect1 per ray): the same rays must find the same hits, so the
// tile loop's packets change no image.
#include <gtest/gtest.h>

#include <cmath>

#include "renderer/sampling/rng.h"
#include "renderer/scene/scene.h"
#include "tests/support/render_helpers.h"
#include "tests/support/small_scenes.h"

namespace mist {
namespace {

void expect_same_hit(const SurfaceHit& a, const SurfaceHit& b) {
    for (int k = 0; k < 3; ++k) {
        EXPECT_EQ(a.p[k], b.p[k]);
        EXPECT_EQ(a.p_error[k], b.p_error[k]);
        EXPECT_EQ(a.ng[k], b.ng[k]);
        EXPECT_EQ(a.ns[k], b.ns[k]);
    }
    EXPECT_EQ(a.t, b.t);
    EXPECT_EQ(a.material, b.material);
    EXPECT_EQ(a.light, b.light);
}

TEST(PacketIntersect, FindsWhatSingleRaysFindForEveryPacketSize) {
    // A mesh floor and wall, a sphere (user geometry) and a quad light: every hit rebuild.
    test::LoadedScene s = test::load_test_text(test::small_box_test(32, 24, ""));
    const auto scene = build_scene(s.desc);
    Pcg32 rng = Pcg32::for_sample(7, 0, 0);
    TraceCounters single_counters, packet_counters;
    uint64_t hits = 0, misses = 0, lights = 0, spheres = 0;
    for (int round = 0; round < 200; ++round) {
        const int count = 1 + round % Scene::kPacketSize;
        Ray rays[Scene::kPacketSize];
        // Rays through random film positions (some leave the box through its open sides).
        for (int k = 0; k < count; ++k)
            rays[k] =
                scene->camera.generate_ray(rng.next_float() * 32.0f, rng.next_float() * 24.0f);
        SurfaceHit packet_hits[Scene::kPacketSize];
        bool found[Scene::kPacketSize];
        scene->intersect_packet(rays, count, packet_hits, found, packet_counters);
        for (int k = 0; k < count; ++k) {
            SCOPED_TRACE(testing::Message() << "round " << round << " lane " << k);
            SurfaceHit single;
            const bool single_found = scene->intersect(rays[k], single, single_counters, true);
            ASSERT_EQ(found[k], single_found);
            if (!single_found) {
                ++misses;
                continue;
            }
            ++hits;
            lights += single.light >= 0;
            // small_box_test's sphere: centre (0, 0.4, 0), radius 0.3.
            spheres += std::abs(length(single.p - Vec3f{0, 0.4f, 0}) - 0.3f) < 1e-4f;
            expect_same_hit(packet_hits[k], single);
        }
    }
    EXPECT_EQ(packet_counters.rays, single_counters.rays);
    // The rays reached every kind of surface and also missed.
    EXPECT_GT(hits, 100u);
    EXPECT_GT(misses, 0u);
    EXPECT_GT(lights, 0u);
    EXPECT_GT(spheres, 0u);
}

}  // namespace
}  // namespace mist
