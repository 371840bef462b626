// Per-contact snapshots in LAMMPS `dump local` text style, one frame per call, which OVITO
// loads as bonds (Load trajectory / LAMMPS dump local) to draw force chains.
#pragma once

#include <fstream>
#include <string>

#include "sim/Snapshot.hpp"

namespace chute {

// Frame layout:
//   ITEM: TIMESTEP / step / ITEM: NUMBER OF ENTRIES / n / ITEM: BOX BOUNDS pp pp fm / 3 lines /
//   ITEM: ENTRIES id1 id2 bx by bz fnx fny fnz ftx fty ftz fn ft overlap plastic
// One row per touching pair with id1 < id2: branch vector b = r_id1 - r_id2 (nearest image),
// normal and tangential parts of the force on id1 (m g), fn = signed normal force (positive
// repulsive), ft = |F_t|, overlap = d - |b|, plastic = the contact law's Coulomb flag (0/1).
// Ten significant digits, so zeta = ft / (mu |fn|) keeps about nine.
class ContactDumpWriter {
public:
  explicit ContactDumpWriter(const std::string& path); // appends; throws naming the file
  void write(const Snapshot& s);
  static const char* columns();

private:
  std::string path_;
  std::ofstream out_;
};

} // namespace chute
