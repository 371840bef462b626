// Bed + pile construction from one seeded generator, or reading the init file.
#include "setup/InitialState.hpp"

#include "config/Settings.hpp"
#include "io/Checkpoint.hpp"
#include "io/LammpsData.hpp"
#include "setup/Random.hpp"

namespace chute {

InitialState makeInitialState(RunConfig& c) {
  InitialState s;
  if (!c.init.empty() && isCheckpointFile(c.init)) {
    Checkpoint ck = readCheckpoint(c.init);
    Settings from; // the box is the checkpoint run's, as a data file's box is the file's
    from.loadTomlText(ck.configToml, c.init);
    c.sim.box.lx = from.real("lx");
    c.sim.box.ly = from.real("ly");
    s.exact = std::move(ck.state);
    return s;
  }
  if (!c.init.empty()) {
    LammpsState st = readLammpsData(c.init);
    c.sim.box = st.box;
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
  st.thetaDeg = params.thetaDeg;
  st.globalDamping = params.globalDamping;
  Simulation sim(params, std::move(st));
  sim.refresh();
  return sim;
}

} // namespace chute
