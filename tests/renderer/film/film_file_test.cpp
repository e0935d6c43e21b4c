// Film checkpoints (film_file.h) and resuming a render from one (RenderBudget::first_spp).
#include <gtest/gtest.h>

#include <fstream>

#include "renderer/film/film_file.h"
#include "renderer/progressive.h"
#include "tests/support/test_paths.h"

namespace mist::test {
namespace {

SceneDesc lit_box() {
    SceneDesc d;
    d.camera = {{0, 0, 3}, {0, 0, 0}, {0, 1, 0}, 45, 12, 10};
    MaterialDesc white;
    white.diffuse = {0.7f, 0.7f, 0.7f};
    d.materials = {white};
    MeshDesc floor;
    floor.positions = {{-2, -1, -2}, {2, -1, -2}, {2, -1, 2}, {-2, -1, 2}};
    floor.triangles = {{0, 2, 1}, {0, 3, 2}};
    floor.triangle_materials = {0, 0};
    d.meshes = {floor};
    SphereDesc s;
    s.radius = 0.5f;
    d.spheres = {s};
    d.quad_lights = {{{-0.5f, 1.5f, -0.5f}, {0, 0, 1}, {1, 0, 0}, {8, 8, 8}, {}}};
    return d;
}

TEST(FilmFile, SaveLoadIsExact) {
    Film film(5, 3, true);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 5; ++x)
            for (int k = 0; k < 4; ++k) {
                film.pixel(x, y).add({float(x + k), float(y), 0.25f * float(k)});
                film.nee(x, y).add({float(k), 1, 2});
                film.bsdf(x, y).add({0, float(k * k), 1});
            }
    const auto path = output_dir() / "film_file_exact.film";
    save_film(path, film, 4);
    const auto loaded = load_film(path, 5, 3, true);
    ASSERT_TRUE(loaded);
    EXPECT_EQ(loaded->spp_done, 4u);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 5; ++x) {
            EXPECT_EQ(loaded->film.pixel(x, y).count, film.pixel(x, y).count);
            EXPECT_EQ(loaded->film.pixel(x, y).mean, film.pixel(x, y).mean);
            EXPECT_EQ(loaded->film.pixel(x, y).m2, film.pixel(x, y).m2);
            EXPECT_EQ(loaded->film.nee(x, y).mean, film.nee(x, y).mean);
            EXPECT_EQ(loaded->film.bsdf(x, y).m2, film.bsdf(x, y).m2);
        }
}

TEST(FilmFile, RejectsOtherSizesTruncatedAndForeignFiles) {
    Film film(4, 4, false);
    const auto path = output_dir() / "film_file_reject.film";
    save_film(path, film, 0);
    EXPECT_FALSE(load_film(path, 4, 5, false)) << "another size";
    EXPECT_FALSE(load_film(path, 4, 4, true)) << "AOVs differ";
    EXPECT_FALSE(load_film(output_dir() / "no-such.film", 4, 4, false));
    const auto size = std::filesystem::file_size(path);
    std::filesystem::resize_file(path, size - 1);
    EXPECT_FALSE(load_film(path, 4, 4, false)) << "truncated";
    std::ofstream(path, std::ios::binary | std::ios::trunc) << "not a film at all, just some text";
    EXPECT_FALSE(load_film(path, 4, 4, false)) << "foreign";
}

TEST(FilmFile, ResumedRenderMatchesAnUninterruptedOne) {
    const auto scene = build_scene(lit_box());
    RenderSettings settings;
    settings.seed = 11;
    Film whole(12, 10, false);
    render_progressive(*scene, settings, whole, {8, 0, 0, true});

    // Render 3 spp, checkpoint, load, render the other 5: the same samples (same indices), so
    // the same counts, and means equal up to float rounding of the merge order.
    Film first(12, 10, false);
    render_progressive(*scene, settings, first, {3, 0, 0, true});
    const auto path = output_dir() / "film_file_resume.film";
    save_film(path, first, 3);
    auto resumed = load_film(path, 12, 10, false);
    ASSERT_TRUE(resumed);
    const RenderResult rest =
        render_progressive(*scene, settings, resumed->film, {8, 0, resumed->spp_done, true});
    EXPECT_EQ(rest.spp_done, 8u);
    double max_rel = 0;
    for (int y = 0; y < 10; ++y)
        for (int x = 0; x < 12; ++x) {
            ASSERT_EQ(resumed->film.pixel(x, y).count, whole.pixel(x, y).count);
            for (int c = 0; c < 3; ++c) {
                const double a = resumed->film.pixel(x, y).mean[c], b = whole.pixel(x, y).mean[c];
                max_rel = std::max(max_rel, std::abs(a - b) / std::max(1e-6, std::abs(b)));
            }
        }
    EXPECT_LT(max_rel, 1e-5) << "a resumed render must continue the same sample sequence";
}

TEST(FilmFile, WholePassesLeaveTheFilmAtTheLastCompletedPassOnCancel) {
    const auto scene = build_scene(lit_box());
    RenderSettings settings;
    Film film(12, 10, false);
    RenderControl control;
    uint32_t seen = 0;
    render_progressive(*scene, settings, film, {64, 0, 0, true}, &control,
                       [&](uint32_t done, const RenderResult&) {
                           seen = done;
                           // Passes of 1, 2, 4 spp: after the second (3 spp) the third is canceled
                           // before its first tile, and must leave no trace in the film.
                           if (done >= 3) control.cancel = true;
                       });
    EXPECT_EQ(seen, 3u);
    for (int y = 0; y < 10; ++y)
        for (int x = 0; x < 12; ++x) EXPECT_EQ(film.pixel(x, y).count, 3u) << x << "," << y;
}

}  // namespace
}  // namespace mist::test
