// The run driver: the step loop with thermo, dumps and progress, then the run folder's outputs.
#include "app/RunCommand.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <omp.h>

#include "analysis/InRunAnalysis.hpp"
#include "app/ProgressBar.hpp"
#include "config/RunConfig.hpp"
#include "io/AtomicFile.hpp"
#include "io/DumpWriter.hpp"
#include "io/LammpsData.hpp"
#include "io/LammpsDeck.hpp"
#include "io/ThermoWriter.hpp"
#include "setup/InitialState.hpp"
#include "sim/Observables.hpp"
#include "sim/Simulation.hpp"

namespace fs = std::filesystem;

namespace chute {

void prepareRunFolder(const std::string& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec))
      throw std::runtime_error(fmt::format("--out {}: exists and is not a folder", dir));
    if (!fs::is_empty(dir, ec))
      throw std::runtime_error(
          fmt::format("--out {}: folder is not empty; refusing to overwrite an earlier run", dir));
  }
  fs::create_directories(dir, ec);
  if (ec)
    throw std::runtime_error(fmt::format("--out {}: cannot create folder: {}", dir, ec.message()));
}

namespace {
void checkSane(const Observables& o, double t) {
  // Grains falling from the top of the pile reach a few sqrt(g d); 1e4 m g d per grain means
  // contacts were not resolved and energy came from nowhere.
  if (!std::isfinite(o.keTrans) || !std::isfinite(o.keRot) || o.keTrans > 1e4)
    throw std::runtime_error(fmt::format(
        "simulation blew up at t = {:.4g} tau (kinetic energy per sphere {:.3g} m g d): reduce dt "
        "or kn",
        t, o.keTrans));
}
} // namespace

