// Every course .test scene -> scene_to_json -> text -> parse_scene_json_text must give back the
// same SceneDesc and settings, and render to a bit-identical film.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "formats/cse168_format.h"
#include "formats/scene_json.h"
#include "formats/scene_loader.h"
#include "formats/settings.h"
#include "renderer/film/film.h"
#include "renderer/render.h"
#include "renderer/scene/scene.h"
#include "tests/formats/scene_json_compare.h"
#include "tests/support/test_paths.h"

namespace mist {
namespace {

namespace fs = std::filesystem;

std::vector<fs::path> course_scene_files() {
    std::vector<fs::path> files;
    std::vector<fs::path> folders;
    const fs::path scenes = test::cse168_dir() / "scenes";
    if (fs::is_directory(scenes))
        for (const auto& e : fs::directory_iterator(scenes))
            if (e.is_directory()) folders.push_back(e.path());
    folders.push_back(test::cse168_dir() / "references" / "hw2");
    for (const fs::path& folder : folders) {
        if (!fs::is_directory(folder)) continue;
        for (const auto& e : fs::directory_iterator(folder))
            if (e.is_regular_file() && e.path().extension() == ".test") files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    return files;
}

/// build_scene + one render_pass of `settings.spp` samples into a fresh film.
Film render_film(const SceneDesc& desc, const RenderSettings& settings) {
    const std::unique_ptr<Scene> scene = build_scene(desc);
    Film film(desc.camera.width, desc.camera.height, false);
    const PassStats stats = render_pass(*scene, settings, film, 0, uint32_t(settings.spp));
    EXPECT_FALSE(stats.canceled);
    return film;
}

/// Number of pixels whose count, mean or m2 differ in any bit-relevant way (== on floats).
size_t differing_pixels(const Film& a, const Film& b, std::string& first) {
    size_t n = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x) {
            const PixelStats &p = a.pixel(x, y), &q = b.pixel(x, y);
            if (p.count == q.count && p.mean == q.mean && p.m2 == q.m2) continue;
            if (n++ == 0)
                first = "(" + std::to_string(x) + ", " + std::to_string(y) + "): mean " +
                        test::str(p.mean) + " vs " + test::str(q.mean) + ", m2 " + test::str(p.m2) +
                        " vs " + test::str(q.m2);
        }
    return n;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

size_t lit_pixels(const Film& f) {
    size_t n = 0;
    for (int y = 0; y < f.height(); ++y)
        for (int x = 0; x < f.width(); ++x) {
            const Rgb m = f.pixel(x, y).mean;
            n += (m.r > 0 || m.g > 0 || m.b > 0);
        }
    return n;
}

/// Converts `scene` (with `assignments` applied to RenderSettings{}) to JSON text, reads it back
/// and checks (a) equal descriptions and settings, (b) bit-identical reduced-resolution films.
void check_round_trip(const std::string& name, const SceneDesc& scene,
                      const std::vector<SettingAssignment>& assignments) {
    const auto t0 = std::chrono::steady_clock::now();
    RenderSettings settings;
    apply_settings(settings, assignments);

    const std::string text = scene_to_json(scene, &settings).dump();
    SceneJsonOptions options;
    options.source = name + ".json";
    JsonScene back;
    try {
        back = parse_scene_json_text(text, options);
    } catch (const InputError& e) {
        ADD_FAILURE() << "converted document does not read back:\n" << e.what();
        return;
    }

    // (a) the same description and the same settings.
    const std::vector<std::string> diffs = test::scene_differences(scene, back.scene);
    EXPECT_TRUE(diffs.empty()) << "SceneDesc differs after the round trip:\n"
                               << test::join_differences(diffs);
    RenderSettings settings_back;
    apply_settings(settings_back, back.settings);
    EXPECT_EQ(settings_to_json(settings_back), settings_to_json(settings));
    EXPECT_EQ(back.settings.size(), setting_keys().size());

    // (b) bit-identical films at a reduced resolution, same seed.
    SceneDesc small_a = scene, small_b = back.scene;
    for (SceneDesc* d : {&small_a, &small_b}) {
        d->camera.width = std::max(8, scene.camera.width / 8);
        d->camera.height = std::max(8, scene.camera.height / 8);
    }
    settings.spp = settings_back.spp = 2;
    settings.seed = settings_back.seed = 20240611;
    const Film fa = render_film(small_a, settings);
    const Film fb = render_film(small_b, settings_back);
    ASSERT_EQ(fa.width(), fb.width());
    ASSERT_EQ(fa.height(), fb.height());
    EXPECT_GT(lit_pixels(fa), 0u) << "black render: the comparison would prove nothing";
    std::string first;
    const size_t bad = differing_pixels(fa, fb, first);
    EXPECT_EQ(bad, 0u) << bad << " of " << fa.width() * fa.height() << " pixels differ; first "
                       << first;
    std::printf("[ round trip ] %-28s %8zu bytes of JSON, %4dx%-4d %.2f s\n", name.c_str(),
                text.size(), fa.width(), fa.height(), seconds_since(t0));
}

TEST(SceneJsonRoundTrip, CourseScenesConvertExactlyAndRenderIdentically) {
    const std::vector<fs::path> files = course_scene_files();
    ASSERT_GE(files.size(), 20u) << "course scenes missing under " << test::cse168_dir();
    const auto t_all = std::chrono::steady_clock::now();
    for (const fs::path& file : files) {
        SCOPED_TRACE(file.string());
        const Cse168Scene course = read_cse168_file(file);
        check_round_trip(file.parent_path().filename().string() + "/" + file.filename().string(),
                         course.scene, course.settings);
    }
    std::printf("[ round trip ] %zu course scenes in %.1f s\n", files.size(), seconds_since(t_all));
}

TEST(SceneJsonRoundTrip, ProjectScenesConvertExactlyAndRenderIdentically) {
    const fs::path dir = test::source_dir() / "scenes";
    std::vector<fs::path> files;
    if (fs::is_directory(dir))
        for (const auto& e : fs::directory_iterator(dir))
            if (e.is_regular_file() &&
                (e.path().extension() == ".test" || e.path().extension() == ".json"))
                files.push_back(e.path());
    std::sort(files.begin(), files.end());
    if (files.empty()) GTEST_SKIP() << "no scenes/*.test or scenes/*.json";
    for (const fs::path& file : files) {
        SCOPED_TRACE(file.string());
        try {
            const LoadedScene loaded = load_scene_file(file);
            check_round_trip("scenes/" + file.filename().string(), loaded.scene, loaded.settings);
        } catch (const InputError& e) {
            ADD_FAILURE() << e.what();
        }
    }
}

}  // namespace
}  // namespace mist
