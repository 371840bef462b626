// Time-series statistics against what is known independently: closed forms for AR(1), hand sums,
// chi^2 tables, and series with a transient of known length.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <numbers>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "analysis/TimeSeriesStatistics.hpp"

#include "SyntheticSeries.hpp"

using namespace chute;

namespace {

using test::ar1;
using test::ar1MeanVariance;
using test::Normal;

} // namespace

TEST(TimeSeriesStatistics, AutocorrelationOfAnAlternatingSeriesByHand) {
  // Mean 0, variance 1: C(1) = -1 (3 pairs, each -1), C(2) = +1, C(3) = -1.
  const std::vector<double> x = {1, -1, 1, -1};
  const std::vector<double> c = autocorrelation(x, 10);
  ASSERT_EQ(c.size(), 4u);
  EXPECT_DOUBLE_EQ(c[0], 1);
  EXPECT_DOUBLE_EQ(c[1], -1);
  EXPECT_DOUBLE_EQ(c[2], 1);
  EXPECT_DOUBLE_EQ(c[3], -1);
  EXPECT_TRUE(autocorrelation(std::vector<double>{2, 2, 2}, 2).empty()) << "constant: no C(t)";
  EXPECT_EQ(statisticalInefficiency(std::vector<double>{2, 2, 2}).g, 1);
}

TEST(TimeSeriesStatistics, InefficiencyOfAr1MatchesTheClosedForm) {
  // g = (1 + rho) / (1 - rho) for AR(1); the mean over 200 series of 8192 samples each.
  Normal normal(3201);
  for (double rho : {0.3, 0.6, 0.9}) {
    const double exact = (1 + rho) / (1 - rho);
    for (AcfWindow w : {AcfWindow::FirstNegative, AcfWindow::Sokal}) {
      double sum = 0;
      const int draws = 200;
      for (int d = 0; d < draws; ++d)
        sum += statisticalInefficiency(ar1(normal, 8192, rho, 1.0), {.window = w}).g;
      const double mean = sum / draws;
      std::cout << "[ g of AR(1) ] rho " << rho
                << (w == AcfWindow::Sokal ? " Sokal c=5" : " first negative") << ": mean g " << mean
                << " against " << exact << "\n";
      // The first-negative window stops only once the noise in C(t) turns negative, so it sums
      // the positive noise before that: some 5% high at rho = 0.9 over 8192 samples.
      EXPECT_NEAR(mean / exact, 1.0, w == AcfWindow::Sokal ? 0.03 : 0.07) << "rho " << rho;
    }
  }
}

TEST(TimeSeriesStatistics, WhiteNoiseHasAnInefficiencyNearOne) {
  Normal normal(3202);
  double sum = 0, most = 0;
  const int draws = 200;
  for (int d = 0; d < draws; ++d) {
    const double g = statisticalInefficiency(ar1(normal, 4096, 0.0, 1.0)).g;
    sum += g;
    most = std::max(most, g);
  }
  std::cout << "[ g of white noise ] mean " << sum / draws << ", largest " << most << "\n";
  EXPECT_LT(sum / draws, 1.05);
  EXPECT_LT(most, 1.25);
}

TEST(TimeSeriesStatistics, TheHorizonGivesTheVarianceOfAShorterMean) {
  // g of a mean of H = 20 samples of AR(1) at rho = 0.9 is 11.1, not 19: the closed form of
  // ar1MeanVariance times H / sd^2. Estimated from long series, it must agree.
  Normal normal(3203);
  const double rho = 0.9, h = 20;
  const double exact = ar1MeanVariance(rho, 1.0, h) * h;
  double sum = 0;
  const int draws = 200;
  for (int d = 0; d < draws; ++d)
    sum += statisticalInefficiency(ar1(normal, 8192, rho, 1.0), {.horizon = 20}).gHorizon;
  EXPECT_NEAR(sum / draws / exact, 1.0, 0.05) << "exact " << exact;
}

TEST(TimeSeriesStatistics, ChiSquareQuantilesMatchTheTables) {
  EXPECT_NEAR(chiSquareQuantile(0.95, 1), 3.8415, 1e-3);
  EXPECT_NEAR(chiSquareQuantile(0.99, 1), 6.6349, 1e-3);
  EXPECT_NEAR(chiSquareQuantile(0.99, 2), 9.2103, 1e-3);
  EXPECT_NEAR(chiSquareQuantile(0.99, 10), 23.2093, 1e-3);
  EXPECT_NEAR(chiSquareQuantile(0.99, 30), 50.8922, 1e-3);
}

