// The tilt-down protocol: its stationarity test on synthetic series, every stage on a small pile,
// and an interrupted protocol that resumes from a checkpoint into the same state, bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "TestSystems.hpp"
#include "protocol/TiltProtocol.hpp"

using namespace chute;

TEST(Stationarity, TheTrendFitAndItsErrorMatchTheClosedForm) {
  // Through (0, 0), (1, 1 + a), (2, 2) the least-squares slope is 1 and the residuals are
  // -a/3, 2a/3, -a/3: s^2 = 2a^2/3 over one degree of freedom, over sum (x - 1)^2 = 2.
  const double a = 0.3;
  const Trend t = fitTrend({0.0, 1.0 + a, 2.0});
  EXPECT_NEAR(t.slope, 1.0, 1e-14);
  EXPECT_NEAR(t.slopeError, a / std::sqrt(3.0), 1e-14);
  const Trend line = fitTrend({5.0, 4.5, 4.0, 3.5});
  EXPECT_NEAR(line.slope, -0.5, 1e-14);
  EXPECT_NEAR(line.slopeError, 0.0, 1e-14);
  EXPECT_EQ(fitTrend({1.0, 2.0}).slopeError, 0.0) << "two points leave no scatter to estimate";
}

TEST(Stationarity, FlatNoisySeriesIsSteadyAndARampIsNot) {
  Random rng(5);
  StationarityTest flat, ramp; // the defaults: 10 blocks, the drift projected over 20
  for (int k = 0; k < 14; ++k) {
    flat.add(1.0 + 0.01 * rng.uniform(-1, 1), 0.58 + 0.0002 * rng.uniform(-1, 1));
    ramp.add(1.0 + 0.002 * k, 0.58);
  }
  EXPECT_TRUE(flat.verdict().steady);
  // The ramp rises 0.002 a block, an exact line: over the 20 blocks of the average that is 0.04
  // against the mean 1.017 of blocks 4..13, under the allowance of 0.05 and so steady; a ramp of
  // 0.003 a block (0.06 / 1.0255) is not.
  EXPECT_NEAR(ramp.verdict().keTrend, 0.04 / 1.017, 1e-12);
  EXPECT_TRUE(ramp.verdict().steady);
  StationarityTest steeper;
  for (int k = 0; k < 14; ++k)
    steeper.add(1.0 + 0.003 * k, 0.58);
  EXPECT_NEAR(steeper.verdict().keTrend, 0.06 / 1.0255, 1e-12);
  EXPECT_FALSE(steeper.verdict().steady);
  StationarityTest compacting;
  for (int k = 0; k < 14; ++k)
    compacting.add(1.0, 0.55 + 0.0002 * k);
  EXPECT_NEAR(compacting.verdict().phiTrend, 0.004, 1e-12);
  EXPECT_FALSE(compacting.verdict().steady) << "phi still rising by 0.004 over the average";
  StationarityTest few;
  for (int k = 0; k < 9; ++k)
    few.add(1.0, 0.5);
  EXPECT_FALSE(few.verdict().steady) << "too few blocks to judge";
}

