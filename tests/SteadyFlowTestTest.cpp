// The steady-flow test's operating characteristics on synthetic block means of known truth: AR(1)
// noise without a trend, with a trend above the allowance, and with a slow relaxation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <functional>
#include <iostream>
#include <numbers>
#include <random>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "protocol/StationarityTest.hpp"
#include "protocol/SteadyFlowTest.hpp"

#include "SyntheticSeries.hpp"

using namespace chute;

namespace {

using test::ar1;
using test::Normal;

constexpr std::uint64_t kSeed = 32;
constexpr int kDraws = 1000;
constexpr std::size_t kBlocksAllowed = 120; // "steady within": 1200 tau of the 2000 tau wait
constexpr std::size_t kSeriesBlocks = 200;  // the whole wait, for the relaxation
constexpr double kKe = 0.4, kPhi = 0.58;    // m g d, and phi: 20 deg's levels
constexpr double kKeNoise = 0.04;           // sd of KE block means: 10% of KE
constexpr double kPhiNoise = 0.001;         // sd of phi block means

// The true allowance: max(tolerance, noiseSigmas standard errors of an average over the
// horizon), the latter from the exact variance of a mean of H AR(1) samples.
double trueNoise(double rho, double sd, const SteadyFlowParams& p) {
  const double h = p.horizonBlocks;
  const double g =
      (1 + rho) / (1 - rho) - 2 * rho * (1 - std::pow(rho, h)) / (h * (1 - rho) * (1 - rho));
  return p.noiseSigmas * sd * std::sqrt(g / h);
}

// The first block count n at which the test on the first n blocks says steady (0: never, within
// `upTo`), as the protocol asks it after every block.
std::size_t firstSteady(const std::vector<double>& ke, const std::vector<double>& phi,
                        std::size_t upTo, const SteadyFlowParams& p = {}) {
  for (std::size_t n = 1; n <= std::min(upTo, ke.size()); ++n)
    if (judgeSteadyFlow(std::span(ke).first(n), std::span(phi).first(n), p).steady)
      return n;
  return 0;
}

void report(const std::string& key, const std::string& text, double rate) {
  std::cout << "[ rate ] " << text << ": " << rate << "\n";
  ::testing::Test::RecordProperty(key, std::to_string(rate));
}

std::string name(const char* what, double rho) {
  std::ostringstream s;
  s << what << "_rho" << rho;
  return s.str();
}

} // namespace

TEST(SteadyFlowTest, DefaultsAreTodaysWhereTheyExist) {
  const SteadyFlowParams p;
  const StationarityParams today;
  EXPECT_EQ(p.keDrift, today.keDrift);
  EXPECT_EQ(p.phiDrift, today.phiDrift);
  EXPECT_EQ(p.horizonBlocks, today.horizonBlocks);
  EXPECT_EQ(p.sigmas, today.sigmas);
}

TEST(SteadyFlowTest, ShortOrUnequalSeries) {
  const std::vector<double> ke(30, 0.4), phi(30, 0.58), shorter(29, 0.58);
  EXPECT_THROW(judgeSteadyFlow(ke, shorter), std::invalid_argument);
  const SteadyFlowVerdict v = judgeSteadyFlow(ke, phi);
  EXPECT_FALSE(v.steady);
  EXPECT_NE(v.why.find("blocks after the transient"), std::string::npos) << v.why;
  EXPECT_FALSE(judgeSteadyFlow({}, {}).steady);
}

TEST(SteadyFlowTest, AStepTransientIsCutAndAQuietFlowAfterItPasses) {
  // 30 blocks of fast flow, then 60 quiet ones: the steady part starts at block 30.
  Normal normal(kSeed);
  std::vector<double> ke = ar1(normal, 90, 0.3, 0.004), phi = ar1(normal, 90, 0.3, 0.0002);
  for (std::size_t i = 0; i < ke.size(); ++i) {
    ke[i] += i < 30 ? 1.0 : kKe;
    phi[i] += i < 30 ? 0.55 : kPhi;
  }
  const SteadyFlowVerdict v = judgeSteadyFlow(ke, phi);
  EXPECT_TRUE(v.steady) << v.why;
  EXPECT_GE(v.transientEnd, 30u);
  EXPECT_LE(v.transientEnd, 35u);
  EXPECT_EQ(v.blocksUsed, 90 - v.transientEnd);
  EXPECT_NE(v.why.find("steady"), std::string::npos) << v.why;
}

