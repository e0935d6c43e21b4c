// mist_wavefront_probe: how close to Embree alone could a wavefront path tracer with 8-wide
// shading come, on the scenes it can render (issue 6, target 2)? It renders one scene with
// mist's own kernel (render_pass) and with the 8-wide kernel of wavefront_kernel.cpp, in
// alternated runs on the same threads; records a stretch of each one's rays and traces them
// again with Embree alone (replay_rays, every ray one by one with rtcIntersect1 /
// rtcOccluded1); checks that the two images agree within their estimated noise (Z-tests per
// 16x16 tile and over the whole image, per channel, Bonferroni-corrected); and prints rays/s
// and its ratios to the replay and to mist bench's raw figure for both. A benchmark, not a
// test: see bench/wavefront/README.md.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <string>
#include <vector>

#include "api/comparison.h"
#include "api/scene_loader.h"
#include "api/settings.h"
#include "bench/wavefront/wavefront_kernel.h"
#include "renderer/math/float_error.h"
#include "renderer/render.h"
#include "renderer/scene/raw_throughput.h"
#include "renderer/util/fp_env.h"

#include <nlohmann/json.hpp>

namespace {

using Clock = std::chrono::steady_clock;
namespace wf = mist_wavefront;

struct Options {
    std::string scene;
    int spp = 64;
    int threads = 0;
    int repeats = 3;
    uint64_t seed = 0;
    bool single_rays = false;
    double min_seconds = 1.0;  ///< of each replay and of the raw figure
    double alpha = 0.01;       ///< family-wise false-alarm rate of the image comparison
    std::string json;          ///< where to write the results as JSON, if anywhere
};

/// Why the 8-wide kernel cannot render `scene` with `s` the way mist does, or empty.
std::string unsupported(const mist::Scene& scene, const mist::RenderSettings& s) {
    using namespace mist;
    if (s.integrator != IntegratorKind::PathTracer) return "integrator is not pathtracer";
    if (s.sampler == SamplerKind::Sobol) return "the sampler is sobol";
    if (s.nee == NeeMode::Mis && s.mis_heuristic == MisHeuristic::Power && s.mis_power != 2.0f)
        return "the power heuristic's exponent is not 2";
    if (s.light_samples != 1) return "light_samples is not 1";
    if (s.light_selection != LightSelection::Uniform && scene.lights.size() > 1)
        return "light_selection is not uniform";
    if (scene.features.has_emissive_surfaces) return "the scene has emissive surfaces";
    if (scene.lights.empty()) return "the scene has no light";
    for (const Light& l : scene.lights) {
        if (l.type == LightType::Directional) return "a light is directional";
        if (l.type == LightType::Point && s.nee == NeeMode::Off)
            return "a point light with nexteventestimation off";
    }
    for (const MeshData& mesh : scene.meshes)
        if (!mesh.normals.empty()) return "a mesh has vertex normals";
    return {};
}

/// mist's sphere_hit for one lane of the kernel (KernelScene::sphere_hit).
void sphere_hit_for_kernel(const void* user, uint32_t prim, const float origin[3],
                           const float direction[3], float t, float p[3], float p_error[3],
                           float normal[3], uint32_t* material) {
    const auto& scene = *static_cast<const mist::Scene*>(user);
    const mist::Ray ray{{origin[0], origin[1], origin[2]},
                        {direction[0], direction[1], direction[2]}};
    mist::SurfaceHit hit;
    mist::sphere_hit(scene.spheres[prim], ray, t, hit);
    for (int i = 0; i < 3; ++i) p[i] = hit.p[i], p_error[i] = hit.p_error[i], normal[i] = hit.ng[i];
    *material = hit.material;
}

/// The flat tables the kernel reads, and the KernelScene that points into them.
struct KernelTables {
    std::vector<uint32_t> geom_offset, triangle_vertices, triangle_material;
    std::vector<int32_t> geom_kind;
    std::vector<int32_t> material_is_ggx, material_reflects;
    std::vector<float> vx, vy, vz, kd_r, kd_g, kd_b, ks_r, ks_g, ks_b, shininess, spec_p, alpha,
        light_position, light_intensity, light_attenuation, quad_ab, quad_ac, quad_normal,
        quad_area, quad_error;
    wf::KernelScene scene;
};

void build_tables(const mist::Scene& scene, const mist::RenderSettings& s, KernelTables& t) {
    uint32_t triangles = 0, vertices = 0;
    for (const mist::GeometryRecord& g : scene.geometries) {
        t.geom_offset.push_back(triangles);
        t.geom_kind.push_back(g.kind == mist::GeometryKind::QuadLights ? wf::kGeometryQuadLights
                              : g.kind == mist::GeometryKind::Spheres  ? wf::kGeometrySpheres
                                                                       : wf::kGeometryMesh);
        if (g.kind != mist::GeometryKind::Mesh) continue;
        const mist::MeshData& mesh = scene.meshes[g.index];
        for (const auto& tri : mesh.triangles) {
            for (uint32_t i : tri) t.triangle_vertices.push_back(vertices + i);
        }
        for (uint32_t m : mesh.triangle_materials) t.triangle_material.push_back(m);
        for (const mist::Vec3f& p : mesh.positions)
            t.vx.push_back(p.x), t.vy.push_back(p.y), t.vz.push_back(p.z);
        triangles += uint32_t(mesh.triangles.size());
        vertices += uint32_t(mesh.positions.size());
    }
    // Materials: Lambert as Phong with ks = 0 (what Material::make_phong would have made it),
    // black as kd = ks = 0, GGX with its own parameters.
    for (const mist::Material& mat : scene.materials) {
        const bool phong = mat.type == mist::MaterialType::Phong;
        const bool ggx = mat.type == mist::MaterialType::Ggx;
        const mist::Rgb kd = phong                                     ? mat.phong.kd
                             : ggx                                     ? mat.ggx.kd
                             : mat.type == mist::MaterialType::Lambert ? mat.lambert.kd
                                                                       : mist::Rgb{};
        const mist::Rgb ks = phong ? mat.phong.ks : ggx ? mat.ggx.ks : mist::Rgb{};
        t.kd_r.push_back(kd[0]), t.kd_g.push_back(kd[1]), t.kd_b.push_back(kd[2]);
        t.ks_r.push_back(ks[0]), t.ks_g.push_back(ks[1]), t.ks_b.push_back(ks[2]);
        t.shininess.push_back(phong ? mat.phong.shininess : 1.0f);
        t.spec_p.push_back(phong ? mat.phong.specular_probability
                           : ggx ? mat.ggx.specular_probability
                                 : 0.0f);
        t.material_is_ggx.push_back(ggx ? 1 : 0);
        t.material_reflects.push_back(mat.reflects() ? 1 : 0);
        t.alpha.push_back(ggx ? mat.ggx.alpha : 1.0f);
    }
    // Lights as mist orders them (quad lights first); the quad tables get one dummy entry when
    // there is no quad light, so that the kernel's clamped gathers stay in bounds.
    for (const mist::Light& l : scene.lights) {
        const bool quad = l.type == mist::LightType::Quad;
        const mist::QuadLight& q = l.quad;
        const mist::Vec3f error =
            mist::gamma_bound(4) *
                (mist::abs(q.corner) + mist::abs(q.edge_ab) + mist::abs(q.edge_ac)) +
            mist::abs(q.normal) * q.trace_offset();
        for (int i = 0; i < 3; ++i) {
            t.light_position.push_back(quad ? q.corner[i] : l.point.position[i]);
            t.light_intensity.push_back(quad ? q.radiance[i] : l.point.intensity[i]);
            t.light_attenuation.push_back(quad ? (i == 0 ? 1.0f : 0.0f) : l.point.attenuation[i]);
            if (quad) {
                t.quad_ab.push_back(q.edge_ab[i]), t.quad_ac.push_back(q.edge_ac[i]);
                t.quad_normal.push_back(q.normal[i]), t.quad_error.push_back(error[i]);
            }
        }
        if (quad) t.quad_area.push_back(q.area);
    }
    if (t.quad_area.empty()) {
        t.quad_ab.assign(3, 0.0f), t.quad_ac.assign(3, 0.0f), t.quad_normal.assign(3, 0.0f);
        t.quad_error.assign(3, 0.0f), t.quad_area.assign(1, 1.0f);
    }
    if (t.triangle_material.empty()) {  // no mesh: keep the triangle gathers in bounds too
        t.triangle_vertices.assign(3, 0), t.triangle_material.assign(1, 0);
        t.vx.assign(1, 0.0f), t.vy.assign(1, 0.0f), t.vz.assign(1, 0.0f);
    }
    wf::KernelScene& k = t.scene;
    k.rtc = scene.rtc_scene();
    k.geom_triangle_offset = t.geom_offset.data();
    k.geom_kind = t.geom_kind.data();
    k.triangle_material = t.triangle_material.data();
    k.sphere_hit = sphere_hit_for_kernel;
    k.sphere_user = &scene;
    k.triangle_vertices = t.triangle_vertices.data();
    k.vertex_x = t.vx.data(), k.vertex_y = t.vy.data(), k.vertex_z = t.vz.data();
    k.kd_r = t.kd_r.data(), k.kd_g = t.kd_g.data(), k.kd_b = t.kd_b.data();
    k.ks_r = t.ks_r.data(), k.ks_g = t.ks_g.data(), k.ks_b = t.ks_b.data();
    k.shininess = t.shininess.data(), k.specular_probability = t.spec_p.data();
    k.material_is_ggx = t.material_is_ggx.data(), k.alpha = t.alpha.data();
    k.material_reflects = t.material_reflects.data();
    const mist::Camera& c = scene.camera;
    for (int i = 0; i < 3; ++i) {
        k.eye[i] = c.eye[i], k.cam_u[i] = c.u[i], k.cam_v[i] = c.v[i], k.cam_w[i] = c.w[i];
    }
    k.tan_half_x = c.tan_half_x, k.tan_half_y = c.tan_half_y;
    k.width = c.width, k.height = c.height;
    k.light_count = int(scene.lights.size());
    k.quad_light_count = int(scene.quad_light_count);
    k.quad_edge_ab = t.quad_ab.data(), k.quad_edge_ac = t.quad_ac.data();
    k.quad_normal = t.quad_normal.data(), k.quad_area = t.quad_area.data();
    k.quad_sample_error = t.quad_error.data();
    k.mis = s.nee == mist::NeeMode::Mis;
    k.balance = s.mis_heuristic == mist::MisHeuristic::Balance;
    k.brdf_sampling = s.importance_sampling == mist::DirectionSampling::Brdf;
    k.light_position = t.light_position.data();
    k.light_intensity = t.light_intensity.data();
    k.light_attenuation = t.light_attenuation.data();
    k.max_bounces = s.max_depth < 0 ? mist::kMaxPathBounces : s.max_depth;
    k.nee_off = s.nee == mist::NeeMode::Off;
    k.hemisphere_sampling = s.importance_sampling == mist::DirectionSampling::Hemisphere;
    k.russian_roulette = s.russian_roulette;
    k.rr_depth = s.rr_depth;
    k.centered_first_sample = s.sampler == mist::SamplerKind::Centered;
    k.seed = uint32_t(s.seed ^ (s.seed >> 32));
}

struct RunResult {
    double seconds = 0;
    uint64_t rays = 0, samples = 0;
};

/// One render of every tile with the 8-wide kernel; `record_stride` > 0 records the rays of
/// every record_stride-th tile into `logs` (one log per recorded tile) instead of rendering all.
RunResult render_wavefront(const KernelTables& t, uint32_t spp,
                           std::vector<wf::PixelAccumulator>& film, int record_stride,
                           mist::PassRayLogs* logs) {
    const wf::KernelScene& k = t.scene;
    film.assign(size_t(k.width) * size_t(k.height), wf::PixelAccumulator{});
    const int tiles_x = (k.width + mist::kTileSize - 1) / mist::kTileSize;
    const int tiles_y = (k.height + mist::kTileSize - 1) / mist::kTileSize;
    const int tiles = tiles_x * tiles_y;
    if (logs) logs->tiles.assign(size_t((tiles + record_stride - 1) / record_stride), {});
    std::atomic<uint64_t> rays{0}, samples{0};
    const auto t0 = Clock::now();
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles, 1), [&](const tbb::blocked_range<int>& r) {
        mist::FtzDazScope ftz;
        uint64_t local_rays = 0, local_samples = 0;
        std::vector<RTCRay> buffer;
        std::vector<uint8_t> kinds;
        for (int tile = r.begin(); tile != r.end(); ++tile) {
            if (logs && tile % record_stride != 0) continue;
            const int x0 = (tile % tiles_x) * mist::kTileSize,
                      y0 = (tile / tiles_x) * mist::kTileSize;
            const int x1 = std::min(x0 + mist::kTileSize, k.width);
            const int y1 = std::min(y0 + mist::kTileSize, k.height);
            wf::RayRecord record;
            if (logs) {
                // Every ray of the tile, up to 2 per bounce plus the camera ray per sample, or
                // the first 2^18 of them where roulette allows very long paths.
                const size_t cap = std::min<size_t>(size_t(x1 - x0) * size_t(y1 - y0) * spp *
                                                        size_t(2 * std::max(k.max_bounces, 0) + 1),
                                                    size_t(1) << 18);
                buffer.resize(cap), kinds.resize(cap);
                record = {buffer.data(), kinds.data(), cap, 0};
            }
            const wf::TileResult res =
                wf::render_tile(k, x0, y0, x1, y1, spp, film.data(), logs ? &record : nullptr);
            local_rays += res.rays, local_samples += res.samples;
            if (logs) {
                mist::RayLog& log = logs->tiles[size_t(tile / record_stride)];
                for (size_t i = 0; i < record.size; ++i)
                    log.add(buffer[i],
                            kinds[i] == wf::kRecordedShadow   ? mist::LoggedRayKind::Occlusion
                            : kinds[i] == wf::kRecordedCamera ? mist::LoggedRayKind::ClosestCoherent
                                                              : mist::LoggedRayKind::Closest);
            }
        }
        rays += local_rays, samples += local_samples;
    });
    return {std::chrono::duration<double>(Clock::now() - t0).count(), rays.load(), samples.load()};
}

