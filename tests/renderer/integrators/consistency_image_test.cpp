// Every path-tracer strategy converges to the same image (hw3 / hw4 scenes): each combination
// of importance_sampling (hemisphere, cosine, brdf) x nee (off, on, mis) with the scene's own
// max_depth and Russian roulette, plus the balance heuristic once and Russian roulette toggled
// once, is rendered at a reduced resolution and Z-tested against a reference of as many spp
// (brdf + MIS, power heuristic, Russian roulette off: for max_depth -1 paths are then capped at
// kMaxPathBounces = 1024 bounces, a bias below 0.8^1024):
//  - per 4 x 4 block, Z = (m1 - m2) / sqrt(var1 + var2) from the two films' variances of the
//    mean, alpha = 0.01 Šidák-corrected over blocks, channels and the scene's combinations,
//    pass at >= 99.75 % of blocks (STYLE.md section 5);
//  - the whole (unmasked) image mean per channel at the same alpha, which catches small
//    uniform biases that no single block resolves.
//
// Where a strategy cannot sample a transport path, its estimator is so heavy-tailed that the
// film's sample variance says nothing about its error (the sample mean is usually below the
// truth and occasionally far above; block Z's have mean < 0 and mean Z^2 >> 1). The spp were
// raised until the Z statistics looked normal (mean Z^2 ~ 1) where that was affordable; the
// rest is excluded, each with its reason, instead of loosening thresholds:
//  - Cornell boxes with Lambert + Phong s = 30 (cornellSimple, cornellRR): everything is
//    tested. At 4096 samples per block (256 spp) hemisphere + nee off failed on cornellRR (a
//    corner block with 0 of ~20 expected light hits); at 32768 (2048 spp) all pass.
//  - cornellMIS (Phong s = 1000, ks = 0.8 sphere): hemisphere and cosine directions land in
//    the lobe (2 pi / (s + 1) ~ 6e-3 sr) ~1e-3 of the time, so its glossy reflections and
//    caustics are rare events for them. Even at 131072 samples per block (8192 spp) their
//    block Z's had mean -0.5 to -1.8 and mean Z^2 1.6 to 6.9 (1 to 6 of 16 blocks beyond
//    z_crit, all low), so for those six combinations only the whole-image mean is tested.
//    brdf with nee on needed 8192 spp (at 2048 its caustics on the walls failed 8 of 64
//    blocks, at 8192 none).
//  - ggx.test: for hemisphere / cosine directions (any nee) and for nee off (any directions),
//    the spheres with alpha < 0.1 are excluded (first surface seen, 5 x 5 sub-pixel rays per
//    pixel, dilated by one pixel). Hemisphere / cosine land in a GGX lobe ~alpha^2 of the time
//    (2e-4 at alpha = 0.01). With nee off the highlights of the lights are only reached after
//    Russian roulette with survival probability = throughput, ~0.01 at the black F0 = 0 sphere's
//    Fresnel highlight: weight 100, probability 1 %, in a sub-pixel highlight.
//  - mis.test: for nee on and for hemisphere / cosine with MIS, the alpha = 0.0005 strip is
//    excluded: light sampling cannot find a ~3e-6 sr lobe under a 0.05 sr light (6e-5 per
//    sample) and neither can hemisphere / cosine directions. With nee off the scene is not
//    tested at all: its four small lights (down to 0.033 x 0.033, 7e-5 sr from the floor) are
//    then hit by bounce rays ~1e-5 of the time, under one hit per block at any affordable spp.
//    That is the scene's point (Veach 1997, fig. 9.2).
//  - blocks darker than 1e-5 in every channel of both renders are not counted (invisible:
//    1.4 LSB at gamma 2.2). They occur on ggx.test's black sphere, where Russian roulette turns
//    a path of throughput 1e-9 into a sample of weight 1e9 with probability 1e-9.
// cornellNEE.test is cornellSimple.test plus `nexteventestimation on`, which the combinations
// override, so only its own settings are rendered for it.
//
// The wavefront kernel (kernel=wavefront, renderer/wavefront/) is tested the same way, against
// the same reference, under its own random numbers: nine of the combinations again with
// kernel=wavefront, under the same exclusions, with a check that it did run (not fall back).
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "renderer/wavefront/wavefront_render.h"
#include "tests/support/image_compare.h"
#include "tests/support/render_helpers.h"
#include "tests/support/test_paths.h"

