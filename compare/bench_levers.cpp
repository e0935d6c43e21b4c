#include "compare/bench_levers.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "compare/comparison.h"
#include "formats/diagnostics.h"
#include "formats/settings.h"
#include "renderer/progressive.h"
#include "renderer/wavefront/wavefront_render.h"

namespace mist {
namespace {

struct Run {
    Film film;
    RenderResult result;
};

Run render(const Scene& scene, const RenderSettings& settings, const RenderBudget& budget) {
    Run run{Film(scene.camera.width, scene.camera.height, false), {}};
    run.result = render_progressive(scene, settings, run.film, budget);
    return run;
}

double relmse(const Film& film, const Film& reference) {
    return error_metrics(film, &reference).relmse;
}

/// The median over pixels of sqrt(var / (mean^2 + eps)) (channels averaged as in adaptive.h)
/// at the uniform render's spp: a target that the easier half of the image reaches early and
/// stops at, leaving its time to the other half.
float median_relative_error(const Film& film) {
    std::vector<float> e;
    e.reserve(size_t(film.width()) * size_t(film.height()));
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            const PixelStats& p = film.pixel(x, y);
            const Rgb v = p.variance_of_mean();
            double rel = 0;
            for (int c = 0; c < 3; ++c)
                rel += double(v[c]) / (double(p.mean[c]) * p.mean[c] + kRelMseEps);
            e.push_back(float(std::sqrt(rel / 3)));
        }
    std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
    return e[e.size() / 2];
}

}  // namespace

BenchLevers measure_levers(const Scene& scene, const RenderSettings& mis, const Film& reference,
                           uint32_t spp) {
    BenchLevers out;
    out.spp = spp;
    out.threads = tbb::this_task_arena::max_concurrency();
    const RenderBudget budget{spp, 0};

    RenderSettings special = mis, general = mis;
    special.kernel = KernelChoice::Specialized;
    general.kernel = KernelChoice::General;
    const Run g = render(scene, general, budget);
    const Run s = render(scene, special, budget);
    out.general_seconds = g.result.seconds;
    out.specialized_seconds = s.result.seconds;
    out.specialized_speedup = out.general_seconds / std::max(out.specialized_seconds, 1e-9);
    out.independent_relmse = relmse(s.film, reference);

    tbb::task_arena one(1);
    one.execute([&] { out.one_thread_seconds = render(scene, special, budget).result.seconds; });
    out.thread_scaling = out.one_thread_seconds / std::max(out.specialized_seconds, 1e-9);

    RenderSettings sobol = special;
    try {
        apply_settings(sobol, {{"sampler", "sobol", "bench"}});
        out.sobol_relmse = relmse(render(scene, sobol, budget).film, reference);
        out.sobol_gain = out.independent_relmse / std::max(*out.sobol_relmse, 1e-300);
    } catch (const InputError&) {
        // This build has no low-discrepancy sampler: the lever is reported as absent.
    }

    RenderSettings adaptive = special;
    out.adaptive_target = median_relative_error(s.film);
    adaptive.target_error = out.adaptive_target;
    const Run a = render(scene, adaptive, RenderBudget{0, std::max(s.result.seconds, 1e-3)});
    out.adaptive_relmse = relmse(a.film, reference);
    out.adaptive_gain = out.independent_relmse / std::max(out.adaptive_relmse, 1e-300);
    out.adaptive_mean_spp =
        double(a.result.stats.samples) / (double(a.film.width()) * double(a.film.height()));

    RenderSettings late_rr = special;
    late_rr.rr_depth = out.rr_depth = kRrDepthLever;
    const Run r = render(scene, late_rr, budget);
    out.rr_seconds = r.result.seconds;
    out.rr_relmse = relmse(r.film, reference);
    out.rr_gain = (out.independent_relmse * out.specialized_seconds) /
                  std::max(out.rr_relmse * out.rr_seconds, 1e-300);

    // Against the `mis` preset's own rule: 1.0x when that rule is already `area`.
    RenderSettings area_light = special;
    area_light.quad_light_sampling = QuadLightSampling::Area;
    const Run q = render(scene, area_light, budget);
    out.area_light_seconds = q.result.seconds;
    out.area_light_relmse = relmse(q.film, reference);
    out.light_gain = (out.area_light_relmse * out.area_light_seconds) /
                     std::max(out.independent_relmse * out.specialized_seconds, 1e-300);

    RenderSettings wavefront = special;
    wavefront.kernel = KernelChoice::Wavefront;
    out.wavefront_fallback = wavefront_fallback_reason(scene, wavefront);
    if (out.wavefront_fallback.empty()) {
        const Run w = render(scene, wavefront, budget);
        out.wavefront_seconds = w.result.seconds;
        out.wavefront_relmse = relmse(w.film, reference);
        out.wavefront_speedup = out.specialized_seconds / std::max(w.result.seconds, 1e-9);
        one.execute([&] {
            out.wavefront_one_thread_seconds = render(scene, wavefront, budget).result.seconds;
        });
        out.wavefront_thread_scaling =
            *out.wavefront_one_thread_seconds / std::max(w.result.seconds, 1e-9);
        RenderSettings wavefront_sobol = wavefront;
        wavefront_sobol.sampler = SamplerKind::Sobol;
        if (wavefront_fallback_reason(scene, wavefront_sobol).empty()) {
            const Run ws = render(scene, wavefront_sobol, budget);
            out.wavefront_sobol_seconds = ws.result.seconds;
            out.wavefront_sobol_relmse = relmse(ws.film, reference);
            out.wavefront_sobol_gain =
                (*out.wavefront_relmse * *out.wavefront_seconds) /
                std::max(*out.wavefront_sobol_relmse * ws.result.seconds, 1e-300);
        }
    }
    return out;
}

}  // namespace mist
