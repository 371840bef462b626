// Exact checkpoints: the whole SimulationState plus the run's configuration and output offsets,
// in a checksummed binary file written atomically.
#pragma once

#include <cstdint>
#include <string>

#include "sim/Simulation.hpp"

namespace chute {

struct Checkpoint {
  std::string configToml;         // the effective configuration of the run
  std::string protocolState;      // opaque text owned by the protocol driver (may be empty)
  std::uint64_t thermoBytes = 0;  // length of thermo.csv when the checkpoint was taken
  std::uint64_t dumpBytes = 0;    // length of dump.lammpstrj when the checkpoint was taken
  std::uint64_t contactBytes = 0; // length of dump.contacts when the checkpoint was taken
  SimulationState state;
  // The accumulated analysis of the angle being averaged (Analysis::saveState), or empty.
  std::string analysisState;
};

// Temporary file, fsync, rename: a kill at any moment leaves the previous checkpoint intact.
void writeCheckpoint(const std::string& path, const Checkpoint& c);

// Throws std::runtime_error with a one-line message naming the file when it is missing, not a
// chute checkpoint, of another version, truncated, or fails its checksum; or when its records
// promise more than the file holds (refused before anything is reserved) or its state is not
// one a Simulation can take: ids outside 1 to 2^31 - 1 or repeated, types other than mobile and
// bed (or an inverse mass not the type's), non-finite numbers, pairs not i < j < particles or
// repeated, contact flags other than 0 and 1.
Checkpoint readCheckpoint(const std::string& path);

// Whether the file begins as a chute checkpoint does (false when it cannot be read).
bool isCheckpointFile(const std::string& path);

} // namespace chute