RunResult render_mist(const mist::Scene& scene, const mist::RenderSettings& s, uint32_t spp,
                      mist::Film& film) {
    film = mist::Film(scene.camera.width, scene.camera.height, false);
    const auto t0 = Clock::now();
    const mist::PassStats stats = mist::render_pass(scene, s, film, 0, spp);
    return {std::chrono::duration<double>(Clock::now() - t0).count(), stats.rays, stats.samples};
}

/// mist's recorded rays with its camera-ray packets turned into single coherent rays, so that
/// both kernels' rays are replayed with the same calls (rtcIntersect1 / rtcOccluded1).
void unpack_camera_packets(mist::PassRayLogs& logs) {
    for (mist::RayLog& t : logs.tiles)
        for (mist::LoggedRayKind& k : t.kinds)
            if (k == mist::LoggedRayKind::PacketStart || k == mist::LoggedRayKind::PacketLane)
                k = mist::LoggedRayKind::ClosestCoherent;
}

/// The same rays in the order of `lanes` paths traced side by side: ray k of each of paths
/// 0 .. lanes-1, then ray k + 1 of each, and so on (a path starts at its camera ray), which
/// is near the order the 8-wide kernel traces them in.
mist::PassRayLogs interleave_paths(const mist::PassRayLogs& logs, size_t lanes) {
    mist::PassRayLogs out;
    out.tile_stride = logs.tile_stride;
    for (const mist::RayLog& t : logs.tiles) {
        std::vector<std::vector<size_t>> paths;
        for (size_t i = 0; i < t.rays.size(); ++i) {
            if (paths.empty() || t.kinds[i] == mist::LoggedRayKind::ClosestCoherent)
                paths.emplace_back();
            paths.back().push_back(i);
        }
        mist::RayLog& log = out.tiles.emplace_back();
        for (size_t g = 0; g < paths.size(); g += lanes) {
            const size_t end = std::min(g + lanes, paths.size());
            for (size_t step = 0;; ++step) {
                bool any = false;
                for (size_t p = g; p < end; ++p) {
                    if (step >= paths[p].size()) continue;
                    log.add(t.rays[paths[p][step]], t.kinds[paths[p][step]]);
                    any = true;
                }
                if (!any) break;
            }
        }
    }
    return out;
}

