// Bed + pile construction from one seeded generator, or reading the init file.
#include "app/InitialState.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "config/Settings.hpp"
#include "io/Checkpoint.hpp"
#include "io/LammpsData.hpp"
#include "setup/Random.hpp"

namespace chute {

namespace {
// The file's box replaces the checked lx, ly, so it must pass the same test against the skin.
void checkBox(const RunConfig& c, const std::string& file) {
  for (auto [axis, len] : {std::pair{"lx", c.sim.box.lx}, std::pair{"ly", c.sim.box.ly}})
    if (!fitsCellList(len, c.sim.skin))
      throw std::invalid_argument(fmt::format(
          "{}: box {} = {} d, expected at least 3 neighbour cells, {} d (3 x (1 + skin))", file,
          axis, len, minBoxSide(c.sim.skin)));
}
} // namespace

InitialState makeInitialState(RunConfig& c) {
  InitialState s;
  if (!c.init.empty() && isCheckpointFile(c.init)) {
    Checkpoint ck = readCheckpoint(c.init);
    Settings from; // the box is the checkpoint run's, as a data file's box is the file's
    from.loadTomlText(ck.configToml, c.init);
    c.sim.box.lx = from.real("lx");
    c.sim.box.ly = from.real("ly");
    checkBox(c, c.init);
    s.exact = std::move(ck.state);
    return s;
  }
  if (!c.init.empty()) {
    LammpsState st = readLammpsData(c.init);
    c.sim.box = st.box;
    checkBox(c, c.init);
    s.particles = std::move(st.particles);
    return s;
  }
  Random rng(c.seed);
  const double bedTop = buildRoughBed(c.bed, c.sim.box, rng, s.particles, 1);
  const auto nextId = static_cast<std::int32_t>(s.particles.size() + 1);
  buildPile(c.pile, c.sim.box, bedTop, rng, s.particles, nextId);
  return s;
}

Simulation startSimulation(const SimulationParams& params, InitialState initial) {
  if (!initial.exact)
    return Simulation(params, std::move(initial.particles));
  SimulationState st = std::move(*initial.exact);
  st.step = 0;
  st.rebuilds = 0; // as a fresh run counts them, for the thermo table and LAMMPS comparisons
  st.thetaDeg = params.thetaDeg;
  st.globalDamping = params.globalDamping;
  Simulation sim(params, std::move(st));
  sim.refresh();
  return sim;
}

} // namespace chute