TEST(Stationarity, ASmallTrendInNoiseTooLargeToBoundItIsNotSteady) {
  // A drift of 0.001 a block (0.02 over the 20 blocks of the average, within the allowance) with
  // block noise +-e in a pattern symmetric about the window's centre, so that it leaves the slope
  // alone: the residuals are that pattern less its mean 0.2 e, s^2 = 9.6 e^2 / 8, and the slope's
  // standard error sqrt(s^2 / 82.5) is too large to show that the drift is below 0.05. The trend
  // alone (the old test) would have passed it.
  const double e = 0.05;
  const double pattern[10] = {1, -1, 1, -1, 1, 1, -1, 1, -1, 1};
  StationarityTest noisy;
  for (int k = 0; k < 10; ++k)
    noisy.add(1.0 + 0.001 * k + e * pattern[k], 0.58);
  const double mean = 1.0 + 0.0045 + 0.2 * e;
  const double error = std::sqrt(9.6 * e * e / 8.0 / 82.5);
  const StationarityVerdict v = noisy.verdict();
  EXPECT_NEAR(v.keTrend, 0.02 / mean, 1e-12);
  EXPECT_NEAR(v.keBound, (0.001 + 2.0 * error) * 20.0 / mean, 1e-12);
  EXPECT_NEAR(v.keScatter, 2.0 * error * 20.0 / mean, 1e-12);
  EXPECT_GT(v.keScatter, 0.05) << "the scatter alone is above the allowance";
  EXPECT_NEAR(v.phiScatter, 0.0, 1e-12) << "phi does not scatter";
  EXPECT_FALSE(v.steady);
  StationarityTest quiet; // the same trend with a tenth of the noise is shown to be small
  for (int k = 0; k < 10; ++k)
    quiet.add(1.0 + 0.001 * k + 0.1 * e * pattern[k], 0.58);
  EXPECT_TRUE(quiet.verdict().steady);
  EXPECT_NEAR(quiet.verdict().keScatter, 0.1 * 2.0 * error * 20.0 / (1.0 + 0.0045 + 0.02 * e),
              1e-12);
  // The same pattern in phi, 0.001 high, with KE flat: phi's scatter alone projects to
  // 2 * 20 * sqrt(9.6e-6 / 8 / 82.5) = 0.0048 over the average, above the 0.003 allowed.
  StationarityTest packing;
  for (int k = 0; k < 10; ++k)
    packing.add(1.0, 0.58 + 0.001 * pattern[k]);
  const StationarityVerdict p = packing.verdict();
  EXPECT_NEAR(p.phiScatter, 2.0 * 20.0 * std::sqrt(9.6e-6 / 8.0 / 82.5), 1e-12);
  EXPECT_NEAR(p.phiBound, p.phiScatter, 1e-12) << "the pattern leaves phi's slope at 0";
  EXPECT_NEAR(p.keScatter, 0.0, 1e-12) << "KE does not scatter";
  EXPECT_FALSE(p.steady);
}

namespace {
// The bound over the last n blocks of y, from the closed-form least-squares slope and its error,
// as a drift over 20 blocks relative to the window's mean, at 2 sigma (the defaults).
double boundOver(const std::vector<double>& y, std::size_t n) {
  const std::vector<double> w(y.end() - static_cast<std::ptrdiff_t>(n), y.end());
  const double xm = 0.5 * static_cast<double>(n - 1);
  double ym = 0, sxx = 0, sxy = 0, ss = 0;
  for (double v : w)
    ym += v / static_cast<double>(n);
  for (std::size_t k = 0; k < n; ++k) {
    sxx += (static_cast<double>(k) - xm) * (static_cast<double>(k) - xm);
    sxy += (static_cast<double>(k) - xm) * (w[k] - ym);
  }
  const double b = sxy / sxx;
  for (std::size_t k = 0; k < n; ++k)
    ss += std::pow(w[k] - ym - b * (static_cast<double>(k) - xm), 2);
  return (std::fabs(b) + 2.0 * std::sqrt(ss / static_cast<double>(n - 2) / sxx)) * 20.0 / ym;
}
} // namespace

TEST(Stationarity, AFlowTooNoisyForTenBlocksIsShownSteadyByAWiderFit) {
  // A flat series scattering by +-17% (10% standard deviation, uncorrelated): over 10 blocks the
  // scatter alone puts the bound far above 5%; over 80 it is below.
  Random rng(11);
  std::vector<double> ke;
  StationarityParams widening;
  widening.maxBlocks = 80;
  StationarityTest wide(widening), fixed; // the default: no widening
  for (int k = 0; k < 80; ++k) {
    ke.push_back(0.45 * (1.0 + 0.17 * rng.uniform(-1, 1)));
    wide.add(ke.back(), 0.588);
    fixed.add(ke.back(), 0.588);
  }
  ASSERT_GT(boundOver(ke, 10), 0.2);
  ASSERT_LT(boundOver(ke, 80), 0.05);
  EXPECT_FALSE(fixed.verdict().steady);
  EXPECT_EQ(fixed.verdict().window, 10u);
  EXPECT_NEAR(fixed.verdict().keBound, boundOver(ke, 10), 1e-12);
  const StationarityVerdict v = wide.verdict();
  EXPECT_TRUE(v.steady);
  EXPECT_EQ(v.window, 80u) << "10, 20 and 40 blocks are too few";
  EXPECT_NEAR(v.keBound, boundOver(ke, 80), 1e-12);
  EXPECT_GT(boundOver(ke, 40), 0.05);
}

