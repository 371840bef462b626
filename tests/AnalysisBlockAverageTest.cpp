// Block averages: pooled ratios and the standard error of block estimates, counted by hand;
// blocking errors against the exact variance of the mean of AR(1) noise.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

#include "analysis/BlockAverage.hpp"

#include "SyntheticSeries.hpp"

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

TEST(AnalysisBlockAverage, BlockingLevelsAreSumsOfPairsByHand) {
  // Eight frames of one channel: levels of 8, 4 and 2 blocks with minBlocks 2.
  BlockAverage ba(1);
  for (double v : {1.0, 3.0, 5.0, 7.0, 2.0, 2.0, 4.0, 4.0})
    ba.add(std::vector<double>{v});
  const BlockingSums s = ba.blocking(2);
  ASSERT_EQ(s.levels.size(), 3u);
  EXPECT_EQ(s.levels[1].size(), 4u);
  EXPECT_DOUBLE_EQ(s.levels[1][1][0], 12.0);
  EXPECT_DOUBLE_EQ(s.levels[2][0][0], 16.0);
  EXPECT_DOUBLE_EQ(s.all[0], 28.0);
}

TEST(AnalysisBlockAverage, FixedBlocksAreTakenAsIndependentByHand) {
  // chute analyze --blocks 4 on eight frames: blocks of two, estimates 2, 6, 2, 4 about 3.5.
  BlockAverage ba(2);
  for (double v : {1.0, 3.0, 5.0, 7.0, 2.0, 2.0, 4.0, 4.0})
    ba.add(std::vector<double>{1.0, v});
  const auto mean = [](std::span<const double> v) { return v[1] / v[0]; };
  const Estimate e = ba.errorSums(4).estimate(mean);
  EXPECT_DOUBLE_EQ(e.value, 3.5);
  EXPECT_NEAR(e.error, std::sqrt(11.0 / 4.0 / 3.0), 1e-14);
}

TEST(AnalysisBlockAverage, LeesRuleTakesTheFirstLevelPastTheCorrelationByHand) {
  // 0, 0, 1, 1 repeated four times: single frames scatter (error sqrt(1/60)), pairs alternate
  // 0, 1 (error sqrt(1/28)), blocks of four are all 1/2 (error 0). Lee's rule, B^3 > 2 N
  // (e_B / e_1)^4 with N = 16: 1 > 32 fails, 8 > 32 (sqrt(60/28))^4 = 147 fails, 64 > 0 holds.
  BlockAverage ba(2);
  for (int r = 0; r < 4; ++r)
    for (double v : {0.0, 0.0, 1.0, 1.0})
      ba.add(std::vector<double>{1.0, v});
  const auto mean = [](std::span<const double> v) { return v[1] / v[0]; };
  const BlockingSums s = ba.blocking(2);
  ASSERT_EQ(s.levels.size(), 4u); // 16, 8, 4 and 2 blocks
  EXPECT_EQ(s.estimate(mean).error, 0.0);
  EXPECT_NEAR(ba.errorSums(16).estimate(mean).error, std::sqrt(1.0 / 60.0), 1e-15);
  EXPECT_NEAR(ba.errorSums(8).estimate(mean).error, std::sqrt(1.0 / 28.0), 1e-15);
}

TEST(AnalysisBlockAverage, ThreeConfigurationsGiveTheirOwnSpread) {
  BlockAverage three(2);
  for (double v : {1.0, 3.0, 2.0})
    three.add(std::vector<double>{v, 1.0});
  const Estimate e =
      three.blocking().estimate([](std::span<const double> v) { return v[0] / v[1]; });
  EXPECT_DOUBLE_EQ(e.value, 2.0);
  // One level of three frames; no level meets the rule, and three samples show no correlation
  // (g = 1): the spread over the frames, sqrt(2 / 3 / 2).
  EXPECT_NEAR(e.error, std::sqrt(2.0 / 3.0 / 2.0), 1e-14);
}

namespace {
// Mean over draws of (estimated error)^2 / exact variance of the mean, for AR(1) series of n
// frames (count 1, value x) at lag-1 autocorrelation rho; and how often mean +- 2 errors covers
// the true mean 0.
struct Coverage {
  double ratio = 0, single = 0;
  int covered = 0;
};
Coverage ar1Blocking(test::Normal& normal, std::size_t n, double rho, int draws) {
  const auto ratio = [](std::span<const double> v) { return v[1] / v[0]; };
  const double exact = test::ar1MeanVariance(rho, 1.0, static_cast<double>(n));
  Coverage c;
  for (int d = 0; d < draws; ++d) {
    BlockAverage ba(2);
    double mean = 0;
    for (double x : test::ar1(normal, n, rho, 1.0)) {
      ba.add(std::vector<double>{1.0, x});
      mean += x / static_cast<double>(n);
    }
    const Estimate e = ba.blocking().estimate(ratio);
    const Estimate frames = ba.errorSums(n).estimate(ratio);
    c.ratio += e.error * e.error / exact / draws;
    c.single += frames.error * frames.error / exact / draws;
    c.covered += std::fabs(mean) < 2 * e.error;
  }
  return c;
}
} // namespace

TEST(AnalysisBlockAverage, BlockingErrorsOfAr1RatiosMatchTheExactVarianceOfTheMean) {
  // Frames of (count 1, value x) with x AR(1): the ratio of pooled sums is the mean of x, whose
  // variance is known exactly. Taking the frames as independent underestimates it by about
  // (1 - rho) / (1 + rho); blocking must not.
  test::Normal normal(4101);
  for (double rho : {0.3, 0.9, 0.98}) {
    const int draws = 100;
    const Coverage c = ar1Blocking(normal, std::size_t{1} << 14, rho, draws);
    std::cout << "[ blocking sums, AR(1), 2^14 frames ] rho " << rho
              << ": var(mean) estimate/exact " << c.ratio << ", frames as independent/exact "
              << c.single << ", coverage of 2 errors " << c.covered / double(draws) << "\n";
    EXPECT_NEAR(c.ratio, 1.0, 0.12) << "rho " << rho;
    EXPECT_GE(c.covered, 88) << "rho " << rho;
    EXPECT_LT(c.single, 1.2 * (1 - rho) / (1 + rho))
        << "the naive error is low by (1 - rho)/(1 + rho)";
  }
}

TEST(AnalysisBlockAverage, AnAverageShorterThanItsBlocksNeedFallsBackOnTheCorrelationTime) {
  // The flowing rows' regime: 1000 configurations of a quantity correlated over about 200 of
  // them (KE: g = 120-350 in the full run). Blocks with at least 8 of them hold 64 at most, too
  // short for a plateau, so blocking alone would give about a third of the variance; the
  // statistical inefficiency of single configurations recovers most of it.
  test::Normal normal(4102);
  const int draws = 200;
  for (double rho : {0.9, 0.99}) {
    const Coverage c = ar1Blocking(normal, 1000, rho, draws);
    std::cout << "[ blocking sums, AR(1), 1000 frames ] rho " << rho
              << ": var(mean) estimate/exact " << c.ratio << ", coverage of 2 errors "
              << c.covered / double(draws) << "\n";
    EXPECT_GT(c.ratio, rho > 0.95 ? 0.55 : 0.85) << "rho " << rho;
    EXPECT_LT(c.ratio, 1.3) << "rho " << rho;
  }
}
