#pragma once
// The performance levers, measured by `mist bench` on each scene with the `mis`
// preset at the bench's spp, each as a ratio of two renders made in the same run (the machine
// is noisy; ratios from one run are what can be compared):
//   specialized_speedup = seconds of the general kernel / the specialised one (same image)
//   thread_scaling      = seconds on 1 thread / on the bench's threads
//   sobol_gain          = relMSE of the independent sampler / of sobol at equal spp (absent
//                         while the build has no sobol sampler)
//   adaptive_gain       = relMSE of uniform sampling / of adaptive sampling at equal time (the
//                         uniform render's seconds), adaptive_target = the uniform render's
//                         median per-pixel relative error
//   rr_gain             = efficiency (1 / (relMSE x seconds)) with Russian roulette from bounce
//                         kRrDepthLever (rr_depth) over from the first bounce (the default), at
//                         equal spp
//   light_gain          = efficiency with quad_light_sampling `auto` (solid angle near a quad
//                         light, the default) over `area` everywhere, at equal spp
//   wavefront_speedup   = seconds of the specialised kernel / the wavefront kernel (an image
//                         that agrees within noise), at equal spp; absent where the wavefront
//                         kernel falls back (wavefront_fallback, the reason)
//   wavefront_thread_scaling = seconds of the wavefront kernel on 1 thread / on the bench's
//                         threads (thread_scaling is the specialised kernel's); absent with it
//   wavefront_sobol_gain = efficiency of the wavefront kernel with sobol over with independent
//                         samples, at equal spp (sobol_gain is the specialised kernel's relMSE
//                         ratio); absent with it
#include <cstdint>
#include <optional>
#include <string>

#include "renderer/film/film.h"
#include "renderer/render_settings.h"
#include "renderer/scene/scene.h"

namespace mist {

struct BenchLevers {
    uint32_t spp = 0;
    int threads = 0;
    double general_seconds = 0, specialized_seconds = 0, specialized_speedup = 0;
    double one_thread_seconds = 0, thread_scaling = 0;
    double independent_relmse = 0;
    std::optional<double> sobol_relmse, sobol_gain;
    float adaptive_target = 0;
    double adaptive_relmse = 0, adaptive_gain = 0, adaptive_mean_spp = 0;
    int rr_depth = 0;
    double rr_seconds = 0, rr_relmse = 0, rr_gain = 0;
    double area_light_seconds = 0, area_light_relmse = 0, light_gain = 0;
    std::optional<double> wavefront_seconds, wavefront_relmse, wavefront_speedup;
    std::optional<double> wavefront_one_thread_seconds, wavefront_thread_scaling;
    std::optional<double> wavefront_sobol_seconds, wavefront_sobol_relmse, wavefront_sobol_gain;
    std::string wavefront_fallback;
};

/// The rr_depth the rr_gain lever compares with the default (pbrt-v4 waits 1 bounce, Mitsuba 3
/// 5; 3 is between).
inline constexpr int kRrDepthLever = 3;

/// Renders `scene` with `mis` (the settings of the `mis` preset) in the calling arena and
/// measures every lever against `reference`.
BenchLevers measure_levers(const Scene& scene, const RenderSettings& mis, const Film& reference,
                           uint32_t spp);

}  // namespace mist