/// Largest |Z| of the difference of the two images' means, with the variance each film
/// estimates, over the tests: per 16x16 tile and channel (local errors), and over the whole
/// image per channel (small errors everywhere, which no single tile shows).
struct Agreement {
    double max_abs_z = 0;
    int tests = 0;
};
Agreement compare_images(const mist::Film& a, const std::vector<wf::PixelAccumulator>& b) {
    Agreement out;
    const int w = a.width(), h = a.height();
    auto test = [&](int x0, int y0, int x1, int y1, int c) {
        double ma = 0, mb = 0, va = 0, vb = 0;
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) {
                const mist::PixelStats& pa = a.pixel(x, y);
                const wf::PixelAccumulator& pb = b[size_t(y) * size_t(w) + size_t(x)];
                ma += pa.mean[c], va += pa.variance_of_mean()[c];
                mb += pb.mean[c];
                if (pb.count > 1) vb += pb.m2[c] / (double(pb.count) * double(pb.count - 1));
            }
        if (va + vb <= 0) return;  // both black: nothing to test
        out.max_abs_z = std::max(out.max_abs_z, std::abs(ma - mb) / std::sqrt(va + vb));
        ++out.tests;
    };
    for (int c = 0; c < 3; ++c) {
        for (int ty = 0; ty < h; ty += 16)
            for (int tx = 0; tx < w; tx += 16)
                test(tx, ty, std::min(tx + 16, w), std::min(ty + 16, h), c);
        test(0, 0, w, h, c);
    }
    return out;
}