TEST(Stationarity, ARecentDriftThatAWiderFitWouldAverageAwayIsNotSteady) {
  // Flat for 70 blocks, then rising 1% a block for the last 10, with 2% noise: over 10 blocks the
  // drift over the average (20%) is above the 5% allowed even at the low end of its band; over
  // 40 the fit dilutes it below 5%. Widening stops at the narrow fit's certain drift, and reports
  // that fit.
  Random rng(3);
  StationarityParams widening;
  widening.maxBlocks = 80;
  StationarityTest s(widening);
  std::vector<double> ke;
  for (int k = 0; k < 80; ++k) {
    ke.push_back((k < 70 ? 1.0 : 1.0 + 0.01 * (k - 69)) + 0.02 * rng.uniform(-1, 1));
    s.add(ke.back(), 0.588);
  }
  ASSERT_LT(boundOver(ke, 40), 0.05) << "the wide fit alone would pass";
  const StationarityVerdict v = s.verdict();
  EXPECT_FALSE(v.steady);
  EXPECT_EQ(v.window, 10u);
  EXPECT_GT(v.keBound, 0.05);
  EXPECT_NEAR(v.keBound, boundOver(ke, 10), 1e-12);
}

TEST(Stationarity, ASlowRelaxationIsNotSteadyUntilItHasMostlyDecayed) {
  // KE relaxing as 230 + x(t), x = 60 exp(-t / 360 tau), in 10 tau blocks: a transient as slow as
  // the 26 degree one of the first full default run. The trend projects a drift of (200/360) x over
  // the 200 tau average, below 5% of 230 + x only once x < 22.75, i.e. t > 349 tau at the fit's
  // centre. The old test (5 blocks, 5% over their 40 tau) passed it at once: (40/360) x / KE is
  // 2% at t = 50 tau.
  auto ke = [](double t) { return 230.0 + 60.0 * std::exp(-t / 360.0); };
  auto verdictAt = [&](int lastBlock) { // the fit's 10 blocks centre on 10 (lastBlock - 4) tau
    StationarityTest s;                 // the defaults: 10 blocks, the drift projected over 20
    for (int b = 0; b <= lastBlock; ++b)
      s.add(ke(10.0 * b + 5.0), 0.55);
    return s.verdict();
  };
  EXPECT_FALSE(verdictAt(9).steady);  // centre 50 tau: x = 52.2, drift 29.0 / 282.2 = 10.3%
  EXPECT_FALSE(verdictAt(24).steady); // centre 200 tau: x = 34.4, 19.1 / 264 = 7.2%
  EXPECT_NEAR(verdictAt(24).keTrend, -(200.0 / 360.0) * 60 * std::exp(-200.0 / 360) / ke(200),
              2e-3);
  EXPECT_TRUE(verdictAt(64).steady); // centre 600 tau: x = 11.3, 6.3 / 241 = 2.6%
}

namespace {
// Records what the protocol asks for; can simulate a kill at the k-th checkpoint request.
class RecordingHost : public ProtocolHost {
public:
  std::vector<std::string> stages;
  std::vector<AngleResult> rows;
  int samples = 0;
  int checkpointCalls = 0;
  std::vector<std::string> checkpointStage; // the stage stepped last before each request
  int killAt = -1;
  std::optional<SimulationState> savedState;
  std::string savedProtocol;

  struct Killed {};

  // Each change of stage or of the global damping it was stepped with.
  std::vector<std::pair<std::string, double>> damping;

