// Long physics check (ctest label "long", a few minutes): in steady chute flow the bulk stress
// obeys the momentum balance, sigma_xz / sigma_zz = tan(theta) and sigma_zz = the weight above.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/Analysis.hpp"
#include "app/InRunAnalysis.hpp"
#include "app/InitialState.hpp"
#include "config/RunConfig.hpp"
#include "model/Units.hpp"
#include "sim/Simulation.hpp"
#include "sim/Snapshot.hpp"

using namespace chute;

TEST(LongSteadyFlow, BulkStressRatioIsTanThetaAndNormalStressCarriesTheWeight) {
  Settings s;
  for (const char* kv : {"n=1500", "lx=10", "ly=10", "theta=22", "seed=3"})
    s.setAssignment(kv);
  RunConfig cfg = RunConfig::from(s);
  Simulation sim = startSimulation(cfg.sim, makeInitialState(cfg));
  // 14 d deep at 22 degrees: steady within ~20 tau after the pile has landed (the quick sweep's
  // stationarity test finds 22 degrees steady after 5 tau at a similar depth).
  sim.run(static_cast<std::int64_t>(30.0 / cfg.sim.dt));
  AnalysisParams p = analysisParamsFor(cfg);
  Analysis analysis(p);
  for (int k = 0; k < 40; ++k) {
    sim.run(static_cast<std::int64_t>(0.5 / cfg.sim.dt));
    analysis.add(takeSnapshot(sim));
  }
  const AnalysisResults r = analysis.results();
  const double tanTheta = std::tan(22.0 * kPi / 180.0);
  const auto& mu = r.profiles.muEffBulk;
  const auto& w = r.profiles.szzOverWeightBulk;
  std::printf("[ long     ] mu_eff %.4f +- %.4f (tan theta %.4f), sigma_zz/weight %.4f +- %.4f\n",
              mu.value, mu.error, tanTheta, w.value, w.error);
  EXPECT_NEAR(mu.value, tanTheta, std::max(3.0 * mu.error, 0.02));
  EXPECT_NEAR(w.value, 1.0, std::max(3.0 * w.error, 0.03));
}