int usage() {
    std::fprintf(
        stderr,
        "usage: mist_wavefront_probe SCENE.test [--spp N (>= 2)] [--threads N] [--repeats N] "
        "[--seed N] [--single-rays] [--min-seconds S] [--alpha A] [--json FILE]\n");
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    Options opt;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&](int& out, int min = 1) {
            if (i + 1 >= argc) return false;
            try {
                size_t used = 0;
                out = std::stoi(argv[++i], &used);
                if (argv[i][used] != '\0') return false;
            } catch (const std::exception&) {
                return false;
            }
            return out >= min;
        };
        // The next argument as a real number, whole (no trailing characters).
        auto real = [&](double& out) {
            if (i + 1 >= argc) return false;
            try {
                size_t used = 0;
                out = std::stod(argv[++i], &used);
                return argv[i][used] == '\0';
            } catch (const std::exception&) {
                return false;
            }
        };
        if (a == "--spp") {
            // At least 2: the image comparison needs each pixel's variance.
            if (!value(opt.spp, 2)) return usage();
        } else if (a == "--threads") {
            if (!value(opt.threads)) return usage();
        } else if (a == "--repeats") {
            if (!value(opt.repeats)) return usage();
        } else if (a == "--seed") {
            int seed = 0;
            if (!value(seed, 0)) return usage();
            opt.seed = uint64_t(seed);
        } else if (a == "--min-seconds") {
            if (!real(opt.min_seconds) || !(opt.min_seconds >= 0 && opt.min_seconds <= 1e4))
                return usage();
        } else if (a == "--alpha") {
            if (!real(opt.alpha) || !(opt.alpha > 0 && opt.alpha < 1)) return usage();
        } else if (a == "--json") {
            if (i + 1 >= argc) return usage();
            opt.json = argv[++i];
        } else if (a == "--single-rays") {
            opt.single_rays = true;
        } else if (opt.scene.empty() && !a.empty() && a[0] != '-') {
            opt.scene = a;
        } else {
            return usage();
        }
    }
    if (opt.scene.empty()) return usage();
    if (!__builtin_cpu_supports("avx2") || !__builtin_cpu_supports("fma")) {
        std::fprintf(stderr, "mist_wavefront_probe: this CPU has no AVX2 and FMA\n");
        return 3;
    }

    std::unique_ptr<mist::Scene> scene;
    mist::RenderSettings settings;
    try {
        const mist::LoadedScene loaded = mist::load_scene_file(opt.scene);
        mist::apply_settings(settings, loaded.settings);
        settings.seed = opt.seed;
        // The kernel samples quad lights by area only; mist's default `auto` takes solid-angle
        // samples near a light.
        settings.quad_light_sampling = mist::QuadLightSampling::Area;
        scene = mist::build_scene(loaded.scene);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 2;
    }
    if (const std::string why = unsupported(*scene, settings); !why.empty()) {
        std::fprintf(stderr, "%s: the 8-wide kernel cannot render it: %s\n", opt.scene.c_str(),
                     why.c_str());
        return 2;
    }
    KernelTables tables;
    build_tables(*scene, settings, tables);
    tables.scene.single_rays = opt.single_rays;
    const int threads = opt.threads > 0 ? opt.threads : tbb::this_task_arena::max_concurrency();
    tbb::task_arena arena(threads);

    mist::Film mist_film;
    std::vector<wf::PixelAccumulator> wf_film;
    RunResult best_mist, best_wf;
    best_mist.seconds = best_wf.seconds = 1e300;
    arena.execute([&] {
        for (int r = 0; r < opt.repeats; ++r) {
            const RunResult m = render_mist(*scene, settings, uint32_t(opt.spp), mist_film);
            if (m.seconds < best_mist.seconds) best_mist = m;
            const RunResult w = render_wavefront(tables, uint32_t(opt.spp), wf_film, 0, nullptr);
            if (w.seconds < best_wf.seconds) best_wf = w;
        }
    });

    // Replays: about 2^16 paths of each kernel, spread over the image's tiles.
    const uint64_t pixels = uint64_t(scene->camera.width) * uint64_t(scene->camera.height);
    const uint32_t record_spp = uint32_t(std::clamp<uint64_t>((1u << 16) / pixels, 1, 16));
    const int stride = int(std::max<uint64_t>(1, pixels * record_spp / (1u << 16)));
    mist::RayReplayResult replay_mist, replay_wf, replay_interleaved;
    mist::RawThroughputResult raw;
    arena.execute([&] {
        mist::PassRayLogs logs;
        logs.tile_stride = stride;
        mist::record_pass_rays(*scene, settings, 0, record_spp, logs);
        unpack_camera_packets(logs);
        replay_mist = mist::replay_rays(*scene, logs, opt.min_seconds);
        replay_interleaved = mist::replay_rays(*scene, interleave_paths(logs, 8), opt.min_seconds);
        mist::PassRayLogs wf_logs;
        wf_logs.tile_stride = stride;
        std::vector<wf::PixelAccumulator> scratch;
        render_wavefront(tables, record_spp, scratch, stride, &wf_logs);
        replay_wf = mist::replay_rays(*scene, wf_logs, opt.min_seconds);
        mist::RawThroughputSettings raw_settings;
        raw_settings.seed = opt.seed;
        raw_settings.min_seconds = opt.min_seconds;
        raw = mist::measure_raw_throughput(*scene, raw_settings);
    });

    const Agreement agree = compare_images(mist_film, wf_film);
    const double critical = mist::normal_critical_value(opt.alpha / std::max(agree.tests, 1));
    auto mrays = [](const RunResult& r) { return 1e-6 * double(r.rays) / r.seconds; };
    std::printf("%s: %dx%d, %d spp, %d threads, fastest of %d alternated runs\n", opt.scene.c_str(),
                scene->camera.width, scene->camera.height, opt.spp, threads, opt.repeats);
    const double raw_mrays = raw.mrays_per_second();
    std::printf("%-8s %8s %9s %8s %8s %8s %8s %6s %8s\n", "kernel", "seconds", "rays/path",
                "Mrays/s", "replay", "/replay", "raw", "/raw", "speedup");
    auto row = [&](const char* name, const RunResult& r, const mist::RayReplayResult& replay) {
        std::printf("%-8s %8.3f %9.2f %8.2f %8.2f %8.2f %8.2f %6.2f %7.2fx\n", name, r.seconds,
                    double(r.rays) / double(r.samples), mrays(r), replay.mrays_per_second(),
                    mrays(r) / replay.mrays_per_second(), raw_mrays, mrays(r) / raw_mrays,
                    best_mist.seconds / r.seconds);
    };
    row("mist", best_mist, replay_mist);
    row(opt.single_rays ? "8-wide/1" : "8-wide", best_wf, replay_wf);
    std::printf(
        "Embree alone on mist's rays with 8 paths interleaved: %.2f Mrays/s (%.2fx their "
        "own order's)\n",
        replay_interleaved.mrays_per_second(),
        replay_interleaved.mrays_per_second() / replay_mist.mrays_per_second());
    std::printf(
        "images: max |Z| %.2f over %d tests (tiles and whole image, per channel; critical %.2f at "
        "alpha %g): %s\n",
        agree.max_abs_z, agree.tests, critical, opt.alpha,
        agree.max_abs_z <= critical ? "agree" : "DIFFER");
    const bool agrees = agree.max_abs_z <= critical;
    if (!opt.json.empty()) {
        auto kernel = [&](const RunResult& r, const mist::RayReplayResult& replay) {
            return nlohmann::json{{"seconds", r.seconds},
                                  {"rays", r.rays},
                                  {"samples", r.samples},
                                  {"rays_per_path", double(r.rays) / double(r.samples)},
                                  {"mrays_per_second", mrays(r)},
                                  {"replay_mrays_per_second", replay.mrays_per_second()},
                                  {"replay_ratio", mrays(r) / replay.mrays_per_second()},
                                  {"raw_ratio", mrays(r) / raw_mrays}};
        };
        const nlohmann::json out{
            {"scene", opt.scene},
            {"width", scene->camera.width},
            {"height", scene->camera.height},
            {"spp", opt.spp},
            {"threads", threads},
            {"repeats", opt.repeats},
            {"seed", opt.seed},
            {"single_rays", opt.single_rays},
            {"mist", kernel(best_mist, replay_mist)},
            {"wavefront", kernel(best_wf, replay_wf)},
            {"speedup", best_mist.seconds / best_wf.seconds},
            {"raw_embree_mrays_per_second", raw_mrays},
            {"interleaved_replay_mrays_per_second", replay_interleaved.mrays_per_second()},
            {"images",
             {{"max_abs_z", agree.max_abs_z},
              {"tests", agree.tests},
              {"critical", critical},
              {"alpha", opt.alpha},
              {"agree", agrees}}}};
        std::ofstream f(opt.json);
        f << out.dump(2) << "\n";
        if (!f) {
            std::fprintf(stderr, "%s: cannot write\n", opt.json.c_str());
            return 2;
        }
    }
    return agrees ? 0 : 1;
}