int runCommand(Settings& settings, const RunOptions& opt) {
  RunConfig cfg = RunConfig::from(settings);
  ParticleStore initial = makeInitialState(cfg); // reads init before anything is written
  prepareRunFolder(opt.outDir);
  const fs::path out(opt.outDir);
  writeFileAtomically((out / "config.toml").string(),
                      [&](std::ostream& o) { o << settings.toToml(); });

  if (!opt.quiet)
    std::cerr << fmt::format("chute {}: {} spheres ({} mobile), box {} x {} d, theta = {} deg, "
                             "{} threads, run folder {}\n",
                             CHUTE_VERSION, initial.size(), initial.mobileCount(), cfg.sim.box.lx,
                             cfg.sim.box.ly, cfg.sim.thetaDeg, omp_get_max_threads(), opt.outDir);
  Simulation sim(cfg.sim, std::move(initial));
  ThermoWriter thermo((out / "thermo.csv").string());
  DumpWriter dump((out / "dump.lammpstrj").string());
  // Analysis samples (src/analysis): const reads of sim between steps, never inside one.
  InRunAnalysis analysis(opt.outDir, cfg.analyzeEvery, cfg.analyzeFrom, cfg.sim.dt,
                         analysisParamsFor(cfg));

  const auto steps = static_cast<std::int64_t>(std::llround(cfg.time / cfg.sim.dt));
  const auto thermoSteps =
      std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(cfg.thermoEvery / cfg.sim.dt)));
  const auto dumpSteps =
      cfg.dumpEvery > 0
          ? std::max<std::int64_t>(1, static_cast<std::int64_t>(std::llround(cfg.dumpEvery / cfg.sim.dt)))
          : 0;
  ProgressBar bar(steps, !opt.quiet);
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto lastTime = start;
  std::int64_t lastStep = 0;
  double rate = 0;
  Observables obs = measure(sim, cfg.bulk);
  thermo.write({0, 0.0, obs, sim.rebuildCount(), 0.0, sim.params().thetaDeg});
  dump.write(0, sim.particles(), sim.params().box);

  for (std::int64_t s = 1; s <= steps; ++s) {
    sim.step();
    if (s % thermoSteps == 0 || s == steps) {
      const auto now = Clock::now();
      const double dtWall = std::chrono::duration<double>(now - lastTime).count();
      rate = dtWall > 0 ? static_cast<double>(s - lastStep) / dtWall : 0.0;
      lastTime = now;
      lastStep = s;
      obs = measure(sim, cfg.bulk);
      thermo.write({s, sim.time(), obs, sim.rebuildCount(), rate, sim.params().thetaDeg});
      checkSane(obs, sim.time());
      bar.update(s, fmt::format("t={:.2f} KE={:.3g}", sim.time(), obs.keTrans));
    }
    if (dumpSteps > 0 && s % dumpSteps == 0 && s != steps)
      dump.write(s, sim.particles(), sim.params().box);
    if (analysis.due(s)) // the last step's particle frame is the final dump below
      analysis.sample(sim, dump, (dumpSteps > 0 && s % dumpSteps == 0) || s == steps);
  }
  dump.write(sim.stepCount(), sim.particles(), sim.params().box);
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();

  writeLammpsData((out / "final.data").string(), sim.particles(), sim.params().box);
  DeckOptions deck;
  deck.dataFile = "final.data";
  deck.steps = 10000;
  deck.thermoEvery = 1000;
  writeFileAtomically((out / "in.lammps").string(),
                      [&](std::ostream& o) { o << lammpsDeck(sim.params(), deck); });

  const double nMobile = static_cast<double>(sim.particles().mobileCount());
  const double stepsPerSec = wall > 0 ? static_cast<double>(steps) / wall : 0.0;
  nlohmann::json js = {
      {"simulated_time_tau", sim.time()},
      {"steps", sim.stepCount()},
      {"wall_seconds", wall},
      {"steps_per_second", stepsPerSec},
      {"particle_steps_per_second", stepsPerSec * static_cast<double>(sim.particles().size())},
      {"threads", omp_get_max_threads()},
      {"mobile_spheres", nMobile},
      {"bed_spheres", sim.particles().size() - sim.particles().mobileCount()},
      {"theta_deg", sim.params().thetaDeg},
      {"ke_trans_per_sphere_mgd", obs.keTrans},
      {"ke_rot_per_sphere_mgd", obs.keRot},
      {"phi_bulk", obs.phiBulk},
      {"vx_mean", obs.meanVx},
      {"surface_height_d", obs.surface},
      {"bed_top_d", obs.bedTop},
      {"contacts", obs.contacts},
      {"neighbour_rebuilds", sim.rebuildCount()},
  };
  writeFileAtomically((out / "summary.json").string(), [&](std::ostream& o) { o << js.dump(2) << "\n"; });

  std::cout << fmt::format(
      "simulated {:.3f} tau in {} steps, {:.1f} s wall, {:.0f} steps/s ({:.3g} particle-steps/s)\n"
      "KE per sphere {:.4g} m g d (translational), {:.4g} (rotational)\n"
      "bulk packing fraction {:.4f}, mean flow velocity {:.4g} sqrt(g d), pile height {:.2f} d\n"
      "{} contacts, {} neighbour rebuilds; outputs in {}\n",
      sim.time(), sim.stepCount(), wall, stepsPerSec,
      stepsPerSec * static_cast<double>(sim.particles().size()), obs.keTrans, obs.keRot,
      obs.phiBulk, obs.meanVx, obs.surface - obs.bedTop, obs.contacts, sim.rebuildCount(),
      opt.outDir);
  const std::string analysisText = analysis.finish();
  std::cout << analysisText;

  if (opt.plots) {
    const std::string script = std::string(CHUTE_SOURCE_DIR) + "/tools/plot_run.py";
    if (fs::exists(script)) {
      const std::string cmd = fmt::format("/usr/bin/python3 '{}' '{}' > /dev/null 2>&1", script,
                                          opt.outDir);
      if (std::system(cmd.c_str()) == 0)
        std::cout << fmt::format("plots: {}/thermo.png\n", opt.outDir);
      else
        std::cerr << "note: plotting skipped (needs /usr/bin/python3 with matplotlib)\n";
    }
    if (!analysisText.empty() && drawAnalysisPlots(opt.outDir))
      std::cout << fmt::format("plots: {}/analysis_*.png\n", opt.outDir);
  }
  return 0;
}

} // namespace chute
