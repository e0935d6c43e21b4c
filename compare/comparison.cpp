// Strategy presets and the comparison run: one Embree build, the reference, then each strategy
// under the same budget and seed, with a convergence checkpoint at every power-of-two spp, and
// (with a checkpoint folder) stage checkpoints that let an interrupted comparison resume.
#include "compare/comparison.h"

#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>

#include "compare/comparison_checkpoint.h"
#include "compare/comparison_reference.h"
#include "formats/diagnostics.h"
#include "renderer/scene/scene.h"

namespace mist {
namespace {

std::vector<SettingAssignment> preset(std::initializer_list<std::pair<const char*, const char*>> kv,
                                      const std::string& name) {
    std::vector<SettingAssignment> out;
    for (const auto& [k, v] : kv) out.push_back({k, v, "strategy " + name});
    return out;
}

const std::vector<Strategy>& presets() {
    static const std::vector<Strategy> list = [] {
        std::vector<Strategy> s;
        // Every preset is a path tracer: the strategies are its sampling techniques (a .test
        // file without an integrator line would otherwise compare the course's raytracer).
        auto add = [&](const char* name,
                       std::initializer_list<std::pair<const char*, const char*>> kv) {
            std::vector<SettingAssignment> overrides = preset({{"integrator", "pathtracer"}}, name);
            for (SettingAssignment& a : preset(kv, name)) overrides.push_back(std::move(a));
            s.push_back({name, std::move(overrides)});
        };
        add("uniform", {{"importance_sampling", "hemisphere"}, {"nee", "off"}});
        add("cosine", {{"importance_sampling", "cosine"}, {"nee", "off"}});
        add("brdf", {{"importance_sampling", "brdf"}, {"nee", "off"}});
        add("nee", {{"importance_sampling", "brdf"}, {"nee", "on"}});
        add("mis-balance",
            {{"importance_sampling", "brdf"}, {"nee", "mis"}, {"mis_heuristic", "balance"}});
        add("mis", {{"importance_sampling", "brdf"},
                    {"nee", "mis"},
                    {"mis_heuristic", "power"},
                    {"mis_power", "2"}});
        // `mis` with the wavefront kernel (where the scene and the CPU allow it; else `mis`).
        add("mis-wavefront", {{"importance_sampling", "brdf"},
                              {"nee", "mis"},
                              {"mis_heuristic", "power"},
                              {"mis_power", "2"},
                              {"kernel", "wavefront"}});
        return s;
    }();
    return list;
}

RenderSettings strategy_settings(const RenderSettings& base, const Strategy& s) {
    RenderSettings out = base;
    apply_settings(out, s.overrides);
    return out;
}

}  // namespace

const std::vector<std::string>& strategy_preset_names() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> n;
        for (const Strategy& s : presets()) n.push_back(s.name);
        return n;
    }();
    return names;
}

std::optional<Strategy> strategy_preset(std::string_view name) {
    for (const Strategy& s : presets())
        if (s.name == name) return s;
    return std::nullopt;
}

std::vector<Strategy> parse_strategies(std::string_view list, const std::string& location) {
    std::vector<Strategy> out;
    std::vector<Diagnostic> errors;
    std::set<std::string> seen;
    size_t start = 0;
    while (start <= list.size()) {
        size_t end = list.find(',', start);
        if (end == std::string_view::npos) end = list.size();
        std::string name(list.substr(start, end - start));
        name.erase(0, name.find_first_not_of(' '));
        name.erase(name.find_last_not_of(' ') + 1);
        start = end + 1;
        if (name.empty()) continue;
        if (auto s = strategy_preset(name)) {
            if (!seen.insert(name).second)
                errors.push_back({location, "strategy '" + name + "' is listed twice"});
            else
                out.push_back(*s);
            continue;
        }
        std::string msg = "unknown strategy '" + name + "'";
        if (auto near = closest_name(name, strategy_preset_names()))
            msg += "; did you mean '" + *near + "'?";
        else {
            msg += " (known:";
            for (const std::string& n : strategy_preset_names()) msg += " " + n;
            msg += ")";
        }
        errors.push_back({location, msg});
    }
    if (out.empty() && errors.empty()) errors.push_back({location, "no strategies given"});
    if (!errors.empty()) throw InputError(errors);
    return out;
}

