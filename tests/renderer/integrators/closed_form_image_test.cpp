// Closed-form scenes (pbrt-v4 cpu/integrators_test.cpp), with tolerances from the film's own
// standard error where pbrt uses a fixed +-0.025:
//  - emissive furnace: the camera inside a closed sphere of albedo a (Lambert, kd = a) that
//    emits Le everywhere. Every point sees the same radiance L = Le + a L, so with unbounded
//    paths L = Le / (1 - a), and with at most d bounces L = Le (1 - a^(d+1)) / (1 - a).
//    mist's NEE samples quad lights only, so here emission is found by BSDF rays under every
//    nee mode (the scene has no lights: nee on / mis must not lose or double it).
//  - point light at the centre of a diffuse sphere of radius r, attenuation 0 0 1: irradiance
//    I / r^2 at normal incidence everywhere, so direct lighting is exactly kd I / (pi r^2) in
//    every pixel, and with global illumination L = kd I / (pi r^2 (1 - kd)).
// Each render is tested per pixel (Z = (mean - expected) / standard error, Šidák over pixels
// and the whole family of strategies, >= 99.75 % of pixels pass) and as a whole image (the mean
// over all pixels, whose variance is the sum of the pixel variances / n^2).
// Measured (16 x 16 pixels): all 18 furnace renders and all 9 global-illumination renders pass
// every pixel, whole-image |Z| <= 2.4 (standard error 0.14 % of the answer at 1024 spp); the
// fixed-depth cosine / BRDF furnaces and all direct-lighting renders equal the answer to float
// rounding; the 1 % albedo control gives whole-image Z = +5.5.
#include <gtest/gtest.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "tests/support/image_compare.h"
#include "tests/support/render_helpers.h"