namespace mist {
namespace {

using Settings = std::vector<std::pair<std::string, std::string>>;

constexpr int kBlock = 4;
constexpr double kRequiredPassFraction = 0.9975;
constexpr double kBlackLevel = 1e-5;

/// Surfaces excluded for a combination (see the file comment).
struct Exclusion {
    float min_ggx_roughness = 0;  ///< GGX surfaces with a smaller alpha are excluded
};

struct Combination {
    Settings settings;
    Exclusion exclude;
    /// Test only the whole-image mean (see the file comment: heavy-tailed block estimates).
    bool whole_image_only = false;
};

std::string describe(const Settings& s) {
    std::string out;
    for (const auto& [k, v] : s) out += (out.empty() ? "" : " ") + k + "=" + v;
    return out;
}

/// 1 for pixels whose first visible surface is not excluded, 0 otherwise.
std::vector<uint8_t> pixel_mask(const Scene& scene, const SceneDesc& desc, const Exclusion& e) {
    const int w = scene.camera.width, h = scene.camera.height;
    std::vector<uint8_t> bad(size_t(w) * size_t(h), 0);
    if (e.min_ggx_roughness <= 0) return std::vector<uint8_t>(bad.size(), 1);
    TraceCounters counters;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int i = 0; i < 5; ++i)
                for (int j = 0; j < 5; ++j) {
                    SurfaceHit hit;
                    if (!scene.intersect(scene.camera.generate_ray(float(x) + 0.25f * float(i),
                                                                   float(y) + 0.25f * float(j)),
                                         hit, counters))
                        continue;
                    if (hit.light >= 0 || hit.material >= desc.materials.size()) continue;
                    const MaterialDesc& m = desc.materials[hit.material];
                    if (m.brdf == BrdfKind::Ggx && m.roughness < e.min_ggx_roughness)
                        bad[size_t(y) * size_t(w) + size_t(x)] = 1;
                }
    std::vector<uint8_t> mask(bad.size(), 1);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int u = x + dx, v = y + dy;
                    if (u >= 0 && v >= 0 && u < w && v < h &&
                        bad[size_t(v) * size_t(w) + size_t(u)])
                        mask[size_t(y) * size_t(w) + size_t(x)] = 0;
                }
    return mask;
}

/// Drops blocks that are below kBlackLevel in every channel of both images.
void drop_black(test::EstimateImage& a, test::EstimateImage& b) {
    for (size_t i = 0; i < a.count.size(); ++i) {
        bool black = true;
        for (size_t c = 0; c < 3; ++c)
            black = black && a.mean[i * 3 + c] < kBlackLevel && b.mean[i * 3 + c] < kBlackLevel;
        if (black) a.count[i] = b.count[i] = 0;
    }
}

struct Outcome {
    test::ZTestResult blocks, whole;
    double excluded_pixels = 0;
    bool whole_image_only = false;
    bool passes() const {
        return (whole_image_only || blocks.pass_fraction() >= kRequiredPassFraction) &&
               whole.passed == whole.tested;
    }
};

Outcome compare(const Film& film, const Film& ref_film, const std::vector<uint8_t>& mask,
                double family, bool whole_image_only = false) {
    const test::EstimateImage img = test::estimate_from_film(film),
                              ref = test::estimate_from_film(ref_film);
    test::EstimateImage a = test::block_average(img, kBlock, &mask),
                        b = test::block_average(ref, kBlock, &mask);
    drop_black(a, b);
    test::ZTestOptions o;
    o.family_size = family;
    o.worst_count = 3;
    Outcome out;
    out.whole_image_only = whole_image_only;
    out.blocks = test::z_test(a, b, o);
    const int all = std::max(img.width, img.height);
    out.whole =
        test::z_test(test::block_average(img, all, &mask), test::block_average(ref, all, &mask), o);
    size_t excluded = 0;
    for (uint8_t m : mask) excluded += m == 0;
    out.excluded_pixels = double(excluded) / double(mask.size());
    return out;
}

