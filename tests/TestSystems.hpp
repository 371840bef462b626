// Small hand-made systems shared by the tests: a few spheres, a settled pile, a gas cluster.
#pragma once

#include <cmath>
#include <exception>
#include <filesystem>

#include "app/InitialState.hpp"
#include "config/RunConfig.hpp"
#include "io/Checkpoint.hpp"
#include "model/Units.hpp"
#include "sim/Simulation.hpp"

namespace chute::test {

// Parameters with gravity off and a roomy periodic box, for isolated-pair experiments.
inline SimulationParams isolatedParams(double dt = 1e-4) {
  SimulationParams p;
  p.box.lx = 12.0;
  p.box.ly = 12.0;
  p.gravity = 0.0;
  p.thetaDeg = 0.0;
  p.dt = dt;
  return p;
}

// The settings of a small pile (bed + n spheres) at tilt theta.
inline RunConfig pileConfig(std::int64_t n, double lx, double ly, double theta,
                            std::uint64_t seed) {
  Settings s;
  s.set("n", std::to_string(n));
  s.set("lx", std::to_string(lx));
  s.set("ly", std::to_string(ly));
  s.set("seed", std::to_string(seed));
  RunConfig cfg = RunConfig::from(s);
  cfg.sim.thetaDeg = theta;
  cfg.pile.spacing = 1.02;
  return cfg;
}

// A small pile built by the production setup code, then run for `time` tau at tilt theta; 6 tau
// or more lets a 20 d tall pile land and fill with contacts.
inline Simulation settledPile(std::int64_t n, double lx, double ly, double time, double theta,
                              std::uint64_t seed = 7) {
  RunConfig cfg = pileConfig(n, lx, ly, theta, seed);
  ParticleStore p = makeInitialState(cfg).particles;
  Simulation sim(cfg.sim, std::move(p));
  sim.run(static_cast<std::int64_t>(time / cfg.sim.dt));
  return sim;
}

// The dense flowing pile most tests start from: 300 spheres on 5 x 5 d at 24 degrees after
// 7 tau (70 000 steps). ctest runs every test in a process of its own, so the first process of a
// build saves the pile's exact state one step short in CHUTE_TEST_FIXTURE_DIR, and every process
// continues from it by that last step: a restored run continues bit for bit, and the step gives
// it the per-pair forces that a restored state lacks until it steps. The build deletes the folder
// whenever it relinks the tests, so a changed engine settles the pile anew.
// TestSystems.TheSavedDensePileIsTheSettledPileBitForBit holds it to settledPile.
inline constexpr double kDensePileTime = 7.0;
inline constexpr double kDensePileTheta = 24.0;

inline Simulation loadOrSettleDensePile() {
  namespace fs = std::filesystem;
  RunConfig cfg = pileConfig(300, 5.0, 5.0, kDensePileTheta, 7);
  const fs::path file = fs::path(CHUTE_TEST_FIXTURE_DIR) / "dense-pile-one-step-short.chk";
  const auto steps = static_cast<std::int64_t>(kDensePileTime / cfg.sim.dt);
  if (isCheckpointFile(file.string())) {
    try {
      Simulation sim(cfg.sim, readCheckpoint(file.string()).state);
      if (sim.stepCount() == steps - 1) {
        sim.step();
        return sim;
      }
    } catch (const std::exception&) {
      // A damaged fixture is settled again below and replaced.
    }
  }
  ParticleStore p = makeInitialState(cfg).particles;
  Simulation sim(cfg.sim, std::move(p));
  sim.run(steps - 1);
  fs::create_directories(file.parent_path());
  Checkpoint c;
  c.state = sim.exportState();
  writeCheckpoint(file.string(), c); // written aside and renamed: a reader sees all or nothing
  sim.step();
  return sim;
}

inline const Simulation& densePile() {
  static const Simulation pile = loadOrSettleDensePile();
  return pile;
}

// A random cluster of n spheres at packing fraction ~0.5 in the middle of a large box, with
// random velocities and spins; no bed.
inline ParticleStore gasCluster(int n, double side, std::uint64_t seed, double speed) {
  Random rng(seed);
  ParticleStore p;
  const int perSide = static_cast<int>(std::ceil(std::cbrt(static_cast<double>(n))));
  const double a = side / perSide;
  for (int k = 0; k < n; ++k) {
    const int ix = k % perSide, iy = (k / perSide) % perSide, iz = k / (perSide * perSide);
    p.add(k + 1, ParticleType::Mobile, 20.0 + a * ix + rng.uniform(-0.02, 0.02),
          20.0 + a * iy + rng.uniform(-0.02, 0.02), 20.0 + a * iz + rng.uniform(-0.02, 0.02));
    p.vx.back() = speed * rng.uniform(-1, 1);
    p.vy.back() = speed * rng.uniform(-1, 1);
    p.vz.back() = speed * rng.uniform(-1, 1);
    p.wx.back() = speed * rng.uniform(-1, 1);
    p.wy.back() = speed * rng.uniform(-1, 1);
    p.wz.back() = speed * rng.uniform(-1, 1);
  }
  return p;
}

inline std::size_t slotOfId(const ParticleStore& p, std::int32_t id) {
  for (std::size_t k = 0; k < p.size(); ++k)
    if (p.id[k] == id)
      return k;
  return p.size();
}

} // namespace chute::test
