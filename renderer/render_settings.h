#pragma once
// Sampling settings of one render. Plain data; formats/settings.cpp parses them from key=value
// strings and JSON and documents every default. The defaults below are mist's own; the course
// .test reader sets the course's defaults explicitly (see formats/cse168_format.h).
#include <cstdint>

#include "renderer/lights/quad_light.h"

namespace mist {

enum class IntegratorKind : uint8_t { Raytracer, AnalyticDirect, Direct, PathTracer };
enum class NeeMode : uint8_t { Off, On, Mis };
/// How the bounce direction is drawn: uniform hemisphere, cosine-weighted, or the BSDF's own.
enum class DirectionSampling : uint8_t { Hemisphere, Cosine, Brdf };
enum class MisHeuristic : uint8_t { Balance, Power };
/// The sample generator: Centered = independent (PCG32) with sample 0 through the pixel centre
/// (the course convention its 1-spp references need); Independent = every dimension uniform and
/// independent; Sobol = padded Owen-scrambled Sobol' (renderer/sampling/sampler.h).
enum class SamplerKind : uint8_t { Centered, Independent, Sobol };
/// How NEE with one light sample picks the light.
enum class LightSelection : uint8_t { Uniform, Power };

/// Which path-tracer kernel runs: the wavefront kernel (renderer/wavefront/: 8 paths at a time
/// per thread in AVX2, their rays as packets, with its own random numbers), or one compiled for
/// the scene's features and the settings (renderer/render.cpp), or the general one that decides
/// everything per vertex at run time (the same image as the specialised one; `general` exists
/// to measure the difference). The wavefront's image agrees with theirs within noise only.
/// `Auto` (the default) and `Wavefront` both run the wavefront kernel where it can run
/// (wavefront_fallback_reason()) and the specialised one elsewhere; only `Wavefront` makes
/// `mist render` say why on stderr.
enum class KernelChoice : uint8_t { Auto, Specialized, General, Wavefront };

/// Hard cap on path length when max_depth = -1 and Russian roulette is off.
inline constexpr int kMaxPathBounces = 1024;

struct RenderSettings {
    IntegratorKind integrator = IntegratorKind::PathTracer;
    int spp = 16;
    int max_depth = 5;  ///< bounces: 0 = emission only, 1 = direct light, -1 = unbounded (RR)
    NeeMode nee = NeeMode::Mis;
    DirectionSampling importance_sampling = DirectionSampling::Brdf;
    bool russian_roulette = true;
    /// Bounces that Russian roulette never ends: 0 = it may end a path from the first bounce
    /// (the course's rule), pbrt-v4 waits 1, Mitsuba 3 (`rr_depth`) 5.
    int rr_depth = 0;
    int light_samples = 1;
    bool light_stratify = false;
    MisHeuristic mis_heuristic = MisHeuristic::Power;
    float mis_power = 2.0f;
    LightSelection light_selection = LightSelection::Uniform;
    QuadLightSampling quad_light_sampling = QuadLightSampling::Auto;
    float gamma = 2.2f;
    uint64_t seed = 0;
    SamplerKind sampler = SamplerKind::Independent;
    bool technique_aovs = false;  ///< also write MIS-weighted nee.* / bsdf.* EXR channels
    /// > 0: adaptive sampling (renderer/adaptive.h): a pixel stops taking samples once its
    /// estimated relative error sqrt(relMSE) is at most this; 0 = every pixel gets every sample.
    float target_error = 0;
    KernelChoice kernel = KernelChoice::Auto;
};

}  // namespace mist