TEST(TimeSeriesStatistics, BlockingErrorOfAr1MatchesTheExactVarianceOfTheMean) {
  // 2^14 samples: the blocking estimate of var(mean), averaged over draws, against the exact one;
  // and mean +- 2 errors covering the true mean (0) in about 95% of draws. Jonsson's rule is
  // printed beside the default: it stops at shorter blocks and is held to a looser bound.
  Normal normal(3204);
  const std::size_t n = 1 << 14;
  for (double rho : {0.3, 0.6, 0.9}) {
    const double exact = ar1MeanVariance(rho, 1.0, static_cast<double>(n));
    for (BlockingRule rule : {BlockingRule::MinimumError, BlockingRule::Jonsson}) {
      double ratio = 0, naive = 0, levels = 0;
      int covered = 0, plateaus = 0;
      const int draws = 200;
      for (int d = 0; d < draws; ++d) {
        const std::vector<double> x = ar1(normal, n, rho, 1.0);
        const BlockingResult b = blockingError(x, rule);
        ratio += b.error * b.error / exact / draws;
        naive += b.errors[0] * b.errors[0] / exact / draws;
        levels += static_cast<double>(b.level) / draws;
        plateaus += b.plateau;
        double mean = 0;
        for (double v : x)
          mean += v / static_cast<double>(n);
        covered += std::fabs(mean) < 2 * b.error;
      }
      const bool lee = rule == BlockingRule::MinimumError;
      std::cout << "[ blocking, AR(1) ] rho " << rho << (lee ? " minimum-error" : " Jonsson")
                << ": var(mean) blocking/exact " << ratio << " (level 0: " << naive
                << "), mean level " << levels << ", coverage of 2 errors "
                << covered / double(draws) << "\n";
      EXPECT_NEAR(ratio, 1.0, lee ? 0.1 : 0.25) << "rho " << rho;
      EXPECT_GE(covered, (lee ? 0.9 : 0.85) * draws) << "rho " << rho;
      EXPECT_EQ(plateaus, draws) << "every draw long enough for a plateau";
    }
  }
}

TEST(TimeSeriesStatistics, BlockingOfAShortSeriesSaysItFoundNoPlateau) {
  // 64 samples of rho = 0.99 (tau_int ~ 100): no level with 8 blocks is long enough.
  Normal normal(3208);
  const BlockingResult b = blockingError(ar1(normal, 64, 0.99, 1.0));
  EXPECT_FALSE(b.plateau);
  EXPECT_EQ(b.level, 3u) << "the highest level with 8 blocks";
}

TEST(TimeSeriesStatistics, BlockingOfIndependentSamplesStaysAtTheFirstLevels) {
  // Uncorrelated. Jonsson's test: level 0, whose error is the naive s / sqrt(N), except in about
  // its alpha = 1% of draws. The minimum-error rule: B^3 > 2 N at least, level 7 for N = 4096
  // (B = 128 > 20.2), which differs from the naive error by noise only.
  Normal normal(3205);
  int first = 0;
  const int draws = 200;
  for (int d = 0; d < draws; ++d)
    first += blockingError(ar1(normal, 4096, 0.0, 1.0), BlockingRule::Jonsson).level == 0;
  EXPECT_GE(first, 0.95 * draws);
  const BlockingResult lee = blockingError(ar1(normal, 4096, 0.0, 1.0));
  EXPECT_LE(lee.level, 7u);
  EXPECT_NEAR(lee.error / lee.errors[0], 1.0, 0.3);
  EXPECT_TRUE(std::isnan(blockingError(std::vector<double>{1, 2, 3}).error));
}

TEST(TimeSeriesStatistics, MeanWithErrorCoversTheTrueMean) {
  Normal normal(3206);
  int covered = 0;
  const int draws = 1000;
  for (int d = 0; d < draws; ++d) {
    const MeanWithError m = meanWithError(ar1(normal, 2000, 0.6, 1.0, 5.0));
    covered += std::fabs(m.mean - 5.0) < 2 * m.error;
  }
  std::cout << "[ mean with error ] AR(1) rho 0.6, N 2000: 2-error coverage "
            << covered / double(draws) << "\n";
  EXPECT_GE(covered, 0.92 * draws);
}

