// sampler = sobol renders the same image as sampler = independent (unbiased), with less
// variance, and a fixed seed gives the same film on any number of threads: for the specialised
// kernel (mist's Sampler) and the wavefront kernel (its own Sobol' numbers).
//
// The samples of one pixel are not independent under Sobol' (that is the point), so a film's
// sample variance / n is not the variance of its pixel means. The Sobol' side is therefore
// estimated from kRealisations renders with different seeds (independent Owen scrambles):
// their mean per pixel, with the variance of that mean from the spread between renders. The
// independent side is one render of as many samples, with its film variance. Then, as in the
// consistency tests, a two-sided Z-test per 4 x 4 block and of the whole image, alpha = 0.01
// Šidák-corrected over blocks, channels and the comparisons of the test. A block's variance
// sums 16 pixel variances of 255 degrees of freedom each, so its Z is normal to well within
// the test's resolution. Renders of 13 spp check a count that is not a power of two (the
// progressive passes 1, 1, 2, 4, 5 stop in the middle of a net). A negative control shows the
// comparison rejects an image 3 % too bright.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cstdio>
#include <cstring>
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
constexpr int kRealisations = 256;
constexpr int kReferenceSpp = 4096;

test::LoadedScene load_scaled(const std::string& file, int width) {
    test::LoadedScene base = test::load_test_file(test::cse168_dir() / "scenes" / file);
    test::scale_resolution(base.desc.camera, width);
    return base;
}

Film render_with(const Scene& scene, const test::LoadedScene& base, int spp, uint64_t seed,
                 Settings settings, const char* sampler) {
    settings.push_back({"sampler", sampler});
    return test::render_with(scene, base, spp, seed, settings);
}

std::vector<double> means(const Film& film) {
    std::vector<double> v;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x)
            for (int c = 0; c < 3; ++c) v.push_back(double(film.pixel(x, y).mean[c]));
    return v;
}

/// Mean over realisations and the variance of that mean, per pixel.
test::RealisationStats sobol_realisations(const Scene& scene, const test::LoadedScene& base,
                                          int spp, const Settings& settings) {
    test::RealisationStats stats(scene.camera.width, scene.camera.height);
    for (int r = 0; r < kRealisations; ++r)
        stats.add(means(render_with(scene, base, spp, 5000 + uint64_t(r), settings, "sobol")));
    return stats;
}

struct Outcome {
    test::ZTestResult blocks, whole;
    bool passes() const { return blocks.passed == blocks.tested && whole.passed == whole.tested; }
};

/// Drops blocks below 1e-5 in every channel of both images (invisible: 1.4 LSB at gamma 2.2),
/// as the consistency tests do: on ggx.test's black sphere Russian roulette turns throughput
/// 1e-9 into a sample of weight 1e9 with probability 1e-9, which no affordable spp resolves.
void drop_black(test::EstimateImage& a, test::EstimateImage& b) {
    for (size_t i = 0; i < a.count.size(); ++i) {
        bool black = true;
        for (size_t c = 0; c < 3; ++c)
            black = black && a.mean[i * 3 + c] < 1e-5 && b.mean[i * 3 + c] < 1e-5;
        if (black) a.count[i] = b.count[i] = 0;
    }
}

Outcome compare(const test::EstimateImage& img, const test::EstimateImage& ref, double family) {
    test::ZTestOptions o;
    o.family_size = family;
    o.worst_count = 3;
    Outcome out;
    test::EstimateImage a = test::block_average(img, kBlock), b = test::block_average(ref, kBlock);
    drop_black(a, b);
    out.blocks = test::z_test(a, b, o);
    const int all = std::max(img.width, img.height);
    out.whole = test::z_test(test::block_average(img, all), test::block_average(ref, all), o);
    return out;
}

/// Mean over pixels and channels of a variance, for the printed variance ratio.
double mean_of(const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return s / double(v.size());
}

struct Case {
    Settings settings;
    int spp;  ///< per Sobol' realisation
    /// Whether Sobol' must lower the mean pixel variance (below). Not on ggx.test, where
    /// fireflies decide the mean and both samplers measure about the same (0.90-0.93).
    bool variance_drops = true;
};

