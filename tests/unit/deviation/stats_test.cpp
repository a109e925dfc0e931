// Series statistics against hand-computed values and the paper's own Table 1.
#include <gtest/gtest.h>

#include <cmath>

#include "trident/deviation/deviation.hpp"

namespace dv = trident::deviation;

TEST(Stats, HandComputedValues) {
    const auto s = dv::stats({1.0, 2.0, 3.0, 4.0});
    EXPECT_EQ(s.n, 4);
    EXPECT_DOUBLE_EQ(s.mean, 2.5);
    EXPECT_NEAR(s.std, std::sqrt(5.0 / 3.0), 1e-12);     // sum of squares 5, n - 1 = 3
    EXPECT_NEAR(s.population_std, std::sqrt(1.25), 1e-12);  // 5 / 4
    EXPECT_DOUBLE_EQ(s.max, 4.0);
    const auto signed_values = dv::stats({-3.0, 1.0, 2.0});
    EXPECT_DOUBLE_EQ(signed_values.max, -3.0);  // the worst keeps its sign
    EXPECT_DOUBLE_EQ(signed_values.mean, 0.0);
    const auto one = dv::stats({0.7});
    EXPECT_EQ(one.n, 1);
    EXPECT_DOUBLE_EQ(one.std, 0.0);
    EXPECT_DOUBLE_EQ(one.max, 0.7);
    EXPECT_EQ(dv::stats({}).n, 0);
}

TEST(Stats, SummarizeMapsEachComponent) {
    dv::Deviation a{0.5, 0.8, 2.0, -0.3, 0.4, 0.7};
    dv::Deviation b{0.7, 1.2, 1.0, 0.5, 0.6, 1.1};
    const auto s = dv::summarize({a, b});
    EXPECT_DOUBLE_EQ(s.entry.mean, 0.6);
    EXPECT_DOUBLE_EQ(s.exit.mean, 1.0);
    EXPECT_DOUBLE_EQ(s.angle.mean, 1.5);
    EXPECT_NEAR(s.depth.mean, 0.1, 1e-15);
    EXPECT_DOUBLE_EQ(s.depth.max, 0.5);
    EXPECT_DOUBLE_EQ(s.lateral_exit.max, 1.1);
    EXPECT_NEAR(s.angle.std, std::sqrt(0.5), 1e-12);
    EXPECT_EQ(s.entry.n, 2);
}

TEST(Stats, PaperTable1StdIsThePopulationStd) {
    // The ten groups of the paper's Table 1 and its printed Mean / Std rows.
    const std::vector<double> entry{0.459, 0.561, 0.825, 0.149, 0.731, 0.614, 0.760, 0.312, 0.432, 0.682};
    const std::vector<double> exit{0.734, 1.070, 1.447, 0.561, 0.578, 0.813, 1.404, 0.803, 0.859, 0.514};
    const std::vector<double> angle{1.58, 2.91, 3.56, 2.36, 0.88, 1.14, 3.68, 2.81, 2.45, 0.96};
    const auto e = dv::stats(entry), x = dv::stats(exit), a = dv::stats(angle);
    EXPECT_NEAR(e.mean, 0.553, 0.0006);
    EXPECT_NEAR(x.mean, 0.878, 0.0006);
    EXPECT_NEAR(a.mean, 2.23, 0.006);
    EXPECT_NEAR(e.population_std, 0.203, 0.0006);
    EXPECT_NEAR(x.population_std, 0.315, 0.0006);
    EXPECT_NEAR(a.population_std, 0.989, 0.0006);
    // The sample std (n - 1) does not reproduce the printed row.
    EXPECT_GT(e.std - 0.203, 0.01);
    EXPECT_GT(x.std - 0.315, 0.01);
    EXPECT_GT(a.std - 0.989, 0.05);
    // The reference row carries the printed figures.
    const auto paper = dv::referenceRows().front();
    EXPECT_NEAR(paper.entry_mean, e.mean, 0.0006);
    EXPECT_NEAR(paper.exit_std, x.population_std, 0.0006);
    EXPECT_NEAR(paper.angle_std, a.population_std, 0.0006);
}