TEST(TimeSeriesStatistics, HorizonMeanErrorByHand) {
  // x = 1, 2, 3, 4, 5, deviations -2 .. 2, variance (over N) 2. The lag-t covariance over its
  // N - t pairs: 4/4, -1/3, -4/2, so C = 1/2, -1/6, -1; the first three lags are summed whatever
  // their sign (lag 4 would rest on one pair). g = 1 + 2 (1/2 4/5 - 1/6 3/5 - 2/5) = 0.8, taken
  // as 1; the horizon-2 g = 1 + 2 (1/2)(1/2) = 1.5; sum (x - 3)^2 = 10 over N - g = 4.
  const std::vector<double> x = {1, 2, 3, 4, 5};
  EXPECT_NEAR(horizonMeanError(x, 2), std::sqrt(10.0 / 4 * 1.5 / 2), 1e-12);
  // y = 1, 1, 2, 2, 3, 3 (mean 2, deviations -1 -1 0 0 1 1, variance 2/3): the lag covariances
  // 2/5, 0, -1/3, -1, so C = 3/5, 0, -1/2, -3/2; lag 4 is past the first C <= 0 after lag 3.
  // g = 1 + 2 (3/5 5/6 + 0 - 1/2 3/6) = 1.5 > 1, the horizon-3 g = 1 + 2 (3/5 2/3 + 0) = 1.8;
  // sum (y - 2)^2 = 4 over N - g = 4.5.
  const std::vector<double> y = {1, 1, 2, 2, 3, 3};
  EXPECT_NEAR(horizonMeanError(y, 3), std::sqrt(4 / 4.5 * 1.8 / 3), 1e-12);
  EXPECT_TRUE(std::isnan(horizonMeanError(x, 0)));
  EXPECT_TRUE(std::isnan(horizonMeanError(x, 6)));
  EXPECT_TRUE(std::isnan(horizonMeanError(std::vector<double>{1}, 1)));
}

// The flow's case: configurations of fast AR(1) noise plus a slow wander (AR(1) with a
// correlation time of 250 configurations, a quarter of the window, as a flowing pile's KE near
// the angle of repose: docs/protocol.md), a steady stretch of 40 blocks of 50 before a window of
// 1000. The exact variance of the window's mean is the sum of the two AR(1)'s.
TEST(TimeSeriesStatistics, TheSteadyStretchResolvesASlowWanderTheWindowCannot) {
  struct Case {
    double rhoSlow, sdSlow;
    std::size_t before;
    double minCoverage, minRatio;
    bool windowFails; // the window's own estimate alone misses minCoverage: the stretch matters
  };
  const std::size_t perBlock = 50, window = 1000;
  for (const Case c :
       {Case{0.996, 0.5, 40, 0.88, 0.75, true}, Case{0.996, 0.5, 80, 0.88, 0.8, true},
        Case{0.99, 0.5, 40, 0.9, 0.85, true}, Case{0.0, 0.0, 40, 0.92, 0.85, false}}) {
    Normal normal(7731);
    const double exact =
        std::sqrt(ar1MeanVariance(0.95, 1.0, window) +
                  (c.sdSlow > 0 ? ar1MeanVariance(c.rhoSlow, c.sdSlow, window) : 0.0));
    const int draws = 1000;
    int covered = 0, coveredOwn = 0;
    std::vector<double> ratios, ratiosOwn;
    for (int d = 0; d < draws; ++d) {
      const std::size_t n = c.before * perBlock + window;
      std::vector<double> x = ar1(normal, n, 0.95, 1.0, 5.0);
      if (c.sdSlow > 0) {
        const std::vector<double> slow = ar1(normal, n, c.rhoSlow, c.sdSlow);
        for (std::size_t i = 0; i < n; ++i)
          x[i] += slow[i];
      }
      std::vector<double> blocks(c.before);
      for (std::size_t b = 0; b < c.before; ++b) {
        for (std::size_t k = 0; k < perBlock; ++k)
          blocks[b] += x[b * perBlock + k] / perBlock;
      }
      const std::span<const double> w(x.data() + c.before * perBlock, window);
      const MeanWithError m = windowMeanWithError(w, blocks, perBlock);
      const MeanWithError own = meanWithError(w);
      EXPECT_GE(m.error, own.error);
      covered += std::fabs(m.mean - 5.0) < 2 * m.error;
      coveredOwn += std::fabs(own.mean - 5.0) < 2 * own.error;
      ratios.push_back(m.error / exact);
      ratiosOwn.push_back(own.error / exact);
    }
    std::nth_element(ratios.begin(), ratios.begin() + draws / 2, ratios.end());
    std::nth_element(ratiosOwn.begin(), ratiosOwn.begin() + draws / 2, ratiosOwn.end());
    const double median = ratios[draws / 2], medianOwn = ratiosOwn[draws / 2];
    std::cout << "[ window error ] slow rho " << c.rhoSlow << " sd " << c.sdSlow << ", " << c.before
              << " blocks before: 2-error coverage " << covered / double(draws)
              << " (the window alone " << coveredOwn / double(draws) << "), median error / exact "
              << median << " (" << medianOwn << ")\n";
    EXPECT_GE(covered, c.minCoverage * draws);
    if (c.windowFails)
      EXPECT_LT(coveredOwn, c.minCoverage * draws) << "a case the window alone would pass";
    EXPECT_GT(median, c.minRatio);
    EXPECT_LT(median, 1.25);
  }
}