TEST(SteadyFlowTest, ARampIsNotSteadyAndSaysWhy) {
  // KE rising by 20% of itself over the average, little noise: above the 5% tolerance and far
  // above its noise; phi flat.
  Normal normal(kSeed);
  std::vector<double> ke = ar1(normal, 100, 0.3, 0.004), phi = ar1(normal, 100, 0.3, 0.0002);
  for (std::size_t i = 0; i < ke.size(); ++i) {
    ke[i] += kKe * (1 + 0.01 * static_cast<double>(i));
    phi[i] += kPhi;
  }
  const SteadyFlowVerdict v = judgeSteadyFlow(ke, phi);
  EXPECT_FALSE(v.steady);
  EXPECT_TRUE(v.phi.passes) << v.why;
  EXPECT_GT(v.ke.trend, 0.05);
  EXPECT_NE(v.why.find("KE trend +"), std::string::npos) << v.why;
  EXPECT_NE(v.why.find("above allowance"), std::string::npos) << v.why;
  EXPECT_EQ(v.why.find("phi trend"), std::string::npos) << "only what fails: " << v.why;
}

// AR(1) block means without a trend, KE at 10% noise and phi at 0.001, of the same rho: steady
// within kBlocksAllowed blocks in at least 95% of draws.
TEST(SteadyFlowTest, NoisyFlowWithoutTrendIsDeclaredSteady) {
  for (double rho : {0.3, 0.6, 0.9}) {
    Normal normal(kSeed);
    int steady = 0;
    double blocks = 0;
    for (int d = 0; d < kDraws; ++d) {
      std::vector<double> ke = ar1(normal, kBlocksAllowed, rho, kKeNoise);
      std::vector<double> phi = ar1(normal, kBlocksAllowed, rho, kPhiNoise);
      for (std::size_t i = 0; i < ke.size(); ++i) {
        ke[i] += kKe;
        phi[i] += kPhi;
      }
      const std::size_t n = firstSteady(ke, phi, kBlocksAllowed);
      steady += n > 0;
      blocks += static_cast<double>(n);
    }
    const double rate = steady / double(kDraws);
    std::ostringstream s;
    s << "no trend, rho " << rho << ", KE noise 10%: steady within " << kBlocksAllowed
      << " blocks (mean " << blocks / std::max(steady, 1) << " blocks when steady)";
    report(name("null", rho), s.str(), rate);
    EXPECT_GE(rate, 0.95) << "rho " << rho;
  }
}

// The same noise plus a rising linear trend in KE of twice the allowance over the horizon (the
// allowance at the start, max(keDrift, the average's noise)). As KE rises the relative drift
// shrinks; a declaration counts as wrong where the true drift then is above the true allowance.
TEST(SteadyFlowTest, AKeTrendAboveTheAllowanceIsNotDeclaredSteady) {
  const SteadyFlowParams p;
  for (double rho : {0.3, 0.6, 0.9}) {
    Normal normal(kSeed);
    const double noise = trueNoise(rho, kKeNoise, p);
    const double slope = 2 * std::max(p.keDrift * kKe, noise) / p.horizonBlocks;
    int wrong = 0, declared = 0;
    for (int d = 0; d < kDraws; ++d) {
      std::vector<double> ke = ar1(normal, kBlocksAllowed, rho, kKeNoise);
      std::vector<double> phi = ar1(normal, kBlocksAllowed, rho, kPhiNoise);
      for (std::size_t i = 0; i < ke.size(); ++i) {
        ke[i] += kKe + slope * static_cast<double>(i);
        phi[i] += kPhi;
      }
      const std::size_t n = firstSteady(ke, phi, kBlocksAllowed);
      if (n == 0)
        continue;
      ++declared;
      const double mean = kKe + slope * (static_cast<double>(n) + 0.5 * (p.horizonBlocks - 1));
      wrong += slope * p.horizonBlocks > std::max(p.keDrift * mean, noise);
    }
    std::ostringstream s;
    s << "KE trend 2x allowance (" << 100 * 2 * std::max(p.keDrift * kKe, noise) / kKe
      << "% at the start), rho " << rho << ": declared steady within " << kBlocksAllowed
      << " blocks while above the allowance (declared at all: " << declared / double(kDraws) << ")";
    report(name("ke_trend", rho), s.str(), wrong / double(kDraws));
    EXPECT_LE(wrong, 0.05 * kDraws) << "rho " << rho;
  }
}