std::vector<Combination> every_combination(const test::LoadedScene& s) {
    std::vector<Combination> v;
    for (const char* is : {"hemisphere", "cosine", "brdf"})
        for (const char* nee : {"off", "on", "mis"})
            v.push_back({{{"importance_sampling", is}, {"nee", nee}}, {}});
    v.push_back(
        {{{"importance_sampling", "brdf"}, {"nee", "mis"}, {"mis_heuristic", "balance"}}, {}});
    v.push_back({{{"importance_sampling", "brdf"},
                  {"nee", "mis"},
                  {"russian_roulette", s.settings.russian_roulette ? "off" : "on"}},
                 {}});
    // Russian roulette only after 3 bounces (rr_depth): a different kill pattern, same mean.
    v.push_back({{{"importance_sampling", "brdf"},
                  {"nee", "mis"},
                  {"russian_roulette", "on"},
                  {"rr_depth", "3"}},
                 {}});
    // Quad lights sampled uniformly in solid angle everywhere (spherical rectangles), and by
    // area everywhere, against the default `auto` (solid angle near the light only): alone,
    // and with MIS, whose weights need the same density from pdf_solid_angle.
    for (const char* rule : {"solid_angle", "area"})
        for (const char* nee : {"on", "mis"})
            v.push_back(
                {{{"importance_sampling", "brdf"}, {"nee", nee}, {"quad_light_sampling", rule}},
                 {}});
    // The wavefront kernel: importance_sampling and nee first, as above, so that each scene's
    // exclusions apply to it alike.
    const Settings wavefront[] = {
        {{"importance_sampling", "brdf"}, {"nee", "mis"}},
        {{"importance_sampling", "brdf"}, {"nee", "on"}},
        {{"importance_sampling", "cosine"}, {"nee", "mis"}},
        {{"importance_sampling", "cosine"}, {"nee", "on"}},
        {{"importance_sampling", "hemisphere"}, {"nee", "off"}},
        {{"importance_sampling", "brdf"}, {"nee", "mis"}, {"mis_heuristic", "balance"}},
        {{"importance_sampling", "brdf"},
         {"nee", "mis"},
         {"russian_roulette", s.settings.russian_roulette ? "off" : "on"}},
        {{"importance_sampling", "brdf"}, {"nee", "mis"}, {"quad_light_sampling", "solid_angle"}},
        {{"importance_sampling", "brdf"}, {"nee", "on"}, {"quad_light_sampling", "area"}},
    };
    for (Settings w : wavefront) {
        w.push_back({"kernel", "wavefront"});
        v.push_back({w, {}});
    }
    return v;
}

bool asks_for_wavefront(const Settings& s) {
    for (const auto& [k, v] : s)
        if (k == "kernel" && v == "wavefront") return true;
    return false;
}

/// Loads `file` at `width` pixels, renders the reference and every combination, tests each.
const Settings kReferenceSettings = {{"importance_sampling", "brdf"},
                                     {"nee", "mis"},
                                     {"mis_heuristic", "power"},
                                     {"russian_roulette", "off"}};

test::LoadedScene load_scaled(const std::string& file, int width) {
    test::LoadedScene base = test::load_test_file(test::cse168_dir() / "scenes" / file);
    test::scale_resolution(base.desc.camera, width);
    return base;
}

void run_scene(
    const std::string& file, int width, int spp, int reference_spp,
    const std::function<std::vector<Combination>(const test::LoadedScene&)>& combinations) {
    const auto start = std::chrono::steady_clock::now();
    const test::LoadedScene base = load_scaled(file, width);
    const std::unique_ptr<Scene> scene = build_scene(base.desc);
    const Film ref_film = test::render_with(*scene, base, reference_spp, 1, kReferenceSettings);
    std::printf("%s at %dx%d: reference (%s, %d spp) %.1f s\n", file.c_str(),
                base.desc.camera.width, base.desc.camera.height,
                describe(kReferenceSettings).c_str(), reference_spp, test::seconds_since(start));

    const std::vector<Combination> combos = combinations(base);
    uint64_t seed = 1000;
    for (const Combination& c : combos) {
        if (asks_for_wavefront(c.settings)) {
            if (!wavefront_available()) continue;  // this build or CPU has none
            test::LoadedScene s = base;
            test::RenderOverrides o;
            o.settings = c.settings;
            test::apply_overrides(s, o);
            EXPECT_EQ(wavefront_fallback_reason(*scene, s.settings), "") << file;
        }
        const auto t0 = std::chrono::steady_clock::now();
        const Film film = test::render_with(*scene, base, spp, seed++, c.settings);
        const Outcome r = compare(film, ref_film, pixel_mask(*scene, base.desc, c.exclude),
                                  double(combos.size()), c.whole_image_only);
        std::printf(
            "  %-62s %4d spp %5.1f s: %s%5.1f %% of blocks pass (%zu / %zu, %zu black, %.0f %% of "
            "pixels excluded), "
            "max |Z| %.2f (z_crit %.2f), mean Z %+.3f, mean Z^2 %.3f; whole image Z %+.2f %+.2f "
            "%+.2f\n",
            describe(c.settings).c_str(), spp, test::seconds_since(t0),
            c.whole_image_only ? "[whole image only; for information:] " : "",
            100 * r.blocks.pass_fraction(), r.blocks.passed, r.blocks.tested, r.blocks.trivial,
            100 * r.excluded_pixels, r.blocks.max_abs_z, r.blocks.z_crit, r.blocks.mean_z,
            r.blocks.mean_z2, r.whole.z[0], r.whole.z[1], r.whole.z[2]);
        EXPECT_TRUE(r.passes()) << file << ", " << describe(c.settings) << ":\n"
                                << r.blocks.summary();
        if (!r.passes()) {
            const std::string name = "consistency_" +
                                     std::string(std::filesystem::path(file).stem()) + "_" +
                                     std::to_string(seed - 1);
            const test::EstimateImage a = test::estimate_from_film(film),
                                      b = test::estimate_from_film(ref_film);
            test::write_comparison(name, a, b, test::z_test(a, b));
        }
    }
    std::printf("%s: %.1f s\n", file.c_str(), test::seconds_since(start));
}

