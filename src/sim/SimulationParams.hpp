// Everything that defines the dynamics of a run: contact law, gravity, time step, box, lists.
#pragma once

#include "kernels/ContactKernel.hpp"
#include "model/ContactParams.hpp"
#include "neighbours/CellList.hpp"
#include "particles/PeriodicBox.hpp"

namespace chute {

struct SimulationParams {
  ContactParams contact;
  PeriodicBox box;
  double dt = 1.0e-4;     // tau
  double thetaDeg = 24.0; // tilt of gravity towards +x, degrees
  double gravity = 1.0;   // |g| in units of g (0 switches gravity off, for tests)
  double skin = 0.1;      // Verlet skin, d; see driftNeedsRebuild
  int reorderEvery = 1;   // reorder into cell order at every k-th rebuild (bin only between)
  CellOrder cellOrder = CellOrder::Rows;
  ContactKernel kernel = ContactKernel::Blocked; // the reference kernel only to check or gate
  double globalDamping = 0.0; // viscous drag rate on velocities and spins, sqrt(g/d) (paper fn. 5)
};

} // namespace chute
