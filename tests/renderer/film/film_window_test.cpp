// Films that cover a window of the image (film.h), merging a window into a larger film
// (Film::merge_window), and a film's bytes with its window (film_file.h: encode_film,
// decode_film), each with the inputs they must refuse.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>

#include "renderer/film/film.h"
#include "renderer/film/film_file.h"
#include "tests/support/test_paths.h"

namespace mist {
namespace {

/// The message of the `E` that `f` throws, or "" (and a failure) when it throws none.
template <class E, class F>
std::string error_of(F&& f) {
    try {
        f();
    } catch (const E& e) {
        return e.what();
    }
    ADD_FAILURE() << "nothing thrown";
    return "";
}

bool same_bits(const PixelStats& a, const PixelStats& b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

/// Distinct samples in every pixel of `film` (and its AOVs), `n` per pixel, seeded by `k`.
void fill(Film& film, int n, int k) {
    const PixelRect w = film.window();
    for (int y = w.y0; y < w.y1; ++y)
        for (int x = w.x0; x < w.x1; ++x)
            for (int i = 0; i < n; ++i) {
                const float v = 0.1f * float(x) + 0.37f * float(y) + 0.013f * float(i + 7 * k);
                film.pixel(x, y).add({v, v * v, 1.0f / (1.0f + v)});
                if (film.has_technique_aovs()) {
                    film.nee(x, y).add({v, 0.5f, float(i)});
                    film.bsdf(x, y).add({float(k), v, 0.25f});
                }
            }
}

TEST(PixelRect, SizesAndContainment) {
    const PixelRect r{16, 32, 45, 38};
    EXPECT_EQ(r.width(), 29);
    EXPECT_EQ(r.height(), 6);
    EXPECT_EQ(r.pixel_count(), 29u * 6u);
    EXPECT_FALSE(r.empty());
    EXPECT_TRUE((PixelRect{3, 3, 3, 9}).empty());
    EXPECT_EQ((PixelRect{5, 5, 2, 9}).pixel_count(), 0u);
    EXPECT_TRUE(r.contains(PixelRect{16, 32, 20, 38}));
    EXPECT_TRUE(r.contains(r));
    EXPECT_FALSE(r.contains(PixelRect{15, 32, 20, 38}));
    EXPECT_FALSE(r.contains(PixelRect{16, 32, 46, 38}));
}

TEST(FilmWindow, AddressesImagePixels) {
    Film full(7, 5, false);
    EXPECT_EQ(full.window(), (PixelRect{0, 0, 7, 5}));
    EXPECT_EQ(full.x0(), 0);
    Film w(PixelRect{16, 32, 21, 35}, true);
    EXPECT_EQ(w.x0(), 16);
    EXPECT_EQ(w.y0(), 32);
    EXPECT_EQ(w.width(), 5);
    EXPECT_EQ(w.height(), 3);
    EXPECT_TRUE(w.has_technique_aovs());
    w.pixel(16, 32).add({1, 2, 3});
    w.pixel(20, 34).add({4, 5, 6});
    EXPECT_EQ(w.pixel(16, 32).count, 1u);
    EXPECT_EQ(w.pixel(20, 34).mean, (Rgb{4, 5, 6}));
    EXPECT_EQ(w.pixel(17, 32).count, 0u);
    // Negative controls: no pixels, or a window reaching left of or above the image.
    EXPECT_THROW(Film(PixelRect{4, 4, 4, 8}, false), std::invalid_argument);
    EXPECT_THROW(Film(PixelRect{-1, 0, 4, 8}, false), std::invalid_argument);
    EXPECT_THROW(Film(0, 3, false), std::invalid_argument);
}

TEST(FilmWindow, MergeWindowAddsOnlyItsPixels) {
    Film full(9, 7, true);
    fill(full, 2, 0);
    const Film before = full;
    Film part(PixelRect{3, 2, 9, 7}, true);  // touches the right and bottom edges
    fill(part, 3, 1);
    full.merge_window(part);
    for (int y = 0; y < 7; ++y)
        for (int x = 0; x < 9; ++x) {
            if (!part.window().contains(PixelRect{x, y, x + 1, y + 1})) {
                EXPECT_TRUE(same_bits(full.pixel(x, y), before.pixel(x, y))) << x << "," << y;
                continue;
            }
            // The same Chan update that merging whole films does, pixel by pixel.
            PixelStats p = before.pixel(x, y), n = before.nee(x, y), b = before.bsdf(x, y);
            p.merge(part.pixel(x, y)), n.merge(part.nee(x, y)), b.merge(part.bsdf(x, y));
            EXPECT_EQ(full.pixel(x, y).count, 5u);
            EXPECT_TRUE(same_bits(full.pixel(x, y), p)) << x << "," << y;
            EXPECT_TRUE(same_bits(full.nee(x, y), n)) << x << "," << y;
            EXPECT_TRUE(same_bits(full.bsdf(x, y), b)) << x << "," << y;
        }
    // A window film takes a smaller window inside it too.
    Film big(PixelRect{16, 16, 48, 32}, false), small(PixelRect{32, 16, 48, 20}, false);
    fill(small, 1, 2);
    big.merge_window(small);
    EXPECT_EQ(big.pixel(40, 17).count, 1u);
    EXPECT_EQ(big.pixel(20, 17).count, 0u);
}

TEST(FilmWindow, MergeWindowRefusesWhatDoesNotFit) {
    Film full(9, 7, false);
    const std::string outside = error_of<std::invalid_argument>([&] {
        full.merge_window(Film(PixelRect{3, 2, 10, 7}, false));
    });
    EXPECT_NE(outside.find("does not lie inside"), std::string::npos) << outside;
    EXPECT_THROW(full.merge_window(Film(PixelRect{0, 6, 4, 8}, false)), std::invalid_argument);
    Film window(PixelRect{16, 16, 32, 32}, false);
    EXPECT_THROW(window.merge_window(Film(PixelRect{0, 0, 16, 16}, false)), std::invalid_argument);
    EXPECT_THROW(full.merge_window(Film()), std::invalid_argument);
    const std::string aovs = error_of<std::invalid_argument>([&] {
        full.merge_window(Film(PixelRect{0, 0, 4, 4}, true));
    });
    EXPECT_NE(aovs.find("technique AOVs"), std::string::npos) << aovs;
    Film with_aovs(9, 7, true);
    EXPECT_THROW(with_aovs.merge_window(Film(PixelRect{0, 0, 4, 4}, false)), std::invalid_argument);
    // Nothing was merged by the refused calls.
    EXPECT_EQ(full.pixel(3, 2).count, 0u);
}

TEST(FilmBytes, RoundTripIsExact) {
    for (const bool aovs : {false, true}) {
        SCOPED_TRACE(aovs);
        Film film(PixelRect{32, 16, 45, 38}, aovs);
        fill(film, 4, 3);
        const std::string bytes = encode_film(film, 4, 45, 38);
        EXPECT_EQ(bytes.size(), 48u + (aovs ? 3u : 1u) * 13u * 22u * sizeof(PixelStats));
        const FilmCheckpoint c = decode_film(bytes);
        EXPECT_EQ(c.spp_done, 4u);
        EXPECT_EQ(c.image_width, 45);
        EXPECT_EQ(c.image_height, 38);
        ASSERT_EQ(c.film.window(), film.window());
        ASSERT_EQ(c.film.has_technique_aovs(), aovs);
        for (int y = 16; y < 38; ++y)
            for (int x = 32; x < 45; ++x) {
                ASSERT_TRUE(same_bits(c.film.pixel(x, y), film.pixel(x, y))) << x << "," << y;
                if (aovs) {
                    ASSERT_TRUE(same_bits(c.film.nee(x, y), film.nee(x, y)));
                    ASSERT_TRUE(same_bits(c.film.bsdf(x, y), film.bsdf(x, y)));
                }
            }
        EXPECT_EQ(encode_film(c.film, c.spp_done, c.image_width, c.image_height), bytes);
    }
    EXPECT_THROW(encode_film(Film(PixelRect{32, 16, 45, 38}, false), 0, 44, 38),
                 std::invalid_argument);
}

TEST(FilmBytes, RefusesTruncatedForeignAndInconsistentBytes) {
    Film film(PixelRect{16, 0, 32, 8}, true);
    fill(film, 2, 0);
    const std::string good = encode_film(film, 2, 40, 8);
    ASSERT_NO_THROW(decode_film(good));
    const auto message = [](std::string bytes) {
        return error_of<std::runtime_error>([&] { decode_film(bytes); });
    };
    const auto expect_says = [](const std::string& msg, const char* what) {
        EXPECT_NE(msg.find(what), std::string::npos) << msg;
    };
    // The header's fields, at their offsets in the 48-byte header.
    const auto with_int = [&](size_t offset, int32_t v) {
        std::string b = good;
        std::memcpy(b.data() + offset, &v, sizeof v);
        return b;
    };
    expect_says(message(""), "truncated");
    expect_says(message(good.substr(0, 47)), "truncated");
    expect_says(message(good.substr(0, good.size() - 1)), "truncated");
    expect_says(message(good.substr(0, 48)), "truncated");
    std::string foreign = good;
    foreign[0] = 'M';
    expect_says(message(foreign), "magic");
    expect_says(message(with_int(8, 1)), "version 1");
    expect_says(message(with_int(8, 3)), "version 3");
    expect_says(message(with_int(12, 31)), "inconsistent sizes");   // image narrower than x1
    expect_says(message(with_int(20, -16)), "inconsistent sizes");  // window x0 < 0
    expect_says(message(with_int(28, 0)), "inconsistent sizes");    // window width 0
    expect_says(message(with_int(28, 24)), "truncated");  // a wider window than the bytes hold
    expect_says(message(with_int(32, 0x7fffffff)), "inconsistent sizes");
    expect_says(message(with_int(36, 2)), "AOV flag");
    expect_says(message(with_int(36, 0)), "inconsistent sizes");  // bytes after the pixels
    expect_says(message(good + "x"), "inconsistent sizes");
    expect_says(message(with_int(40, 1)), "more than spp_done");
}

TEST(FilmBytes, FilesHoldWholeImages) {
    const auto path = test::output_dir() / "film_window_whole.film";
    Film film(6, 4, false);
    fill(film, 3, 0);
    save_film(path, film, 3);
    const auto loaded = load_film(path, 6, 4, false);
    ASSERT_TRUE(loaded);
    EXPECT_EQ(loaded->image_width, 6);
    EXPECT_TRUE(same_bits(loaded->film.pixel(5, 3), film.pixel(5, 3)));
    // A window is not a checkpoint: save_film refuses it, and load_film a file holding one.
    EXPECT_THROW(save_film(path, Film(PixelRect{2, 0, 6, 4}, false), 0), std::invalid_argument);
    const std::string window = encode_film(Film(PixelRect{0, 0, 6, 2}, false), 0, 6, 4);
    std::ofstream(path, std::ios::binary | std::ios::trunc) << window;
    EXPECT_FALSE(load_film(path, 6, 4, false));
    EXPECT_FALSE(load_film(path, 6, 2, false));
}

}  // namespace
}  // namespace mist