TEST(ConsistencyImage, CornellSimpleEveryStrategy) {
    run_scene("hw3/cornellSimple.test", 24, 2048, 2048,
              [](const test::LoadedScene& s) { return every_combination(s); });
}

// cornellNEE.test is cornellSimple.test plus `nexteventestimation on`, which every combination
// above overrides; here only its own settings (hemisphere + nee on) are rendered.
TEST(ConsistencyImage, CornellNeeOwnSettings) {
    run_scene("hw3/cornellNEE.test", 24, 2048, 2048, [](const test::LoadedScene&) {
        return std::vector<Combination>{{{}, {}}};
    });
}

TEST(ConsistencyImage, CornellRussianRouletteEveryStrategy) {
    run_scene("hw3/cornellRR.test", 24, 2048, 2048,
              [](const test::LoadedScene& s) { return every_combination(s); });
}

TEST(ConsistencyImage, CornellMisEveryStrategy) {
    run_scene("hw4/cornellMIS.test", 16, 8192, 8192, [](const test::LoadedScene& s) {
        std::vector<Combination> v = every_combination(s);
        // Whole image only: importance sampling other than brdf, and NEE alone (nee=on) under
        // every quad_light_sampling rule. NEE alone's block estimates are heavy-tailed: mostly
        // a little low, with a rare large sample that the sample variance misses. Measured at
        // 16 px, 8192 spp, seeds 11-13, against MIS references of 32768 spp: max block |Z|
        // 6.1-7.0 with area samples, 5.1-6.1 with solid-angle ones, mean Z -0.25 to -0.37 for
        // both. With this test's reference and first seeds 1000, 2000, 3000, 4000, the default
        // `auto` (a mix of the two) gave max block |Z| 4.36, 3.69, 4.02, 2.22 against a z_crit
        // of 4.36, mean Z -0.20 to -0.60; the whole image passes for all of them. nee=mis
        // stays block-tested.
        for (Combination& c : v)
            c.whole_image_only = c.settings[0].second != "brdf" || c.settings[1].second == "on";
        return v;
    });
}

TEST(ConsistencyImage, GgxEveryStrategy) {
    run_scene("hw4/ggx.test", 48, 4096, 4096, [](const test::LoadedScene& s) {
        std::vector<Combination> v = every_combination(s);
        for (Combination& c : v) {
            if (c.settings[0].second != "brdf" || c.settings[1].second == "off")
                c.exclude.min_ggx_roughness = 0.1f;
            // Whole image only: NEE alone with cosine or hemisphere bounces, whose block
            // estimates on the remaining glossy spheres are heavy-tailed, as on cornellMIS.
            // Measured (cosine, nee=on, 48 px, 4096 spp, seeds 7000-7009, the mask above,
            // a brdf + MIS reference of 16384 spp): max block |Z| 2.5-5.6 with the specialised
            // kernel, 2 of 10 seeds above z_crit 4.59, and 2.4-4.3 with the wavefront kernel;
            // every worst block low.
            if (c.settings[0].second != "brdf" && c.settings[1].second == "on")
                c.whole_image_only = true;
        }
        return v;
    });
}

TEST(ConsistencyImage, MisSceneEveryConvergentStrategy) {
    run_scene("hw4/mis.test", 48, 2048, 2048, [](const test::LoadedScene& s) {
        std::vector<Combination> v;
        for (Combination& c : every_combination(s)) {
            const std::string& is = c.settings[0].second;
            const std::string& nee = c.settings[1].second;
            if (nee == "off") continue;  // see the file comment
            if (nee == "on" || is != "brdf") c.exclude.min_ggx_roughness = 0.001f;
            v.push_back(c);
        }
        return v;
    });
}

}  // namespace
}  // namespace mist