  void advance(Simulation& sim, std::int64_t steps, const std::string& stage) override {
    if (stages.empty() || stages.back() != stage)
      stages.push_back(stage);
    const std::pair<std::string, double> now{stage, sim.params().globalDamping};
    if (damping.empty() || damping.back() != now)
      damping.push_back(now);
    sim.run(steps);
  }
  int discards = 0;
  int angleSamples = 0;        // kept samples of the angle under way
  std::vector<int> rowSamples; // kept samples of each row
  void sample(const Simulation&, double, AngleState) override {
    ++samples;
    ++angleSamples;
  }
  void discardSamples() override {
    ++discards;
    angleSamples = 0;
  }
  void angleDone(const AngleResult& r) override {
    rows.push_back(r);
    rowSamples.push_back(angleSamples);
    angleSamples = 0;
  }
  void maybeCheckpoint(const Simulation& sim, const std::string& protocol) override {
    checkpointStage.push_back(stages.empty() ? "" : stages.back());
    if (++checkpointCalls == killAt) {
      savedState = sim.exportState();
      savedProtocol = protocol;
      throw Killed{};
    }
  }
};

TiltProtocolParams quickParams() {
  TiltProtocolParams p;
  p.flowAngles = {24};
  p.belowStep = 16; // then 8 degrees, where the pile must stop: tan 8 deg is far below mu
  p.minAngle = 5;
  p.block = 0.5;
  p.maxWait = 8;
  p.average = 0.6;
  p.sampleEvery = 0.2;
  p.maxRelax = 15;
  p.restKE = 1e-6;
  p.staticConfigs = 2;
  p.staticSpacing = 0.5;
  // The trend test: a fit over a few blocks, where the correlated test asks for 40 after the
  // transient (the quick sweep's choice too).
  p.steadyTest = SteadyTest::Trend;
  return p;
}
} // namespace

TEST(TiltProtocol, RunsEveryStageAndBracketsTheAngleOfRepose) {
  Simulation sim(test::densePile().params(), test::densePile().particles());
  RecordingHost host;
  TiltProtocol protocol(quickParams(), BulkRegion{1.0, 1.0});
  protocol.run(sim, host);
  for (const auto& r : host.rows)
    std::printf("[ protocol ] %g deg %s after %g tau: KE %.3g phi %.3f\n", r.thetaDeg,
                toString(r.state), r.tSteady, r.ke, r.phi);
  ASSERT_EQ(host.rows.size(), 3u);
  EXPECT_EQ(host.rows[0].thetaDeg, 24.0);
  EXPECT_TRUE(host.rows[0].state == AngleState::Flowing ||
              host.rows[0].state == AngleState::Unsteady);
  EXPECT_GT(host.rows[0].ke, 1e-3) << "the pile flows at 24 degrees";
  EXPECT_EQ(host.rows[1].thetaDeg, 8.0);
  EXPECT_EQ(host.rows[1].state, AngleState::Stopped);
  EXPECT_LT(host.rows[1].ke, 1e-6);
  EXPECT_EQ(host.rows[2].thetaDeg, 0.0);
  EXPECT_EQ(host.rows[2].state, AngleState::Static);
  EXPECT_LT(host.rows[2].ke, 1e-6);
  for (std::size_t k = host.rows[0].state == AngleState::Unsteady ? 0 : 1; k < 3; ++k) // no average
    EXPECT_TRUE(std::isnan(host.rows[k].keDrift) && std::isnan(host.rows[k].phiDrift));
  EXPECT_EQ(protocol.lastFlowing(), 24.0);
  EXPECT_EQ(protocol.firstStopped(), 8.0);
  EXPECT_GT(host.samples, 2);
  EXPECT_EQ(sim.params().thetaDeg, 0.0);
  // Paper, footnote 5: no extra damping while the pile flows (waits and averages, 8 degrees'
  // wait included), the stop damping from the moment the flow stopped, through the relaxation
  // and the static pile.
  bool stopped = false;
  for (const auto& [stage, gamma] : host.damping) {
    SCOPED_TRACE(stage);
    const bool flowing = stage.rfind("waiting", 0) == 0 || stage.rfind("averaging", 0) == 0;
    EXPECT_TRUE(flowing || stage.rfind("relaxing", 0) == 0 || stage.rfind("measuring", 0) == 0);
    stopped = stopped || !flowing;
    EXPECT_EQ(gamma, stopped ? quickParams().stopDamping : 0.0);
    EXPECT_FALSE(stopped && flowing) << "a flowing stage after the stop";
  }
  EXPECT_TRUE(stopped);
  EXPECT_EQ(host.damping.front().first.rfind("waiting for steady flow at 24 deg", 0), 0u);
}

