// States the benchmarks run on: the paper's N = 8000 chute flowing at 24 degrees, and periodic
// tilings of it for larger bases at the same height.
#pragma once

#include "io/LammpsData.hpp"
#include "sim/Simulation.hpp"

namespace chute::bench {

// The N = 8000 flow state: read from CHUTE_BENCH_STATE (a LAMMPS data file) when set, else
// generated once (bed, pile, 8 tau of flow at 24 degrees: about a minute on 2 cores) and cached
// as chute-bench-flow24.data in the working directory.
const LammpsState& flowState();

// The flow state repeated kx times along x and ky times along y (ids renumbered), as a
// Simulation with the paper's parameters at 24 degrees, run for a few steps so that contact
// history is populated.
Simulation tiledFlow(int kx, int ky, int reorderEvery = 1, CellOrder order = CellOrder::Rows);

} // namespace chute::bench
