#pragma once
// The wavefront path tracer (settings kernel=wavefront): render_pass's contract with the 8-wide
// kernel of wavefront_kernel.cpp, 8 paths in flight per thread, their rays traced as packets.
// It renders what mist's path tracer renders, within noise: the same estimator, its own
// random numbers (a counter hash per pixel, sample and dimension, or its own seeding of
// Sobol' under sampler=sobol), so a fixed seed still gives
// the same image whatever the thread count, but not the image of the other kernels.
#include <cstdint>
#include <string>

#include "renderer/render.h"

namespace mist {

/// Whether this build has the wavefront kernel (x86-64, compiled for AVX2 and FMA) and this
/// CPU runs it.
bool wavefront_available();

/// Why a pass asked to run the wavefront kernel runs the specialised one instead (the build or
/// the CPU lacks it, or the scene or settings need what it does not do), or empty.
std::string wavefront_fallback_reason(const Scene& scene, const RenderSettings& settings);

struct WavefrontOptions {
    /// Trace each lane's ray alone (rtcIntersect1 / rtcOccluded1) instead of as 8-ray packets;
    /// the shading stays 8-wide (bench/wavefront's probe separates the two this way).
    bool single_rays = false;
};

/// One pass as render_pass() makes it, with the wavefront kernel; `logs`, when given, records
/// the rays of the tiles it picks as record_pass_rays() does. Call only where
/// wavefront_fallback_reason() is empty.
PassStats render_pass_wavefront(const Scene& scene, const RenderSettings& settings, Film& film,
                                uint32_t first_sample, uint32_t sample_count,
                                RenderControl* control, const uint8_t* active,
                                PassRayLogs* logs = nullptr, const WavefrontOptions& options = {});

/// The wavefront kernel's random numbers for `settings` (its seed and sampler): see
/// mist_wavefront::sample_numbers. False, and nothing written, where this build or CPU has no
/// wavefront kernel. For tests.
bool wavefront_sample_numbers(const Scene& scene, const RenderSettings& settings, uint32_t pixel,
                              const uint32_t sample[8], uint32_t dim, bool pair, float x[8],
                              float y[8]);

/// The solid angle by which the wavefront kernel samples quad light `light[l]` of `scene` from
/// p[l] under `settings` (0: by area), and u[l] warped to the sample's fractions of the edges
/// there: see mist_wavefront::quad_solid_angle_lanes. False where this build or CPU has no
/// wavefront kernel. For tests.
bool wavefront_quad_solid_angle(const Scene& scene, const RenderSettings& settings,
                                const int32_t light[8], const Vec3f p[8], Vec2f u[8],
                                float solid_angle[8]);

}  // namespace mist
