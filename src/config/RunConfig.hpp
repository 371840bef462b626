// The typed view of a run's settings: what the simulation, the setup and the output need.
#pragma once

#include <string>

#include "config/Settings.hpp"
#include "setup/PileBuilder.hpp"
#include "setup/RoughBed.hpp"
#include "sim/Observables.hpp"
#include "protocol/TiltProtocol.hpp"
#include "sim/SimulationParams.hpp"

namespace chute {

struct RunConfig {
  SimulationParams sim;
  RoughBedParams bed;
  PileParams pile;
  BulkRegion bulk;
  double time = 30;         // tau
  double thermoEvery = 0.1; // tau
  double dumpEvery = 5;    // tau
  std::uint64_t seed = 1;
  std::string init;        // LAMMPS data file, or empty to build bed and pile
  double analyzeEvery = 2; // tau between analysis samples, 0 = off
  double analyzeFrom = 10; // tau of the first analysis sample
  double checkpointEvery = 10; // tau between exact checkpoints, 0 = off
  TiltProtocolParams protocol; // the sweep's angles, windows, criteria and thresholds

  // Validates combinations of settings (each one is range-checked by Settings already) and
  // resolves derived defaults (k_t = 2/7 k_n), which it writes back into settings.
  static RunConfig from(Settings& settings);
};

} // namespace chute