namespace mist {
namespace {

// Negative controls: the same comparison must reject renders that are wrong by a few percent.
Outcome control(const std::function<void(test::LoadedScene&)>& break_it, const char* what) {
    const test::LoadedScene base = load_scaled("hw3/cornellSimple.test", 24);
    const std::unique_ptr<Scene> scene = build_scene(base.desc);
    const Film ref_film = test::render_with(*scene, base, 2048, 1, kReferenceSettings);
    test::LoadedScene wrong = base;
    break_it(wrong);
    const std::unique_ptr<Scene> wrong_scene = build_scene(wrong.desc);
    test::LoadedScene s = wrong;
    test::RenderOverrides o;
    o.spp = 2048;
    o.seed = 99;
    o.settings = kReferenceSettings;
    test::apply_overrides(s, o);
    const Film film = test::render(*wrong_scene, s.settings);
    const Outcome r = compare(
        film, ref_film, std::vector<uint8_t>(size_t(film.width()) * size_t(film.height()), 1), 1);
    std::printf(
        "control (%s): %.1f %% of blocks pass (%zu / %zu), max |Z| %.2f (z_crit %.2f); whole image "
        "Z %+.2f "
        "%+.2f %+.2f (z_crit %.2f)\n",
        what, 100 * r.blocks.pass_fraction(), r.blocks.passed, r.blocks.tested, r.blocks.max_abs_z,
        r.blocks.z_crit, r.whole.z[0], r.whole.z[1], r.whole.z[2], r.whole.z_crit);
    return r;
}

TEST(ConsistencyImage, NegativeControlLightThreePercentBrightFails) {
    const Outcome r = control(
        [](test::LoadedScene& s) {
            for (QuadLightDesc& q : s.desc.quad_lights) q.radiance = q.radiance * 1.03f;
        },
        "light x1.03");
    EXPECT_FALSE(r.passes());
}

TEST(ConsistencyImage, NegativeControlOneBounceShortFails) {
    // max_depth 4 instead of 5 drops the 5-bounce paths (a few percent of the image).
    const Outcome r =
        control([](test::LoadedScene& s) { s.settings.max_depth = 4; }, "max_depth 4 instead of 5");
    EXPECT_FALSE(r.passes());
}

// A fixed seed gives the same film whatever the number of threads (render.h), bit for bit; a
// different seed gives a different one.
Film render_in_arena(int threads, uint64_t seed, const Settings& settings = {}) {
    const test::LoadedScene base = load_scaled("hw3/cornellRR.test", 40);
    const std::unique_ptr<Scene> scene = build_scene(base.desc);
    Film film;
    tbb::task_arena arena(threads);
    // 40 spp run as progressive passes of 1, 1, 2, 4, 8, 16, 8 samples.
    arena.execute([&] { film = test::render_with(*scene, base, 40, seed, settings); });
    return film;
}

size_t differing_pixels(const Film& a, const Film& b) {
    size_t n = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const PixelStats &p = a.pixel(x, y), &q = b.pixel(x, y);
            n += p.count != q.count || std::memcmp(&p.mean, &q.mean, sizeof p.mean) != 0 ||
                 std::memcmp(&p.m2, &q.m2, sizeof p.m2) != 0;
        }
    return n;
}

TEST(ConsistencyImage, SameSeedIsBitIdenticalOnOneAndTwoThreads) {
    const Film one = render_in_arena(1, 7), two = render_in_arena(2, 7);
    ASSERT_EQ(one.width(), two.width());
    EXPECT_EQ(differing_pixels(one, two), 0u);
    const Film other = render_in_arena(2, 8);
    const size_t d = differing_pixels(one, other);
    std::printf("seed 7 vs seed 8: %zu of %d pixels differ\n", d, one.width() * one.height());
    // Every pixel that is not black in both sees noise: nearly all must differ.
    EXPECT_GT(d, size_t(0.9 * one.width() * one.height()));
}

TEST(ConsistencyImage, WavefrontSameSeedIsBitIdenticalOnOneAndTwoThreads) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    const Settings wavefront = {{"kernel", "wavefront"}};
    const Film one = render_in_arena(1, 7, wavefront), two = render_in_arena(2, 7, wavefront);
    EXPECT_EQ(differing_pixels(one, two), 0u);
    const Film other = render_in_arena(2, 8, wavefront);
    EXPECT_GT(differing_pixels(one, other), size_t(0.9 * one.width() * one.height()));
    // Its own random numbers: not the specialised kernel's image.
    EXPECT_GT(differing_pixels(one, render_in_arena(2, 7, {{"kernel", "specialized"}})),
              size_t(0.9 * one.width() * one.height()));
}

}  // namespace
}  // namespace mist