namespace {
// The protocol killed at its killAt-th checkpoint request and resumed from that checkpoint ends
// in the state and with the rows of the uninterrupted run (whole, recorded by plain).
void expectResumedLikeWhole(const TiltProtocolParams& p, int killAt, const Simulation& whole,
                            const RecordingHost& plain) {
  SCOPED_TRACE(testing::Message() << "kill at checkpoint request " << killAt);
  Simulation first(test::densePile().params(), test::densePile().particles());
  RecordingHost killer;
  killer.killAt = killAt;
  EXPECT_THROW(TiltProtocol(p, BulkRegion{1.0, 1.0}).run(first, killer), RecordingHost::Killed);
  ASSERT_TRUE(killer.savedState.has_value());
  Simulation resumed(test::densePile().params(), *killer.savedState);
  RecordingHost rest;
  TiltProtocol protocol(p, BulkRegion{1.0, 1.0});
  protocol.run(resumed, rest, killer.savedProtocol);
  ASSERT_EQ(protocol.results().size(), plain.rows.size());
  for (std::size_t k = 0; k < plain.rows.size(); ++k) {
    EXPECT_EQ(protocol.results()[k].state, plain.rows[k].state);
    EXPECT_EQ(protocol.results()[k].ke, plain.rows[k].ke);
  }
  EXPECT_EQ(resumed.stepCount(), whole.stepCount());
  const auto& a = whole.particles();
  const auto& b = resumed.particles();
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a.x[k], b.x[k]);
    ASSERT_EQ(a.vz[k], b.vz[k]);
  }
}
} // namespace

TEST(TiltProtocol, SaysWhyThereIsNoAngleOfRepose) {
  const auto row = [](double theta, AngleState state) {
    AngleResult r;
    r.thetaDeg = theta;
    r.state = state;
    return r;
  };
  const auto summaryOf = [&](std::vector<AngleResult> rows) {
    TiltProtocol protocol(quickParams(), BulkRegion{1.0, 1.0});
    protocol.startAt(rows.size(), std::move(rows));
    const TiltProtocol::Repose r = protocol.reposeSummary();
    EXPECT_EQ(r.bracketed, r.text.rfind("angle of repose between", 0) == 0) << r.text;
    return r.text;
  };
  // An unsteady angle still moved, so it bounds theta_r from above; the static row does not.
  EXPECT_EQ(summaryOf({row(26, AngleState::Flowing), row(20, AngleState::Unsteady),
                       row(19, AngleState::Stopped), row(0, AngleState::Static)}),
            "angle of repose between 19 and 20 deg: moving (never steady) at 20 deg, stopped at "
            "19 deg");
  EXPECT_EQ(summaryOf({row(24, AngleState::Flowing), row(8, AngleState::Stopped)}),
            "angle of repose between 8 and 24 deg: flowing at 24 deg, stopped at 8 deg");
  // Before, these printed "stopped at nan deg" and "flowing at nan deg".
  EXPECT_EQ(summaryOf({row(26, AngleState::Flowing), row(25, AngleState::Flowing)}),
            "no angle of repose: the flow never stopped down to sweep_min_angle (5 deg), last "
            "flowing at 25 deg; no static pile was made");
  EXPECT_EQ(summaryOf({row(25, AngleState::Flowing), row(23, AngleState::Stopped),
                       row(22, AngleState::Flowing), row(0, AngleState::Static)}),
            "no single angle of repose: stopped at 23 deg, yet flowing at 22 deg");
  // Rows in any order bracket the same way: the lowest moving and the highest stopped angle.
  EXPECT_EQ(summaryOf({row(18, AngleState::Stopped), row(20, AngleState::Unsteady),
                       row(21, AngleState::Flowing), row(19, AngleState::Stopped)}),
            "angle of repose between 19 and 20 deg: moving (never steady) at 20 deg, stopped at "
            "19 deg");
  EXPECT_EQ(summaryOf({row(26, AngleState::Stopped), row(0, AngleState::Static)}),
            "no angle of repose: the pile had stopped already at the first angle, 26 deg; "
            "theta_r is above it");
}