TEST(TimeSeriesStatistics, MserOfAHandSeries) {
  // MSER(1) = 12/49, MSER(2) = 1.5/36, MSER(3) = 1.2/25, MSER(4) = 1/16: the minimum at d = 2.
  const std::vector<double> x = {5, 5, 1, 2, 1, 2, 1, 2};
  EXPECT_EQ(msertTruncation(x), 2u);
  // Searched over the first half only: a late drop is not a transient to cut away.
  EXPECT_EQ(msertTruncation(std::vector<double>{1, 2, 1, 2, 1, 2, 9, 9}), 0u);
  EXPECT_EQ(msertTruncation(std::vector<double>{1}), 0u);
}

TEST(TimeSeriesStatistics, TheEndOfAStepTransientIsFound) {
  // 30 blocks raised by 0.3, then 120 steady ones, AR(1) noise of sd 0.04 (the step is 7.5 sd).
  // MSER's minimum sits at the step's end, or later where the noise happens to dip: it cuts too
  // much now and then, hardly ever too little. MSER-5 resolves only 5 blocks. Chodera's maximum
  // of effective samples keeps one or two of the step's blocks (their spike lowers the estimated
  // correlation, so N_eff gains), then cuts late now and then too.
  for (double rho : {0.3, 0.6}) {
    Normal normal(3207);
    const std::size_t step = 30;
    int mser = 0, mserEarly = 0, mser5 = 0, chodera = 0;
    const int draws = 1000;
    for (int d = 0; d < draws; ++d) {
      std::vector<double> x = ar1(normal, 150, rho, 0.04, 0.4);
      for (std::size_t i = 0; i < step; ++i)
        x[i] += 0.3;
      const std::size_t t = msertTruncation(x);
      mser += t >= step && t <= step + 5;
      mserEarly += t < step;
      const std::size_t t5 = msertTruncation(x, 5); // the end: batch 6, index 30
      mser5 += t5 >= step && t5 <= step + 10;
      const std::size_t tc = detectEquilibration(x).start;
      chodera += tc + 3 >= step && tc <= step + 5;
    }
    std::cout << "[ step transient at 30, rho " << rho
              << " ] MSER in 30..35: " << mser / double(draws)
              << " (before 30: " << mserEarly / double(draws)
              << "); MSER-5 in 30..40: " << mser5 / double(draws)
              << "; max N_eff in 27..35: " << chodera / double(draws) << "\n";
    EXPECT_GE(mser, (rho < 0.5 ? 0.9 : 0.85) * draws);
    EXPECT_LE(mserEarly, 0.01 * draws);
    EXPECT_GE(mser5, 0.75 * draws);
    EXPECT_GE(chodera, 0.8 * draws);
  }
}

TEST(TimeSeriesStatistics, LineFitByHand) {
  // y = 0, 1, 0, 1: Sxx = 5, Sxy = 1, slope 0.2, intercept 0.2, residuals -0.2, 0.6, -0.6, 0.2,
  // slope error sqrt(0.8 / 2 / 5).
  const LineFit f = fitLine(std::vector<double>{0, 1, 0, 1});
  EXPECT_NEAR(f.slope, 0.2, 1e-15);
  EXPECT_NEAR(f.intercept, 0.2, 1e-15);
  ASSERT_EQ(f.residuals.size(), 4u);
  EXPECT_NEAR(f.residuals[1], 0.6, 1e-15);
  EXPECT_NEAR(f.residuals[2], -0.6, 1e-15);
  EXPECT_NEAR(f.slopeError, std::sqrt(0.08), 1e-15);
  const LineFit exact = fitLine(std::vector<double>{3, 5, 7});
  EXPECT_DOUBLE_EQ(exact.slope, 2);
  EXPECT_DOUBLE_EQ(exact.intercept, 3);
  EXPECT_EQ(exact.slopeError, 0);
}