// phi drifting by twice its allowance (there the tolerance, 0.003: phi's noise is small), KE
// flat: not declared steady.
TEST(SteadyFlowTest, APhiTrendAboveTheAllowanceIsNotDeclaredSteady) {
  const SteadyFlowParams p;
  for (double rho : {0.3, 0.6, 0.9}) {
    Normal normal(kSeed);
    const double slope = 2 * std::max(p.phiDrift, trueNoise(rho, kPhiNoise, p)) / p.horizonBlocks;
    int declared = 0;
    for (int d = 0; d < kDraws; ++d) {
      std::vector<double> ke = ar1(normal, kBlocksAllowed, rho, kKeNoise);
      std::vector<double> phi = ar1(normal, kBlocksAllowed, rho, kPhiNoise);
      for (std::size_t i = 0; i < ke.size(); ++i) {
        ke[i] += kKe;
        phi[i] += kPhi + slope * static_cast<double>(i);
      }
      declared += firstSteady(ke, phi, kBlocksAllowed) > 0;
    }
    std::ostringstream s;
    s << "phi trend 2x allowance, rho " << rho << ": declared steady within " << kBlocksAllowed
      << " blocks";
    report(name("phi_trend", rho), s.str(), declared / double(kDraws));
    EXPECT_LE(declared, 0.05 * kDraws) << "rho " << rho;
  }
}

// KE = 0.4 (1 + 0.5 exp(-t/T)) plus the AR(1) noise, over the whole 200-block wait: a
// declaration is wrong where the relaxation still to come over the horizon is above the true
// allowance (the tolerance relative to the true mean of the coming average, or its noise).
TEST(SteadyFlowTest, ASlowRelaxationIsNotDeclaredSteadyTooEarly) {
  const SteadyFlowParams p;
  for (double rho : {0.3, 0.6, 0.9})
    for (double relax : {30.0, 50.0}) {
      Normal normal(kSeed);
      const auto truth = [&](double t) { return kKe * (1 + 0.5 * std::exp(-t / relax)); };
      const double noise = trueNoise(rho, kKeNoise, p);
      int wrong = 0, declared = 0;
      double when = 0;
      for (int d = 0; d < kDraws; ++d) {
        std::vector<double> ke = ar1(normal, kSeriesBlocks, rho, kKeNoise);
        std::vector<double> phi = ar1(normal, kSeriesBlocks, rho, kPhiNoise);
        for (std::size_t i = 0; i < ke.size(); ++i) {
          ke[i] += truth(static_cast<double>(i));
          phi[i] += kPhi;
        }
        const std::size_t n = firstSteady(ke, phi, kSeriesBlocks);
        if (n == 0)
          continue;
        ++declared;
        when += static_cast<double>(n);
        // The coming average covers blocks n .. n + H - 1.
        const double t = static_cast<double>(n);
        double mean = 0;
        for (int k = 0; k < static_cast<int>(p.horizonBlocks); ++k)
          mean += truth(t + k) / p.horizonBlocks;
        const double left = truth(t) - truth(t + p.horizonBlocks);
        wrong += left > std::max(p.keDrift * mean, noise);
      }
      std::ostringstream s;
      s << "relaxation T = " << relax << " blocks, rho " << rho
        << ": declared steady with more than the allowance still to relax (declared at all: "
        << declared / double(kDraws) << ", after " << when / std::max(declared, 1)
        << " blocks on average)";
      report(name(relax < 40 ? "relax30" : "relax50", rho), s.str(), wrong / double(kDraws));
      EXPECT_LE(wrong, 0.05 * kDraws) << "rho " << rho << ", T " << relax;
    }
}

// A quiet flow (KE noise 2%, like the stiff point's 1.8%), where the tolerance, not the noise,
// sets the allowance: no trend passes, a trend of twice keDrift does not.
TEST(SteadyFlowTest, WhereTheToleranceBindsItIsEnforced) {
  const SteadyFlowParams p;
  const double rho = 0.6, sd = 0.02 * kKe;
  ASSERT_LT(trueNoise(rho, sd, p), p.keDrift * kKe);
  for (double drift : {0.0, 2 * p.keDrift}) {
    Normal normal(kSeed);
    int declared = 0;
    for (int d = 0; d < kDraws; ++d) {
      std::vector<double> ke = ar1(normal, kBlocksAllowed, rho, sd);
      std::vector<double> phi = ar1(normal, kBlocksAllowed, rho, kPhiNoise);
      // Relative drift held at `drift` per horizon: KE grows geometrically.
      const double rate = std::log1p(drift) / p.horizonBlocks;
      for (std::size_t i = 0; i < ke.size(); ++i) {
        ke[i] = kKe * std::exp(rate * static_cast<double>(i)) * (1 + ke[i] / kKe);
        phi[i] += kPhi;
      }
      declared += firstSteady(ke, phi, kBlocksAllowed) > 0;
    }
    std::ostringstream s;
    s << "KE noise 2%, rho 0.6, drift " << 100 * drift << "% per horizon: declared steady within "
      << kBlocksAllowed << " blocks";
    report(drift > 0 ? "quiet_trend" : "quiet_null", s.str(), declared / double(kDraws));
    if (drift > 0)
      EXPECT_LE(declared, 0.05 * kDraws);
    else
      EXPECT_GE(declared, 0.95 * kDraws);
  }
}