TEST(TiltProtocol, WarnsOfRowsThatAreNotWhatTheTableSays) {
  const TiltProtocolParams p = quickParams(); // rest_ke 1e-6, max_relax 15
  AngleResult r;
  r.thetaDeg = 19;
  r.state = AngleState::Stopped;
  r.configurations = 5;
  r.ke = 5e-7;
  EXPECT_TRUE(rowWarnings(r, p).empty()) << "relaxed, and its configurations at rest";
  // The full run's 19 deg pile: below rest_ke when relaxed, 1.5e-6 over its configurations.
  r.ke = 1.5e-6;
  ASSERT_EQ(rowWarnings(r, p).size(), 1u);
  EXPECT_EQ(rowWarnings(r, p)[0],
            "the pile at 19 deg relaxed below rest_ke (1e-06 m g d), but its 5 configurations, "
            "measured after, average KE 1.5e-06 m g d per sphere: something in it still moves");
  r.relaxed = false; // said once, as the relaxation's failure
  ASSERT_EQ(rowWarnings(r, p).size(), 1u);
  EXPECT_EQ(rowWarnings(r, p)[0].rfind("the pile at 19 deg did not relax below rest_ke (1e-06 m g "
                                       "d) within max_relax (15 tau)",
                                       0),
            0u);
  r.state = AngleState::Flowing; // a flow's KE is far above rest_ke, and that is no warning
  r.relaxed = true;
  r.ke = 6.4;
  EXPECT_TRUE(rowWarnings(r, p).empty());
  r.state = AngleState::Unsteady;
  r.tSteady = 2000;
  ASSERT_EQ(rowWarnings(r, p).size(), 1u);
  EXPECT_EQ(rowWarnings(r, p)[0].rfind("the flow at 19 deg never became steady within "
                                       "steady_max_wait (2000 tau waited)",
                                       0),
            0u);
}

TEST(TiltProtocol, AKilledProtocolResumesIntoTheSameStateBitForBit) {
  Simulation whole(test::densePile().params(), test::densePile().particles());
  RecordingHost plain;
  TiltProtocol(quickParams(), BulkRegion{1.0, 1.0}).run(whole, plain);
  ASSERT_GT(plain.checkpointCalls, 4);

  // Killed while waiting for steady flow, while relaxing the pile at 0 degrees, and at the last
  // checkpoint of each relaxation (the pile already at rest, or out of time): a resumed relaxation
  // must test the pile before it steps, as the uninterrupted loop did.
  std::vector<int> kills = {3, plain.checkpointCalls - 3};
  for (std::size_t k = 0; k + 1 < plain.checkpointStage.size(); ++k)
    if (plain.checkpointStage[k].rfind("relaxing", 0) == 0 &&
        plain.checkpointStage[k + 1] != plain.checkpointStage[k])
      kills.push_back(static_cast<int>(k) + 1);
  ASSERT_EQ(kills.size(), 4u) << "the stopped pile at 8 degrees and the pile at 0 relax";
  for (int killAt : kills)
    expectResumedLikeWhole(quickParams(), killAt, whole, plain);
}

// Near the angle of repose a flow may pass the stationarity test and stop during its average:
// that angle is a stopped one (relaxed and measured at rest), not an average of flow and rest.
TEST(TiltProtocol, AFlowThatStopsDuringItsAverageIsAStoppedAngle) {
  TiltProtocolParams p = quickParams();
  p.stationarity.blocks = 2;    // steady after two blocks (1 tau) ...
  p.stationarity.keDrift = 100; // ... whatever the trend
  p.stationarity.phiDrift = 1;
  p.average = 12; // at 8 degrees the pile stops inside this (about 9 tau into the angle)
  Simulation sim(test::densePile().params(), test::densePile().particles());
  RecordingHost host;
  TiltProtocol protocol(p, BulkRegion{1.0, 1.0});
  protocol.run(sim, host);
  ASSERT_EQ(host.rows.size(), 3u);
  EXPECT_EQ(host.rows[0].state, AngleState::Flowing);
  EXPECT_EQ(host.rows[1].thetaDeg, 8.0);
  EXPECT_EQ(host.rows[1].state, AngleState::Stopped);
  EXPECT_LT(host.rows[1].ke, 1e-6);
  EXPECT_EQ(host.rows[1].configurations, p.staticConfigs);
  EXPECT_EQ(host.rows[2].state, AngleState::Static);
  EXPECT_EQ(host.discards, 1);
  EXPECT_EQ(host.rowSamples[1], p.staticConfigs) << "the configurations at rest only";
  EXPECT_EQ(protocol.lastFlowing(), 24.0);
  EXPECT_EQ(protocol.firstStopped(), 8.0);
  // The stop was found in the average, after the test had passed.
  const auto at = [&](const std::string& s) {
    return std::find(host.stages.begin(), host.stages.end(), s) - host.stages.begin();
  };
  EXPECT_LT(at("averaging steady flow at 8 deg"), at("relaxing the stopped pile at 8 deg"));
  EXPECT_LT(at("relaxing the stopped pile at 8 deg"),
            static_cast<std::ptrdiff_t>(host.stages.size()));

  // Killed in the average before the stop (the resumed average must find the same stop), and at
  // the checkpoint right after it (the angle already a stopped one).
  std::vector<int> kills;
  for (std::size_t k = 0; k + 1 < host.checkpointStage.size(); ++k)
    if (host.checkpointStage[k] == "averaging steady flow at 8 deg" &&
        host.checkpointStage[k + 1] != host.checkpointStage[k])
      kills = {static_cast<int>(k), static_cast<int>(k) + 1};
  ASSERT_EQ(kills.size(), 2u);
  for (int killAt : kills)
    expectResumedLikeWhole(p, killAt, sim, host);
}

