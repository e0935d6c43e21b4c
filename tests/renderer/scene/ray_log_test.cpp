// Recording a pass's rays (renderer/scene/ray_log.h) for mist bench's replay: the log holds
// every ray the render traces, by kind, and the replay traces exactly those.
#include <gtest/gtest.h>

#include <string>

#include "compare/raw_throughput.h"
#include "formats/settings.h"
#include "renderer/render.h"
#include "renderer/wavefront/wavefront_render.h"
#include "tests/support/render_helpers.h"
#include "tests/support/small_scenes.h"

namespace mist {
namespace {

struct KindCounts {
    uint64_t closest = 0, coherent = 0, occlusion = 0;
    uint64_t camera = 0, packets = 0;  ///< camera rays (packet lanes) and packets
};

KindCounts count_kinds(const PassRayLogs& logs) {
    KindCounts k;
    for (const RayLog& t : logs.tiles) {
        EXPECT_EQ(t.kinds.size(), t.rays.size());
        for (LoggedRayKind kind : t.kinds) {
            k.closest += kind == LoggedRayKind::Closest;
            k.coherent += kind == LoggedRayKind::ClosestCoherent;
            k.occlusion += kind == LoggedRayKind::Occlusion;
            k.packets += kind == LoggedRayKind::PacketStart;
            k.camera += kind == LoggedRayKind::PacketStart || kind == LoggedRayKind::PacketLane;
        }
    }
    return k;
}

TEST(RayLog, HoldsEveryRayThePassTracesByKind) {
    // 40 x 24 pixels: 3 x 2 tiles of 16.
    test::LoadedScene s =
        test::load_test_text(test::small_box_test(40, 24, "integrator pathtracer\nmaxdepth 3\n"));
    const auto scene = build_scene(s.desc);
    for (const char* nee : {"off", "on", "mis"}) {
        SCOPED_TRACE(nee);
        RenderSettings settings = s.settings;
        settings.seed = 3;
        settings.kernel = KernelChoice::Specialized;  // camera rays as packets (see below)
        apply_settings(settings, {{"nee", nee, "test"}});
        Film film(40, 24, false);
        const PassStats rendered = render_pass(*scene, settings, film, 0, 4);

        PassRayLogs logs;
        const PassStats recorded = record_pass_rays(*scene, settings, 0, 4, logs);
        EXPECT_EQ(recorded.rays, rendered.rays);  // the same samples, so the same rays
        ASSERT_EQ(logs.tiles.size(), 6u);
        EXPECT_EQ(logs.ray_count(), rendered.rays);
        const KindCounts k = count_kinds(logs);
        EXPECT_EQ(k.camera, 40u * 24u * 4u);  // one camera ray per sample,
        EXPECT_EQ(k.packets, 40u * 24u);      // the 4 samples of a pixel in one packet
        EXPECT_EQ(k.coherent, 0u);            // no single coherent rays
        EXPECT_GT(k.closest, 0u);
        if (std::string(nee) == "off")
            EXPECT_EQ(k.occlusion, 0u);  // no delta lights: no shadow rays
        else
            EXPECT_GT(k.occlusion, 0u);

        const RayReplayResult replay = replay_rays(*scene, logs, 0);
        EXPECT_EQ(replay.rays, logs.ray_count());
        EXPECT_EQ(replay.occlusion_rays, k.occlusion);
        EXPECT_GE(replay.passes, 1u);
        EXPECT_GT(replay.mrays_per_second(), 0);

        // Every other tile (0, 2, 4): 3 logs, camera rays of 3 tiles (16x16, 8x16, 16x8).
        PassRayLogs half;
        half.tile_stride = 2;
        record_pass_rays(*scene, settings, 0, 4, half);
        ASSERT_EQ(half.tiles.size(), 3u);
        EXPECT_EQ(count_kinds(half).camera, (16u * 16u + 8u * 16u + 16u * 8u) * 4u);
    }
}

// The wavefront kernel's rays are logged one by one (it traces 8 paths' rays at a time, not a
// pixel's camera rays together): camera rays as single coherent rays.
TEST(RayLog, HoldsEveryRayOfTheWavefrontKernelByKind) {
    test::LoadedScene s =
        test::load_test_text(test::small_box_test(40, 24, "integrator pathtracer\nmaxdepth 3\n"));
    const auto scene = build_scene(s.desc);
    RenderSettings settings = s.settings;
    settings.seed = 3;
    settings.kernel = KernelChoice::Wavefront;
    if (!wavefront_fallback_reason(*scene, settings).empty())
        GTEST_SKIP() << wavefront_fallback_reason(*scene, settings);
    for (const char* nee : {"off", "on", "mis"}) {
        SCOPED_TRACE(nee);
        apply_settings(settings, {{"nee", nee, "test"}});
        Film film(40, 24, false);
        const PassStats rendered = render_pass(*scene, settings, film, 0, 4);
        ASSERT_TRUE(rendered.wavefront);
        PassRayLogs logs;
        const PassStats recorded = record_pass_rays(*scene, settings, 0, 4, logs);
        EXPECT_EQ(recorded.rays, rendered.rays);
        EXPECT_EQ(logs.ray_count(), rendered.rays);
        const KindCounts k = count_kinds(logs);
        EXPECT_EQ(k.coherent, 40u * 24u * 4u);  // one camera ray per sample
        EXPECT_EQ(k.packets, 0u);
        EXPECT_GT(k.closest, 0u);
        if (std::string(nee) == "off")
            EXPECT_EQ(k.occlusion, 0u);
        else
            EXPECT_GT(k.occlusion, 0u);
        const RayReplayResult replay = replay_rays(*scene, logs, 0);
        EXPECT_EQ(replay.rays, logs.ray_count());
        EXPECT_EQ(replay.occlusion_rays, k.occlusion);
    }
}

}  // namespace
}  // namespace mist
