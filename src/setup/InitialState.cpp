// Bed + pile construction from one seeded generator, or reading the init file.
#include "setup/InitialState.hpp"

#include "io/LammpsData.hpp"
#include "setup/Random.hpp"

namespace chute {

ParticleStore makeInitialState(RunConfig& c) {
  if (!c.init.empty()) {
    LammpsState st = readLammpsData(c.init);
    c.sim.box = st.box;
    return std::move(st.particles);
  }
  Random rng(c.seed);
  ParticleStore store;
  const double bedTop = buildRoughBed(c.bed, c.sim.box, rng, store, 1);
  const auto nextId = static_cast<std::int32_t>(store.size() + 1);
  buildPile(c.pile, c.sim.box, bedTop, rng, store, nextId);
  return store;
}

} // namespace chute