/// Renders every case with `kernel` (specialized or wavefront), both samplers.
void run(const std::string& file, int width, std::vector<Case> cases, const char* kernel) {
    const test::LoadedScene base = load_scaled(file, width);
    const std::unique_ptr<Scene> scene = build_scene(base.desc);
    for (Case& c : cases) c.settings.push_back({"kernel", kernel});
    for (const Case& c : cases) {
        if (std::string(kernel) == "wavefront") {  // it must not fall back
            test::LoadedScene s = base;
            test::RenderOverrides o;
            o.settings = c.settings;
            o.settings.push_back({"sampler", "sobol"});
            test::apply_overrides(s, o);
            ASSERT_EQ(wavefront_fallback_reason(*scene, s.settings), "");
        }
        const auto t0 = std::chrono::steady_clock::now();
        const Film ref_film =
            render_with(*scene, base, kReferenceSpp, 1, c.settings, "independent");
        const test::EstimateImage ref = test::estimate_from_film(ref_film);
        const test::RealisationStats stats = sobol_realisations(*scene, base, c.spp, c.settings);
        const test::EstimateImage img = stats.estimate();
        const Outcome r = compare(img, ref, double(cases.size()));
        // Per-pixel variance of one Sobol' render against an independent render of as many
        // samples (the reference's variance scaled to c.spp). Where c.variance_drops, under 0.9
        // (measured on cornellSimple: 0.13-0.22 with MIS, 0.63 with BSDF sampling alone, both
        // kernels); each side is a mean over 1728 pixel-channel variances, and an independent
        // sampler under the name sobol would measure about 1.
        const double ratio = mean_of(stats.single_draw().var) /
                             (mean_of(ref.var) * double(kReferenceSpp) / double(c.spp));
        if (c.variance_drops) {
            EXPECT_LT(ratio, 0.9) << "sobol does not lower the variance";
        }
        std::string what;
        for (const auto& [k, v] : c.settings) what += k + "=" + v + " ";
        std::printf(
            "%s%d spp x %d realisations vs independent %d spp, %.1f s: blocks %zu / %zu pass, max "
            "|Z| %.2f (z_crit %.2f), mean Z %+.3f, mean Z^2 %.3f; whole image Z %+.2f %+.2f "
            "%+.2f; variance sobol / independent %.3f\n",
            what.c_str(), c.spp, kRealisations, kReferenceSpp, test::seconds_since(t0),
            r.blocks.passed, r.blocks.tested, r.blocks.max_abs_z, r.blocks.z_crit, r.blocks.mean_z,
            r.blocks.mean_z2, r.whole.z[0], r.whole.z[1], r.whole.z[2], ratio);
        EXPECT_TRUE(r.passes()) << what << c.spp << " spp:\n"
                                << r.blocks.summary() << "\nwhole image:\n"
                                << r.whole.summary();
        if (!r.passes())
            test::write_comparison("sobol_" + std::to_string(c.spp), img, ref, r.blocks);

        // Negative control (first case only): the same Sobol' estimate against a reference 3 %
        // brighter, what a light of 1.03 times the radiance renders (the image is linear in it).
        if (&c == &cases.front()) {
            test::EstimateImage bright = ref;
            for (double& m : bright.mean) m *= 1.03;
            for (double& v : bright.var) v *= 1.03 * 1.03;
            const Outcome control = compare(img, bright, 1);
            std::printf(
                "control (reference x 1.03): whole image Z %+.2f %+.2f %+.2f (z_crit %.2f)\n",
                control.whole.z[0], control.whole.z[1], control.whole.z[2], control.whole.z_crit);
            EXPECT_FALSE(control.passes());
        }
    }
}

const Settings kMis = {{"importance_sampling", "brdf"}, {"nee", "mis"}};
const Settings kBsdfOnly = {{"importance_sampling", "brdf"}, {"nee", "off"}};

TEST(SobolImage, CornellSimpleMatchesIndependent) {
    run("hw3/cornellSimple.test", 24, {{kMis, 16}, {kMis, 13}, {kBsdfOnly, 16}}, "specialized");
}

TEST(SobolImage, GgxMatchesIndependent) {
    // GGX spheres down to alpha = 0.01 under small lights: BRDF sampling and MIS in every
    // Sobol' pair of a path.
    run("hw4/ggx.test", 48, {{kMis, 16, false}}, "specialized");
}

// The wavefront kernel's own Sobol' numbers (wavefront_sobol_test.cpp), the same cases.
TEST(SobolImage, WavefrontCornellSimpleMatchesIndependent) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    run("hw3/cornellSimple.test", 24, {{kMis, 16}, {kMis, 13}, {kBsdfOnly, 16}}, "wavefront");
}

TEST(SobolImage, WavefrontGgxMatchesIndependent) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    run("hw4/ggx.test", 48, {{kMis, 16, false}}, "wavefront");
}

// A fixed seed gives the same film whatever the number of threads (render.h), bit for bit; a
// different seed gives a different one.
Film render_in_arena(int threads, uint64_t seed, const char* kernel) {
    const test::LoadedScene base = load_scaled("hw3/cornellRR.test", 40);
    const std::unique_ptr<Scene> scene = build_scene(base.desc);
    Film film;
    tbb::task_arena arena(threads);
    // 40 spp run as progressive passes of 1, 1, 2, 4, 8, 16, 8 samples.
    arena.execute([&] {
        film = render_with(*scene, base, 40, seed, {{"kernel", kernel}}, "sobol");
    });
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

/// Same seed, same film on 1 and 2 threads; another seed, another film.
void expect_same_seed_same_film(const char* kernel) {
    const Film one = render_in_arena(1, 7, kernel), two = render_in_arena(2, 7, kernel);
    ASSERT_EQ(one.width(), two.width());
    EXPECT_EQ(differing_pixels(one, two), 0u);
    const Film other = render_in_arena(2, 8, kernel);
    const size_t d = differing_pixels(one, other);
    std::printf("%s, seed 7 vs seed 8: %zu of %d pixels differ\n", kernel, d,
                one.width() * one.height());
    EXPECT_GT(d, size_t(0.9 * one.width() * one.height()));
}

TEST(SobolImage, SameSeedIsBitIdenticalOnOneAndTwoThreads) {
    expect_same_seed_same_film("specialized");
}

TEST(SobolImage, WavefrontSameSeedIsBitIdenticalOnOneAndTwoThreads) {
    if (!wavefront_available()) GTEST_SKIP() << "this build or CPU has no wavefront kernel";
    expect_same_seed_same_film("wavefront");
}

}  // namespace
}  // namespace mist