namespace {
// A pile just built, still falling onto the bed (enough for tests of the protocol's mechanics),
// at a step four times the default: a fraction of a second a protocol.
Simulation fallingPile() {
  Settings s;
  for (const char* kv : {"n=200", "lx=5", "ly=5", "dt=4e-4", "seed=7"})
    s.setAssignment(kv);
  RunConfig cfg = RunConfig::from(s);
  cfg.sim.thetaDeg = 24.0;
  return startSimulation(cfg.sim, makeInitialState(cfg));
}

TiltProtocolParams mechanicsParams() {
  TiltProtocolParams p = quickParams();
  p.block = 0.4;
  p.average = 0.4;
  p.stationarity.blocks = 2;
  p.stationarity.keDrift = 100;
  p.stationarity.phiDrift = 1;
  return p;
}

// The protocol under p over a falling pile, recorded.
RecordingHost runOnFallingPile(const TiltProtocolParams& p) {
  Simulation sim = fallingPile();
  RecordingHost host;
  TiltProtocol(p, BulkRegion{1.0, 1.0}).run(sim, host);
  return host;
}
} // namespace

TEST(TiltProtocol, UsesItsStationaritySettings) {
  // steady_blocks = 2 with a drift allowance nothing exceeds: steady after exactly two blocks
  // (the default test would need ten).
  TiltProtocolParams p = mechanicsParams();
  p.minAngle = 10; // 24 deg only: the next angle, 8 deg, is below it
  const RecordingHost host = runOnFallingPile(p);
  ASSERT_EQ(host.rows.size(), 1u);
  EXPECT_EQ(host.rows[0].state, AngleState::Flowing);
  EXPECT_EQ(host.rows[0].tSteady, 2 * p.block);
}

// steady_test = correlated: the correlation-aware test decides instead. With more blocks asked
// after the transient than the wait holds, the same flow is never steady; with 3 and a drift
// allowance nothing exceeds, it is steady once 3 blocks follow the transient MSER finds.
TEST(TiltProtocol, TheCorrelatedTestDecidesWhenAsked) {
  TiltProtocolParams p = mechanicsParams();
  p.minAngle = 10;
  p.steadyTest = SteadyTest::Correlated;
  p.steadyMinBlocks = 1000;
  {
    const RecordingHost host = runOnFallingPile(p);
    ASSERT_EQ(host.rows.size(), 1u);
    EXPECT_EQ(host.rows[0].state, AngleState::Unsteady);
    EXPECT_NEAR(host.rows[0].tSteady, p.maxWait, 1e-9);
    EXPECT_TRUE(std::any_of(host.stages.begin(), host.stages.end(), [](const std::string& s) {
      return s.find("blocks after the transient") != std::string::npos;
    })) << "the wait shows the correlated test's verdict";
  }
  p.steadyMinBlocks = 3;
  const RecordingHost host = runOnFallingPile(p);
  ASSERT_EQ(host.rows.size(), 1u);
  EXPECT_EQ(host.rows[0].state, AngleState::Flowing);
  EXPECT_GE(host.rows[0].tSteady, 3 * p.block);
  EXPECT_LT(host.rows[0].tSteady, p.maxWait);
}

