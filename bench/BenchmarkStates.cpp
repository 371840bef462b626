// Generation, caching and tiling of benchmark states.
#include "BenchmarkStates.hpp"

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "app/InitialState.hpp"
#include "config/RunConfig.hpp"

namespace chute::bench {

namespace {
SimulationParams paperParams(const PeriodicBox& box) {
  Settings s;
  RunConfig c = RunConfig::from(s);
  c.sim.box = box;
  return c.sim;
}
} // namespace

const LammpsState& flowState() {
  static const LammpsState state = [] {
    const char* env = std::getenv("CHUTE_BENCH_STATE");
    const std::string path = env ? env : "chute-bench-flow24.data";
    if (!std::filesystem::exists(path)) {
      std::cerr << "chute_bench: generating the N = 8000 flow state (8 tau at 24 degrees) into "
                << path << "\n";
      Settings s;
      RunConfig c = RunConfig::from(s);
      ParticleStore p = makeInitialState(c).particles;
      Simulation sim(c.sim, std::move(p));
      sim.run(80000);
      writeLammpsData(path, sim.particles(), sim.params().box);
    }
    return readLammpsData(path);
  }();
  return state;
}

Simulation tiledFlow(int kx, int ky, int reorderEvery, CellOrder order) {
  const LammpsState& base = flowState();
  ParticleStore p;
  p.reserve(base.particles.size() * static_cast<std::size_t>(kx * ky));
  std::int32_t next = 1;
  for (int ix = 0; ix < kx; ++ix)
    for (int iy = 0; iy < ky; ++iy)
      for (std::size_t k = 0; k < base.particles.size(); ++k) {
        const auto& b = base.particles;
        p.add(next++, b.type[k], b.x[k] + ix * base.box.lx, b.y[k] + iy * base.box.ly, b.z[k]);
        p.vx.back() = b.vx[k], p.vy.back() = b.vy[k], p.vz.back() = b.vz[k];
        p.wx.back() = b.wx[k], p.wy.back() = b.wy[k], p.wz.back() = b.wz[k];
      }
  PeriodicBox box{base.box.lx * kx, base.box.ly * ky};
  SimulationParams params = paperParams(box);
  params.reorderEvery = reorderEvery;
  params.cellOrder = order;
  Simulation sim(params, std::move(p));
  sim.run(20);
  return sim;
}

} // namespace chute::bench
