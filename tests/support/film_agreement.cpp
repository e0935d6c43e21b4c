#include "tests/support/film_agreement.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <vector>

namespace mist::test {

void expect_films_agree(const Film& image, const Film& reference, const std::string& what,
                        FilmLayer layer) {
    const EstimateImage img = estimate_from_film(image, layer);
    const EstimateImage ref = estimate_from_film(reference, layer);
    const ZTestResult blocks = z_test(block_average(img, 4), block_average(ref, 4));
    const int all = std::max(img.width, img.height);
    const ZTestResult whole = z_test(block_average(img, all), block_average(ref, all));
    std::printf("%s: blocks %s\nwhole image %s\n", what.c_str(), blocks.summary().c_str(),
                whole.summary().c_str());
    EXPECT_GE(blocks.pass_fraction(), 0.9975) << what;
    EXPECT_EQ(whole.passed, whole.tested) << what;
}

double median_variance_of_mean(const Film& film) {
    std::vector<double> v;
    for (int y = 0; y < film.height(); ++y)
        for (int x = 0; x < film.width(); ++x) {
            const Rgb p = film.pixel(x, y).variance_of_mean();
            v.push_back(double(p[0]) + double(p[1]) + double(p[2]));
        }
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
}

}  // namespace mist::test