TEST(TiltProtocol, ABranchFromTheSourceStateRepeatsTheSerialSweepsNextAngle) {
  TiltProtocolParams p = mechanicsParams();
  p.flowAngles = {24, 22};
  p.minAngle = 22; // nothing below the list
  // Serial: 24 then 22 in one protocol.
  Simulation serial = fallingPile();
  RecordingHost a;
  TiltProtocol whole(p, BulkRegion{1.0, 1.0});
  whole.run(serial, a);
  ASSERT_EQ(a.rows.size(), 2u);
  // Source stage: 24 only; then the 22 degree branch from its exported state.
  Simulation source = fallingPile();
  RecordingHost b;
  TiltProtocol first(p, BulkRegion{1.0, 1.0});
  first.stopAfter(0);
  first.run(source, b);
  ASSERT_EQ(first.results().size(), 1u);
  Simulation branch(source.params(), source.exportState());
  RecordingHost c;
  TiltProtocol one(p, BulkRegion{1.0, 1.0});
  one.startAt(1);
  one.stopAfter(1);
  EXPECT_EQ(one.angleAt(1), 22.0);
  one.run(branch, c);
  ASSERT_EQ(c.rows.size(), 1u);
  EXPECT_EQ(c.rows[0].thetaDeg, 22.0);
  EXPECT_EQ(c.rows[0].ke, a.rows[1].ke);
  EXPECT_EQ(c.rows[0].phi, a.rows[1].phi);
  EXPECT_EQ(branch.stepCount(), serial.stepCount());
  for (std::size_t k = 0; k < serial.particles().size(); ++k) {
    ASSERT_EQ(branch.particles().x[k], serial.particles().x[k]);
    ASSERT_EQ(branch.particles().wy[k], serial.particles().wy[k]);
  }
}

namespace {
// Also keeps what each configuration of an average measured.
class SampleKeepingHost : public RecordingHost {
public:
  std::vector<double> ke, phi;
  void sample(const Simulation& sim, double thetaDeg, AngleState state) override {
    RecordingHost::sample(sim, thetaDeg, state);
    const Observables o = measure(sim, BulkRegion{1.0, 1.0});
    ke.push_back(o.keTrans);
    phi.push_back(o.phiBulk);
  }
};

// The slope per sample of the least-squares line through (k, y_k), from the uncentred normal
// equations (the protocol fits with centred sums).
double normalEquationSlope(const std::vector<double>& y) {
  const double n = static_cast<double>(y.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double x = static_cast<double>(k);
    sx += x;
    sy += y[k];
    sxx += x * x;
    sxy += x * y[k];
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}
} // namespace

// A pile still falling onto the bed is far from steady, so with a test that lets anything
// through its average has a large drift: the row reports it, as the change across the window by
// the line through the configurations, and keeps it across a checkpoint.
TEST(TiltProtocol, AnAverageReportsTheDriftOfTheLineThroughItsConfigurations) {
  TiltProtocolParams p = mechanicsParams();
  p.minAngle = 10; // 24 deg only
  p.average = 1.0;
  Simulation sim = fallingPile();
  SampleKeepingHost host;
  TiltProtocol protocol(p, BulkRegion{1.0, 1.0});
  protocol.run(sim, host);
  ASSERT_EQ(host.rows.size(), 1u);
  const AngleResult& row = host.rows[0];
  ASSERT_EQ(row.state, AngleState::Flowing);
  ASSERT_EQ(host.ke.size(), 5u);
  double mean = 0;
  for (double k : host.ke)
    mean += k / 5.0;
  const double keDrift = normalEquationSlope(host.ke) * 5.0 / mean;
  const double phiDrift = normalEquationSlope(host.phi) * 5.0;
  std::printf("[ drift ] KE %+.3g (relative), phi %+.3g across the average\n", keDrift, phiDrift);
  ASSERT_GT(std::fabs(keDrift), 0.01) << "a falling pile: the test needs a real drift";
  ASSERT_GT(std::fabs(phiDrift), 1e-3) << "and it compacts";
  EXPECT_NEAR(row.keDrift, keDrift, 1e-9 * std::fabs(keDrift));
  EXPECT_NEAR(row.phiDrift, phiDrift, 1e-9 * std::fabs(phiDrift) + 1e-15);

  // Kept exactly by the protocol's state (TiltProtocolStateTest reads states from before them).
  TiltProtocol copy(p, BulkRegion{1.0, 1.0});
  copy.restore(protocol.state());
  ASSERT_EQ(copy.results().size(), 1u);
  EXPECT_EQ(copy.results()[0].keDrift, row.keDrift);
  EXPECT_EQ(copy.results()[0].phiDrift, row.phiDrift);
}
