// Particle snapshots in LAMMPS dump text format (id type x y z vx vy vz wx wy wz radius), which
// OVITO and LAMMPS's own tools read.
#pragma once

#include <fstream>
#include <string>

#include "particles/ParticleStore.hpp"
#include "particles/PeriodicBox.hpp"

namespace chute {

class DumpWriter {
public:
  explicit DumpWriter(const std::string& path); // throws naming the file if it cannot be opened
  void write(std::int64_t step, const ParticleStore& store, const PeriodicBox& box);

private:
  std::string path_;
  std::ofstream out_;
};

} // namespace chute