namespace mist {
namespace {

constexpr int kSize = 16;  // pixels per side: every pixel sees the same radiance
constexpr double kRequiredPassFraction = 0.9975;

SceneDesc sphere_scene(float albedo, Rgb emission) {
    SceneDesc d;
    d.camera.eye = {0.1f, -0.05f, 0.2f};  // off centre: nothing depends on where the camera is
    d.camera.look_at = {1, 0.3f, -0.4f};
    d.camera.up = {0, 1, 0};
    d.camera.fovy_degrees = 90;
    d.camera.width = d.camera.height = kSize;
    MaterialDesc m;
    m.diffuse = {albedo, albedo, albedo};
    m.emission = emission;
    d.materials.push_back(m);
    SphereDesc s;
    s.center = {0, 0, 0};
    s.radius = 1;
    d.spheres.push_back(s);
    return d;
}

std::string strategy_name(DirectionSampling s, NeeMode n) {
    const char* sn = s == DirectionSampling::Hemisphere ? "hemisphere"
                     : s == DirectionSampling::Cosine   ? "cosine"
                                                        : "brdf";
    const char* nn = n == NeeMode::Off ? "off" : n == NeeMode::On ? "on" : "mis";
    return std::string("importance_sampling=") + sn + " nee=" + nn;
}

struct Check {
    test::ZTestResult pixels, whole;
    bool passes() const {
        return pixels.pass_fraction() >= kRequiredPassFraction && whole.passed == whole.tested;
    }
};

/// Renders `desc` and Z-tests every pixel and the image mean against the constant `expected`.
Check check_constant(const SceneDesc& desc, const RenderSettings& settings, double expected,
                     double family, const std::string& label) {
    const auto start = std::chrono::steady_clock::now();
    const Film film = test::render(desc, settings);
    const test::EstimateImage img = test::estimate_from_film(film);
    const test::EstimateImage ref = test::estimate_from_values(
        img.width, img.height, std::vector<double>(img.mean.size(), expected), 0.0);
    test::ZTestOptions o;
    o.family_size = family;
    // Float32 rounding: hit points lie on the unit sphere only to ~1e-7 relative, so even a
    // noise-free estimate (a delta light, or cosine sampling of a Lambertian with a fixed
    // depth) scatters by ~1e-7 relative, and not symmetrically. A floor of (1e-5 expected)^2
    // absorbs that; it is 300x below the Monte Carlo standard errors tested here.
    o.variance_floor = (1e-5 * expected) * (1e-5 * expected);
    o.worst_count = 3;
    Check c;
    c.pixels = test::z_test(img, ref, o);
    c.whole = test::z_test(test::block_average(img, kSize), test::block_average(ref, kSize), o);
    const test::EstimateImage whole = test::block_average(img, kSize);
    std::printf(
        "%-45s spp %4d: image mean %.6f (expected %.6f, standard error %.2e), pixels: %zu / %zu "
        "pass, "
        "max |Z| %.2f (z_crit %.2f), whole-image |Z| %.2f, %.2f s\n",
        label.c_str(), settings.spp, whole.m(0, 0, 0), expected, std::sqrt(whole.v(0, 0, 0)),
        c.pixels.passed + c.pixels.trivial, c.pixels.tested + c.pixels.trivial, c.pixels.max_abs_z,
        c.pixels.z_crit, c.whole.max_abs_z, test::seconds_since(start));
    if (!c.passes()) {
        std::printf("  %s\n", c.pixels.summary().c_str());
        std::string name = "closed_form_" + label;
        for (char& ch : name)
            if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
        std::printf("  images written to %s\n",
                    test::write_comparison(name, img, ref, c.pixels).c_str());
    }
    return c;
}

RenderSettings path_settings(DirectionSampling s, NeeMode n, int max_depth, bool rr, int spp,
                             uint64_t seed) {
    RenderSettings r;
    r.integrator = IntegratorKind::PathTracer;
    r.importance_sampling = s;
    r.nee = n;
    r.max_depth = max_depth;
    r.russian_roulette = rr;
    r.spp = spp;
    r.seed = seed;
    r.sampler = SamplerKind::Independent;
    return r;
}

constexpr DirectionSampling kSamplings[] = {DirectionSampling::Hemisphere,
                                            DirectionSampling::Cosine, DirectionSampling::Brdf};
constexpr NeeMode kNees[] = {NeeMode::Off, NeeMode::On, NeeMode::Mis};

// 9 strategies x 2 depth settings in one family.
TEST(ClosedFormImage, EmissiveFurnaceEveryStrategy) {
    const float a = 0.5f, le = 0.5f;
    const SceneDesc desc = sphere_scene(a, {le, le, le});
    uint64_t seed = 100;
    for (DirectionSampling s : kSamplings)
        for (NeeMode n : kNees) {
            // Unbounded paths, Russian roulette: Le / (1 - a) = 1.
            EXPECT_TRUE(check_constant(desc, path_settings(s, n, -1, true, 1024, seed++),
                                       le / (1 - a), 18, strategy_name(s, n) + " max_depth=-1 rr")
                            .passes());
            // Five bounces, no roulette: Le (1 - a^6) / (1 - a) = 63/64 (cosine and BRDF sampling
            // of a Lambertian are then zero-variance estimators: exact equality).
            EXPECT_TRUE(check_constant(desc, path_settings(s, n, 5, false, 64, seed++),
                                       le * (1 - std::pow(a, 6.0)) / (1 - a), 18,
                                       strategy_name(s, n) + " max_depth=5")
                            .passes());
        }
}

TEST(ClosedFormImage, EmissiveFurnaceNegativeControlAlbedoOnePercentHighFails) {
    // kd = 0.505 renders Le / 0.495 = 1.0101; tested against the kd = 0.5 answer it must fail.
    // At 1024 spp the image mean's standard error is 1.4e-3, so a 1 % bias is ~7 standard
    // errors: the furnace tests resolve biases of about 0.5 %.
    const SceneDesc desc = sphere_scene(0.505f, {0.5f, 0.5f, 0.5f});
    const Check c = check_constant(
        desc, path_settings(DirectionSampling::Brdf, NeeMode::Mis, -1, true, 1024, 7), 1.0, 1,
        "control: kd 0.505 tested against kd 0.5");
    EXPECT_FALSE(c.passes());
    EXPECT_GT(c.whole.max_abs_z, c.whole.z_crit);
}

SceneDesc point_light_scene(float kd, float intensity) {
    SceneDesc d = sphere_scene(kd, {0, 0, 0});
    PointLightDesc p;
    p.position = {0, 0, 0};
    p.intensity = {intensity, intensity, intensity};
    p.attenuation = {0, 0, 1};
    d.point_lights.push_back(p);
    return d;
}

TEST(ClosedFormImage, PointLightInSphereDirectLightingIsExact) {
    // kd I / (pi r^2) with kd = 0.5, I = 2 pi, r = 1: exactly 1 in every pixel (a delta light:
    // no randomness at all, so the film variance is 0 and the test demands equality to 1e-6).
    const float kd = 0.5f, intensity = float(2 * std::numbers::pi);
    const SceneDesc desc = point_light_scene(kd, intensity);
    const double expected = double(kd) * intensity / std::numbers::pi;
    for (DirectionSampling s : kSamplings)
        for (NeeMode n : kNees)
            EXPECT_TRUE(check_constant(desc, path_settings(s, n, 1, false, 4, 1), expected, 1,
                                       strategy_name(s, n) + " max_depth=1")
                            .passes());
    RenderSettings direct;
    direct.integrator = IntegratorKind::Direct;
    direct.spp = 4;
    EXPECT_TRUE(check_constant(desc, direct, expected, 1, "integrator=direct").passes());
}

TEST(ClosedFormImage, PointLightInSphereGlobalIlluminationEveryStrategy) {
    // L = kd I / (pi r^2 (1 - kd)) = 2.
    const float kd = 0.5f, intensity = float(2 * std::numbers::pi);
    const SceneDesc desc = point_light_scene(kd, intensity);
    const double expected = double(kd) * intensity / (std::numbers::pi * (1 - kd));
    uint64_t seed = 300;
    for (DirectionSampling s : kSamplings)
        for (NeeMode n : kNees)
            EXPECT_TRUE(check_constant(desc, path_settings(s, n, -1, true, 1024, seed++), expected,
                                       9, strategy_name(s, n) + " max_depth=-1 rr")
                            .passes());
}

}  // namespace
}  // namespace mist
