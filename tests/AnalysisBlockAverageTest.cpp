// Block averages: pooled ratios and the standard error of block estimates, counted by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/BlockAverage.hpp"

using namespace chute;

TEST(AnalysisBlockAverage, ErrorIsTheSpreadOfBlockEstimates) {
  // Eight frames of (sum, count); four blocks of two frames give estimates 2, 6, 2, 4.
  BlockAverage ba(2);
  const double x[8] = {1, 3, 5, 7, 2, 2, 4, 4};
  for (double v : x)
    ba.add(std::vector<double>{v, 1.0});
  const PooledSums ps = ba.pooled(4);
  const Estimate e = ps.estimate([](std::span<const double> v) { return v[0] / v[1]; });
  EXPECT_DOUBLE_EQ(e.value, 3.5);
  // Block estimates 2, 6, 2, 4 around 3.5: sqrt(((1.5^2 + 2.5^2 + 1.5^2 + 0.5^2) / 4) / 3).
  EXPECT_NEAR(e.error, std::sqrt((2.25 + 6.25 + 2.25 + 0.25) / 4.0 / 3.0), 1e-14);
}

TEST(AnalysisBlockAverage, RatiosArePooledAndUnevenFramesSplitIntoBlocks) {
  // A ratio of sums weights each frame by its count: (1 + 9) / (1 + 3) = 2.5, not (1 + 3) / 2.
  BlockAverage ba(2);
  ba.add(std::vector<double>{1.0, 1.0});
  ba.add(std::vector<double>{9.0, 3.0});
  ba.add(std::vector<double>{4.0, 2.0});
  const PooledSums one = ba.pooled(1);
  const Estimate e = one.estimate([](std::span<const double> v) { return v[0] / v[1]; });
  EXPECT_DOUBLE_EQ(e.value, 14.0 / 6.0);
  EXPECT_TRUE(std::isnan(e.error)) << "one block: no error";
  // Ten blocks requested, three frames: three blocks of one frame, estimates 1, 3, 2.
  const PooledSums three = ba.pooled(10);
  EXPECT_EQ(three.blocks.size(), 3u);
  const Estimate f = three.estimate([](std::span<const double> v) { return v[0] / v[1]; });
  EXPECT_NEAR(f.error, std::sqrt((1.0 + 1.0 + 0.0) / 3.0 / 2.0), 1e-14);
  // Blocks where the estimate is undefined are left out of the spread.
  BlockAverage gaps(2);
  for (double d : {1.0, 0.0, 1.0, 1.0})
    gaps.add(std::vector<double>{2.0 * d, d});
  const Estimate g = gaps.pooled(4).estimate([](std::span<const double> v) { return v[0] / v[1]; });
  EXPECT_DOUBLE_EQ(g.value, 2.0);
  EXPECT_DOUBLE_EQ(g.error, 0.0);
}

TEST(AnalysisBlockAverage, ASpreadFarBelowTheValueKeepsItsDigits) {
  // Block estimates 0.6 + (0, 1, 2, 3) 1e-10, as of phi in a pile at rest: the error is
  // 1e-10 sqrt(5 / 4 / 3) (the spread of 0, 1, 2, 3 about 1.5), which a sum of squares of
  // numbers near 0.36 would lose to cancellation.
  BlockAverage ba(1);
  for (int k = 0; k < 4; ++k)
    ba.add(std::vector<double>{0.6 + 1e-10 * k});
  const Estimate e = ba.pooled(4).estimate([](std::span<const double> v) { return v[0]; });
  EXPECT_NEAR(e.error, 1e-10 * std::sqrt(5.0 / 4.0 / 3.0), 1e-15);
}
