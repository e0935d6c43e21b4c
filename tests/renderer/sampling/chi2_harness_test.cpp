// Fast checks of the chi-square harness's arithmetic (tests/support/chi2.h): the p-value against
// closed forms, the Šidák level and the pooling rule. That the whole test rejects wrong pdfs is
// shown in warp_stat_test.cpp (Chi2.Rejects*).
#include "tests/support/chi2.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace mist::test {
namespace {

TEST(Chi2, SurvivalFunctionMatchesClosedForms) {
    for (double x : {0.0, 0.01, 0.5, 1.0, 2.0, 5.0, 10.0, 30.0, 100.0}) {
        // dof 2: exp(-x/2). dof 1: erfc(sqrt(x/2)). dof 4: exp(-x/2) (1 + x/2).
        EXPECT_NEAR(chi2_survival(x, 2), std::exp(-x / 2), 1e-12 + 1e-10 * std::exp(-x / 2)) << x;
        EXPECT_NEAR(chi2_survival(x, 1), std::erfc(std::sqrt(x / 2)),
                    1e-12 + 1e-9 * std::erfc(std::sqrt(x / 2)))
            << x;
        EXPECT_NEAR(chi2_survival(x, 4), std::exp(-x / 2) * (1 + x / 2), 1e-12) << x;
    }
    // Tabulated quantiles (upper 1% points): dof 10 -> 23.209, dof 100 -> 135.807,
    // dof 1000 -> 1106.969.
    EXPECT_NEAR(chi2_survival(23.209, 10), 0.01, 1e-5);
    EXPECT_NEAR(chi2_survival(135.807, 100), 0.01, 1e-5);
    EXPECT_NEAR(chi2_survival(1106.969, 1000), 0.01, 1e-5);
    // Median of chi-square(k) is about k (1 - 2/(9k))^3.
    const double k = 5000;
    EXPECT_NEAR(chi2_survival(k * std::pow(1 - 2 / (9 * k), 3), k), 0.5, 1e-3);
    EXPECT_EQ(chi2_survival(1e6, 10), 0.0);
    EXPECT_EQ(chi2_survival(0, 10), 1.0);
}

TEST(Chi2, RegularizedGammaQIsMonotoneAndBounded) {
    for (double a : {0.5, 1.0, 7.5, 60.0, 2500.0}) {
        double prev = 1.0;
        for (double x = 0; x < 4 * a + 40; x += (a + 10) / 50) {
            const double q = regularized_gamma_q(a, x);
            EXPECT_GE(q, 0.0);
            EXPECT_LE(q, prev + 1e-12) << "a " << a << " x " << x;
            prev = q;
        }
    }
}

TEST(Chi2, SidakSignificance) {
    EXPECT_NEAR(sidak_significance(0.01, 1), 0.01, 1e-15);
    for (int n : {2, 10, 64, 1000}) {
        const double a = sidak_significance(0.01, n);
        EXPECT_NEAR(1 - std::pow(1 - a, n), 0.01, 1e-12) << n;
        EXPECT_LT(a, 0.01 / n * 1.01);
    }
}

TEST(Chi2, PoolsCategoriesExpectingFewerThanFive) {
    // Three big categories and four small ones (2 + 1 + 1.5 + 0.5 = 5 pooled into one).
    const std::vector<double> expected = {100, 200, 300, 2, 1, 1.5, 0.5};
    const std::vector<double> observed = {110, 190, 300, 4, 0, 2, 1};
    const Chi2Statistic s = chi2_statistic(observed, expected);
    EXPECT_EQ(s.pooled, 4);
    EXPECT_EQ(s.dof, 3);  // 4 categories - 1
    const double want = 100.0 / 100 + 100.0 / 200 + 0 + (7.0 - 5.0) * (7.0 - 5.0) / 5.0;
    EXPECT_NEAR(s.statistic, want, 1e-12);
    EXPECT_NEAR(s.p_value, chi2_survival(want, 3), 1e-15);
}

TEST(Chi2, KeepsPoolingUntilThePoolExpectsFive) {
    // The pool of {1, 2} expects 3 < 5, so the next smallest category (10) joins it.
    const std::vector<double> expected = {1, 2, 10, 50};
    const std::vector<double> observed = {0, 3, 12, 48};
    const Chi2Statistic s = chi2_statistic(observed, expected);
    EXPECT_EQ(s.pooled, 3);
    EXPECT_EQ(s.dof, 1);
    EXPECT_NEAR(s.statistic, 4.0 / 50 + (15.0 - 13.0) * (15.0 - 13.0) / 13.0, 1e-12);
}

TEST(Chi2, SamplesInEmptyCategoryGoToThePool) {
    // Expected 0 with observations: pooled with the smallest categories until the pool expects
    // at least 5 (the sphere test itself fails at once on samples where pdf(wi) == 0).
    const Chi2Statistic s = chi2_statistic({5, 100, 100}, {0, 100, 100});
    EXPECT_EQ(s.pooled, 2);
    EXPECT_EQ(s.dof, 1);
    EXPECT_NEAR(s.statistic, 25.0 / 100.0, 1e-12);
    // Nothing but an empty category: an infinite statistic, rejected.
    const Chi2Statistic t = chi2_statistic({5, 0}, {0, 0});
    EXPECT_TRUE(std::isinf(t.statistic));
    EXPECT_EQ(t.p_value, 0.0);
}

TEST(Chi2, SkipsCategoriesThatAreEmptyOnBothSides) {
    const Chi2Statistic s = chi2_statistic({0, 50, 50, 0}, {0, 50, 50, 0});
    EXPECT_EQ(s.dof, 1);
    EXPECT_EQ(s.pooled, 0);
    EXPECT_EQ(s.statistic, 0.0);
    EXPECT_NEAR(s.p_value, 1.0, 1e-12);
}

}  // namespace
}  // namespace mist::test
