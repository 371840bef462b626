// Generation of the LAMMPS deck text.
#include "io/LammpsDeck.hpp"

#include <cmath>

#include <fmt/format.h>

#include "model/Units.hpp"

namespace chute {

std::string lammpsDeck(const SimulationParams& p, const DeckOptions& o) {
  const bool hertz = p.contact.model == ContactModel::Hertz;
  const double scale = hertz ? 2.0 : 1.0;
  std::string s;
  auto add = [&](const std::string& line) { s += line + "\n"; };
  add("# LAMMPS input equivalent to a chute run (written by chute). Units: d = m = g = 1.");
  add(fmt::format("# Hertz prefactors differ by 2 (LAMMPS sqrt(delta/4) vs chute sqrt(delta/d)), "
                  "so k_n, k_t, gamma_n, gamma_t are x{}.",
                  scale));
  add("units lj");
  add("atom_style sphere");
  add("dimension 3");
  add("boundary p p fm");
  add("newton off");
  // Split the ranks over x and y only: the pile is dense at the bed and dilute at the top, so
  // LAMMPS's default cut across the tallest side (z) leaves one rank most of the pairs (2 ranks
  // on the N = 8000 flow at 24 deg: 9% slower soft, 2x slower at k_n = 2e7).
  add("processors * * 1");
  add("comm_modify vel yes");
  add(fmt::format("read_data {}", o.dataFile));
  add("group mobile type 1");
  add("group bed type 2");
  add(fmt::format("neighbor {:.17g} bin", p.skin));
  add("neigh_modify delay 0 every 1 check yes exclude type 2 2");
  add(fmt::format("pair_style {} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} 1",
                  hertz ? "gran/hertz/history" : "gran/hooke/history", scale * p.contact.kn,
                  scale * p.contact.kt, scale * p.contact.gammaN, scale * p.contact.gammaT,
                  p.contact.mu));
  add("pair_coeff * *");
  add(fmt::format("timestep {:.17g}", p.dt));
  add("fix integrate mobile nve/sphere");
  // fix freeze makes a bed sphere infinitely heavy in the law (m_eff = m against it); without
  // it the bed, never integrated, stays put with its mass m, and m_eff = m/2 as in the paper.
  if (p.contact.bedInvMass == 0.0)
    add("fix freezebed bed freeze");
  else
    add("# the bed is not integrated, so it stays at rest, with m_eff = m/2 in its contacts");
  // LAMMPS's wall contact has the prefactor sqrt(delta R) = sqrt(delta/2) for d = 1, chute's
  // plateForce sqrt(2 delta/d): the same factor 2 as between spheres.
  if (std::isfinite(o.floorZ))
    add(fmt::format("fix plate mobile wall/gran {} {:.17g} 0 {:.17g} 0 0 0 zplane {:.17g} NULL",
                    hertz ? "hertz/history" : "hooke", scale * p.contact.kn,
                    scale * p.contact.gammaN, o.floorZ - kRadius));
  add(fmt::format("fix grav mobile gravity {:.17g} chute {:.17g}", p.gravity, p.thetaDeg));
  if (p.globalDamping > 0) {
    add("# chute also damps spins at the same rate; LAMMPS's fix viscous damps translation only.");
    add(fmt::format("fix damp mobile viscous {:.17g}", p.globalDamping));
  }
  add("compute rke mobile erotate/sphere");
  add("thermo_style custom step atoms ke c_rke");
  add(fmt::format("thermo {}", o.thermoEvery));
  add("thermo_modify norm no lost error");
  if (!o.dumpFile.empty()) {
    add(fmt::format(
        "dump final all custom {} {} id type x y z vx vy vz omegax omegay omegaz fx fy fz",
        o.dumpEvery > 0 ? o.dumpEvery : o.steps, o.dumpFile));
    add("dump_modify final sort id format float %.17g");
  }
  add(fmt::format("run {}", o.steps));
  return s;
}

} // namespace chute