ComparisonResult run_comparison(const ComparisonRequest& req,
                                const ComparisonProgressCallback& progress,
                                RenderControl* control) {
    if ((req.budget.spp > 0) == (req.budget.seconds > 0))
        throw InputError("budget", "give exactly one of spp and seconds");
    if (req.strategies.empty()) throw InputError("strategies", "no strategies given");
    if (req.threads > 0) {
        tbb::task_arena arena(req.threads);
        ComparisonResult r;
        arena.execute([&] {
            ComparisonRequest inner = req;
            inner.threads = 0;
            r = run_comparison(inner, progress, control);
        });
        r.threads = req.threads;
        return r;
    }

    // Validate every override before the (possibly long) renders start.
    std::vector<RenderSettings> settings;
    for (const Strategy& s : req.strategies) settings.push_back(strategy_settings(req.base, s));

    ComparisonResult result;
    result.budget = req.budget;
    result.threads = tbb::this_task_arena::max_concurrency();
    result.gamma = req.base.gamma;
    std::unique_ptr<Scene> scene;
    try {
        scene = build_scene(req.scene);
    } catch (const std::invalid_argument& e) {
        throw InputError("", e.what());
    }
    result.width = scene->camera.width;
    result.height = scene->camera.height;

    const bool render_ref = req.reference.kind == ReferenceSpec::Kind::Render;
    const int stages = int(req.strategies.size()) + (render_ref ? 1 : 0);
    int stage = 0;
    auto report = [&](const std::string& name, uint32_t spp, double seconds) {
        if (progress) progress({stage, stages, name, spp, seconds});
    };

    // Checkpoints (comparison_checkpoint.h): a stage resumes from its files, and is saved at
    // most every checkpoint_interval_s, when it ends, and when it is canceled. Passes are
    // merged whole, so the film is a valid checkpoint even after a cancel.
    const bool checkpoints = !req.checkpoint_dir.empty();
    auto last_save = std::chrono::steady_clock::now();
    auto resume = [&](const std::string& name) {
        if (checkpoints) {
            if (auto c = load_stage_checkpoint(req.checkpoint_dir, stage, name, result.width,
                                               result.height)) {
                if (c->state.render.spp_done > 0) ++result.resumed_stages;
                return std::move(*c);
            }
        }
        StageCheckpoint c;
        c.state.name = name;
        c.film = Film(result.width, result.height, false);
        return c;
    };
    auto save = [&](const StageState& state, const Film& film, bool now) {
        if (!checkpoints) return;
        const auto t = std::chrono::steady_clock::now();
        if (!now &&
            std::chrono::duration<double>(t - last_save).count() < req.checkpoint_interval_s)
            return;
        save_stage_checkpoint(req.checkpoint_dir, stage, state, film);
        last_save = t;
    };
    // One render_progressive call on stage `c`, its numbers added to c.state; checkpoints are
    // taken between passes.
    auto render_segment = [&](StageCheckpoint& c, const RenderSettings& settings,
                              RenderBudget budget) {
        StageState& st = c.state;
        budget.first_spp = st.render.spp_done;
        budget.whole_passes = checkpoints;
        const RenderResult before = st.render;
        const RenderResult r =
            render_progressive(*scene, settings, c.film, budget, control,
                               [&](uint32_t done, const RenderResult& so_far) {
                                   report(st.name, done, before.seconds + so_far.seconds);
                                   StageState partial = st;
                                   partial.render.spp_done = done;
                                   partial.render.seconds += so_far.seconds;
                                   partial.render.stats.add(so_far.stats, result.width);
                                   save(partial, c.film, false);
                               });
        st.render.stats.add(r.stats, result.width);
        st.render.spp_done = r.spp_done;
        st.render.seconds += r.seconds;
        st.render.active_pixels = r.active_pixels;
        st.render.converged = r.converged;
        result.samples_rendered += r.stats.samples;
        result.rays_rendered += r.stats.rays;
        if (r.stats.canceled) save(st, c.film, true);
        return r;
    };

    ReferenceResult& ref = result.reference;
    ref.kind = req.reference.kind;
    if (req.reference.kind == ReferenceSpec::Kind::File) {
        ref.file = req.reference.file.string();
        ref.film = read_reference_exr(req.reference.file, result.width, result.height);
    } else if (render_ref) {
        if (req.reference.spp == 0) throw InputError("reference", "spp must be >= 1");
        auto s = strategy_preset(req.reference.strategy);
        if (!s) throw InputError("reference", "unknown strategy '" + req.reference.strategy + "'");
        ref.strategy = s->name;
        ref.settings = strategy_settings(req.base, *s);
        // A seed of its own: with the strategies' seed, the reference's first samples would be
        // those of the same-settings strategy, correlating the two and breaking the Z-test.
        ref.settings.seed = req.base.seed ^ 0x5eed5eed5eed5eedull;
        StageCheckpoint c = resume("reference");
        if (!c.state.complete) {
            report("reference", c.state.render.spp_done, c.state.render.seconds);
            if (render_segment(c, ref.settings, RenderBudget{req.reference.spp, 0})
                    .stats.canceled) {
                result.canceled = true;
                return result;
            }
            c.state.complete = true;
            save(c.state, c.film, true);
        }
        ref.spp = c.state.render.spp_done;
        ref.seconds = c.state.render.seconds;
        ref.film = std::move(c.film);
        ++stage;
    }
    const Film* reference = ref.present() ? &ref.film : nullptr;

    for (size_t i = 0; i < req.strategies.size(); ++i, ++stage) {
        StrategyResult sr;
        sr.strategy = req.strategies[i];
        sr.settings = settings[i];
        StageCheckpoint c = resume(sr.strategy.name);
        StageState& st = c.state;
        // Rendered in segments that end at 1, 2, 4, ... spp, each resuming the sample sequence
        // where the last stopped (RenderBudget::first_spp), so the film is the one a single
        // render would give, and a convergence checkpoint is taken after each segment (outside
        // the timed part). Under a time budget spp doubling is, roughly, time doubling.
        const bool timed = req.budget.seconds > 0;
        if (!st.complete) report(st.name, st.render.spp_done, st.render.seconds);
        while (!st.complete) {
            RenderBudget budget;
            budget.spp = timed ? st.next_spp : std::min(st.next_spp, req.budget.spp);
            budget.seconds = timed ? req.budget.seconds - st.render.seconds : 0;
            if (timed && budget.seconds <= 0) break;
            const RenderResult r = render_segment(c, sr.settings, budget);
            if (r.stats.canceled) {
                result.canceled = true;
                return result;
            }
            const ErrorMetrics m = error_metrics(c.film, reference);
            st.convergence.push_back({st.render.spp_done, st.render.seconds, m.mse, m.relmse});
            if (!timed && st.render.spp_done >= req.budget.spp) break;
            if (r.converged) break;  // adaptive sampling: every pixel reached its target
            if (timed && st.render.spp_done < budget.spp) break;  // the time ran out
            st.next_spp = st.next_spp >= (1u << 30) ? st.next_spp : st.next_spp * 2;
            save(st, c.film, false);
        }
        if (!st.complete) {
            st.complete = true;
            save(st, c.film, true);
        }
        sr.film = std::move(c.film);
        sr.render = st.render;
        sr.convergence = st.convergence;
        sr.metrics = error_metrics(sr.film, reference);
        if (reference) sr.consistency = consistency_check(sr.film, *reference);
        // Zero error (the reference itself, or a black scene) has unbounded efficiency; the
        // report writes it as null, and such strategies share the best ratio, 1.
        const double cost = sr.metrics.relmse * std::max(sr.render.seconds, 1e-9);
        sr.efficiency = cost > 0 ? 1.0 / cost : std::numeric_limits<double>::infinity();
        result.strategies.push_back(std::move(sr));
    }
    double best = 0;
    for (const StrategyResult& s : result.strategies) best = std::max(best, s.efficiency);
    for (StrategyResult& s : result.strategies) {
        if (std::isinf(best))
            s.efficiency_ratio = std::isinf(s.efficiency) ? 1 : 0;
        else
            s.efficiency_ratio = best > 0 ? s.efficiency / best : 0;
    }
    return result;
}

}  // namespace mist
