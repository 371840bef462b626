// The typed view of a run's settings: what the simulation, the setup and the output need.
#pragma once

#include <string>

#include "config/Settings.hpp"
#include "protocol/TiltProtocol.hpp"
#include "setup/PileBuilder.hpp"
#include "setup/RoughBed.hpp"
#include "sim/Observables.hpp"
#include "sim/SimulationParams.hpp"

namespace chute {

struct RunConfig {
  SimulationParams sim;
  RoughBedParams bed;
  PileParams pile;
  BulkRegion bulk;
  double time = 30;         // tau
  double thermoEvery = 0.1; // tau
  double dumpEvery = 5;     // tau
  std::uint64_t seed = 1;
  std::string init;            // LAMMPS data file, or empty to build bed and pile
  double analyzeEvery = 2;     // tau between analysis samples, 0 = off
  double analyzeFrom = 10;     // tau of the first analysis sample
  double checkpointEvery = 10; // tau between exact checkpoints, 0 = off
  TiltProtocolParams protocol; // the sweep's angles, windows, criteria and thresholds
  // The sweep's stiff point at the lowest listed angle that flowed steadily (paper, Fig. 4 "*").
  bool stiffPoint = true;
  double stiffKn = 2e7; // m g/d
  double stiffKt = 0;   // m g/d (2/7 stiffKn unless set)

  // Validates combinations of settings (each one is range-checked by Settings already) and
  // resolves derived defaults (k_t = 2/7 k_n), which it writes back into settings.
  static RunConfig from(Settings& settings);
};

// A run's settings read back from their saved text (a checkpoint's configuration), validated
// and completed as a fresh run's are, with their typed view; file names the source in errors.
struct SavedSettings {
  Settings settings;
  RunConfig cfg;
};
SavedSettings settingsFromToml(const std::string& toml, const std::string& file);

// The settings of the stiff point derived from a sweep's (validated) settings: kn = stiff_kn,
// kt = stiff_kt (2/7 stiff_kn unless set), dt scaled by sqrt(kn / stiff_kn) so that a contact
// lasts as many steps as before or more (a Hertz contact lasts ~ k_n^(-2/5)), the damping
// gamma_n, gamma_t unchanged.
Settings stiffSettings(const Settings& sweep);
// The stiff point's time step: dt sqrt(kn / stiff_kn).
double stiffTimeStep(double dt, double kn, double stiffKn);
// Whether the cell list accepts side as lx or ly: CellList::kMinCellsAcross cells of
// side d + skin, so that no pair is seen twice through the periodic images. The test is the
// cell list's own, so that a box the settings pass never fails there.
bool fitsCellList(double side, double skin);
// The smallest side that fits, for messages.
double minBoxSide(double skin);

} // namespace chute
