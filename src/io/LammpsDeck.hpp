// A LAMMPS input deck (pair gran/hertz/history or gran/hooke/history) equivalent to a chute run.
#pragma once

#include <limits>
#include <string>

#include "sim/SimulationParams.hpp"

namespace chute {

struct DeckOptions {
  std::string dataFile = "state.data"; // read_data target, relative to the deck
  long long steps = 1000;
  long long thermoEvery = 1000;
  std::string dumpFile;    // empty: no dump; else id type x y z v omega f, sorted by id, %.17g
  long long dumpEvery = 0; // 0: dump only at the end
  // The plate under the bed (Simulation::floorZ, the level of the centres it holds): fix wall/gran
  // with the pair's law and no friction, its plane one radius lower; -inf (no bed) writes none.
  double floorZ = -std::numeric_limits<double>::infinity();
};

// LAMMPS's Hertz prefactor is sqrt(delta R_i R_j/(R_i+R_j)) = sqrt(delta)/2 at d = 1, where
// chute (the paper) uses sqrt(delta/d): the deck doubles k_n, k_t, gamma_n and gamma_t for Hertz.
std::string lammpsDeck(const SimulationParams& p, const DeckOptions& o);

} // namespace chute
