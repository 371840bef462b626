// The run folder's writer and the run, sweep and resume commands built on it.
#include "app/RunSession.hpp"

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

#include "analysis/AnalysisReport.hpp"
#include "analysis/Snapshot.hpp"
#include "app/AnalyzeCommand.hpp"
#include "io/AtomicFile.hpp"
#include "io/Checkpoint.hpp"
#include "io/LammpsData.hpp"
#include "io/LammpsDeck.hpp"
#include "setup/InitialState.hpp"
#include "sim/Observables.hpp"

namespace fs = std::filesystem;

namespace chute {

namespace {
constexpr const char* kCheckpoint = "checkpoint.chk";
constexpr const char* kThermo = "thermo.csv";
constexpr const char* kDump = "dump.lammpstrj";
constexpr const char* kContacts = "dump.contacts";
constexpr const char* kRunProtocol = "run"; // protocol state of a plain run's checkpoints

std::int64_t toSteps(double tau, double dt) {
  return tau > 0 ? std::max<std::int64_t>(1, std::llround(tau / dt)) : 0;
}

void checkSane(const Observables& o, double t) {
  // Grains falling from the top of the pile reach a few sqrt(g d); 1e4 m g d per grain means
  // contacts were not resolved and energy came from nowhere.
  if (!std::isfinite(o.keTrans) || !std::isfinite(o.keRot) || o.keTrans > 1e4)
    throw std::runtime_error(fmt::format(
        "simulation blew up at t = {:.4g} tau (kinetic energy per sphere {:.3g} m g d): reduce dt "
        "or kn",
        t, o.keTrans));
}

std::uint64_t fileBytes(const fs::path& p) {
  std::error_code ec;
  const auto n = fs::file_size(p, ec);
  return ec ? 0 : n;
}

std::string angleFolder(const AngleResult& r) {
  return fmt::format("angle_{:05.2f}_{}", r.thetaDeg, toString(r.state));
}

bool runPlot(const std::string& script, const std::string& dir) {
  const std::string path = std::string(CHUTE_SOURCE_DIR) + "/tools/" + script;
  if (!fs::exists(path))
    return false;
  return std::system(fmt::format("/usr/bin/python3 '{}' '{}' > /dev/null 2>&1", path, dir).c_str()) == 0;
}
} // namespace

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

RunSession::RunSession(Settings settings, RunConfig cfg, RunOptions opt, Mode mode, bool resumed,
                       std::int64_t totalSteps)
    : settings_(std::move(settings)), cfg_(std::move(cfg)), opt_(std::move(opt)), mode_(mode),
      resumed_(resumed), dir_(opt_.outDir), bar_(totalSteps, !opt_.quiet),
      thermoSteps_(toSteps(cfg_.thermoEvery, cfg_.sim.dt)),
      dumpSteps_(toSteps(cfg_.dumpEvery, cfg_.sim.dt)),
      checkpointSteps_(toSteps(cfg_.checkpointEvery, cfg_.sim.dt)) {
  const fs::path out(dir_);
  thermo_ = std::make_unique<ThermoWriter>((out / kThermo).string(), resumed_);
  dump_ = std::make_unique<DumpWriter>((out / kDump).string());
  if (mode_ == Mode::Run)
    inRun_ = std::make_unique<InRunAnalysis>(dir_, cfg_.analyzeEvery, cfg_.analyzeFrom,
                                             cfg_.sim.dt, analysisParamsFor(cfg_));
}

void RunSession::begin(const Simulation& sim) {
  thermo_->write({sim.stepCount(), sim.time(), measure(sim, cfg_.bulk), sim.rebuildCount(), 0.0,
                  sim.params().thetaDeg});
  dump_->write(sim.stepCount(), sim.particles(), sim.params().box);
}

void RunSession::advance(Simulation& sim, std::int64_t steps, const std::string& stage) {
  using Clock = std::chrono::steady_clock;
  auto last = Clock::now();
  std::int64_t lastStep = sim.stepCount();
  for (std::int64_t k = 0; k < steps; ++k) {
    const auto t0 = Clock::now();
    sim.step();
    wall_ += std::chrono::duration<double>(Clock::now() - t0).count();
    ++stepsDone_;
    const std::int64_t s = sim.stepCount();
    if (s % thermoSteps_ == 0) {
      const auto now = Clock::now();
      const double dtWall = std::chrono::duration<double>(now - last).count();
      const double rate = dtWall > 0 ? static_cast<double>(s - lastStep) / dtWall : 0.0;
      last = now;
      lastStep = s;
      const Observables obs = measure(sim, cfg_.bulk);
      thermo_->write({s, sim.time(), obs, sim.rebuildCount(), rate, sim.params().thetaDeg});
      checkSane(obs, sim.time());
      bar_.update(stepsDone_, fmt::format("t={:.2f} KE={:.3g} {}", sim.time(), obs.keTrans, stage));
    }
    const bool dumped = dumpSteps_ > 0 && s % dumpSteps_ == 0;
    if (dumped)
      dump_->write(s, sim.particles(), sim.params().box);
    if (inRun_ && inRun_->due(s))
      inRun_->sample(sim, *dump_, dumped);
    if (mode_ == Mode::Run)
      maybeCheckpoint(sim, kRunProtocol);
  }
}

void RunSession::sample(const Simulation& sim, double thetaDeg, AngleState) {
  if (!angleAnalysis_) {
    AnalysisParams p = analysisParamsFor(cfg_);
    angleAnalysis_.emplace(p);
  }
  (void)thetaDeg; // the snapshot carries the tilt
  angleAnalysis_->add(takeSnapshot(sim));
}

void RunSession::angleDone(const AngleResult& r) {
  rows_.push_back(r);
  const fs::path folder = fs::path(dir_) / angleFolder(r);
  fs::create_directories(folder);
  if (angleAnalysis_ && angleAnalysis_->frames() > 0) {
    rowAnalysis_.push_back(angleAnalysis_->results());
    writeAnalysisReport(folder.string(), rowAnalysis_.back(),
                        {{"mode", "sweep"}, {"theta_deg", r.thetaDeg}, {"state", toString(r.state)}});
  } else {
    rowAnalysis_.emplace_back();
  }
  angleAnalysis_.reset();
  writeSweepTable();
  if (!opt_.quiet)
    std::cerr << fmt::format("\nangle {:g} deg: {} after {:g} tau, KE {:.4g} +- {:.2g}, phi {:.4f} "
                             "+- {:.4f}\n",
                             r.thetaDeg, toString(r.state), r.tSteady, r.ke, r.keErr, r.phi,
                             r.phiErr);
}

void RunSession::restoreRows(const std::vector<AngleResult>& rows) {
  rows_ = rows;
  // The analysis of earlier angles is in their folders already; the table keeps their rows.
  rowAnalysis_.assign(rows.size(), AnalysisResults{});
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const fs::path json = fs::path(dir_) / angleFolder(rows[k]) / kAnalysisJson;
    if (!fs::exists(json))
      continue;
    try {
      std::ifstream in(json);
      const auto js = nlohmann::json::parse(in);
      auto& c = rowAnalysis_[k].contacts;
      auto est = [&](const char* key, Estimate& e) {
        if (js.contains(key) && js[key].is_object()) {
          if (js[key]["value"].is_number())
            e.value = js[key]["value"].get<double>();
          if (js[key]["error"].is_number())
            e.error = js[key]["error"].get<double>();
        }
      };
      est("z_c", c.zc);
      est("n_c", c.nc);
      est("s_c", c.sc);
      rowAnalysis_[k].frames = 1;
    } catch (const std::exception&) {
      // The row itself is kept; only its contact columns stay empty.
    }
  }
}

void RunSession::writeSweepTable() const {
  writeFileAtomically((fs::path(dir_) / "sweep.csv").string(), [&](std::ostream& o) {
    o << "# one row per tilt angle: state, time waited or relaxed (tau), block-averaged KE per "
         "sphere (m g d) and bulk phi, and the bulk contact statistics (z_c with bed contacts and "
         "rattlers, n_c at zeta >= 1 - 1e-6, s_c = (3 - n_c) z_c / 2)\n";
    o << "theta,state,t_wait,ke,ke_err,phi,phi_err,configurations,z_c,z_c_err,n_c,n_c_err,s_c,"
         "s_c_err\n";
    for (std::size_t k = 0; k < rows_.size(); ++k) {
      const AngleResult& r = rows_[k];
      const auto& c = rowAnalysis_[k].contacts;
      o << fmt::format("{},{},{},{:.8g},{:.3g},{:.6f},{:.2g},{},{:.5f},{:.2g},{:.5f},{:.2g},{:.5f},"
                       "{:.2g}\n",
                       r.thetaDeg, toString(r.state), r.tSteady, r.ke, r.keErr, r.phi, r.phiErr,
                       r.configurations, c.zc.value, c.zc.error, c.nc.value, c.nc.error,
                       c.sc.value, c.sc.error);
    }
  });
}

void RunSession::maybeCheckpoint(const Simulation& sim, const std::string& protocolState) {
  if (checkpointSteps_ <= 0)
    return;
  if (lastCheckpoint_ < 0) // the schedule counts from the start, or from the resumed checkpoint
    lastCheckpoint_ = resumed_ ? sim.stepCount() : 0;
  if (sim.stepCount() - lastCheckpoint_ < checkpointSteps_)
    return;
  writeCheckpoint(sim, protocolState);
}

void RunSession::writeCheckpoint(const Simulation& sim, const std::string& protocolState) {
  const fs::path out(dir_);
  Checkpoint c;
  c.configToml = settings_.toToml();
  c.protocolState = protocolState;
  c.thermoBytes = fileBytes(out / kThermo);
  c.dumpBytes = fileBytes(out / kDump);
  c.contactBytes = fileBytes(out / kContacts);
  c.state = sim.exportState();
  chute::writeCheckpoint((out / kCheckpoint).string(), c);
  lastCheckpoint_ = sim.stepCount();
}

void RunSession::finish(const Simulation& sim, const TiltProtocol* protocol) {
  const fs::path out(dir_);
  if (sim.stepCount() % thermoSteps_ != 0) // the time series ends at the last step
    thermo_->write({sim.stepCount(), sim.time(), measure(sim, cfg_.bulk), sim.rebuildCount(), 0.0,
                    sim.params().thetaDeg});
  if (dumpSteps_ == 0 || sim.stepCount() % dumpSteps_ != 0) // else advance() wrote it
    dump_->write(sim.stepCount(), sim.particles(), sim.params().box);
  bar_.update(bar_.total(), "done");
  writeLammpsData((out / "final.data").string(), sim.particles(), sim.params().box);
  DeckOptions deck;
  deck.dataFile = "final.data";
  deck.steps = 10000;
  deck.thermoEvery = 1000;
  writeFileAtomically((out / "in.lammps").string(),
                      [&](std::ostream& o) { o << lammpsDeck(sim.params(), deck); });

  const Observables obs = measure(sim, cfg_.bulk);
  const double n = static_cast<double>(sim.particles().size());
  const double rate = wall_ > 0 ? static_cast<double>(stepsDone_) / wall_ : 0.0;
  nlohmann::json js = {
      {"simulated_time_tau", sim.time()},
      {"steps", sim.stepCount()},
      {"steps_this_process", stepsDone_},
      {"step_wall_seconds", wall_},
      {"steps_per_second", rate},
      {"particle_steps_per_second", rate * n},
      {"threads", omp_get_max_threads()},
      {"mobile_spheres", sim.particles().mobileCount()},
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
      {"resumed", resumed_},
  };
  if (protocol) {
    js["theta_r_last_flowing_deg"] = protocol->lastFlowing();
    js["theta_r_first_stopped_deg"] = protocol->firstStopped();
    js["angles"] = nlohmann::json::array();
    for (const auto& r : protocol->results())
      js["angles"].push_back({{"theta", r.thetaDeg}, {"state", toString(r.state)},
                              {"t_wait", r.tSteady}, {"ke", r.ke}, {"phi", r.phi}});
  }
  writeFileAtomically((out / "summary.json").string(), [&](std::ostream& o) { o << js.dump(2) << "\n"; });

  std::cout << fmt::format(
      "simulated {:.3f} tau in {} steps ({} in this process, {:.1f} s of stepping, {:.0f} steps/s, "
      "{:.3g} particle-steps/s)\n"
      "KE per sphere {:.4g} m g d (translational), {:.4g} (rotational)\n"
      "bulk packing fraction {:.4f}, mean flow velocity {:.4g} sqrt(g d), pile height {:.2f} d\n"
      "{} contacts, {} neighbour rebuilds; outputs in {}\n",
      sim.time(), sim.stepCount(), stepsDone_, wall_, rate, rate * n, obs.keTrans, obs.keRot,
      obs.phiBulk, obs.meanVx, obs.surface - obs.bedTop, obs.contacts, sim.rebuildCount(), dir_);
  if (protocol)
    std::cout << fmt::format("angle of repose: flowing at {:g} deg, stopped at {:g} deg; table in "
                             "{}/sweep.csv\n",
                             protocol->lastFlowing(), protocol->firstStopped(), dir_);

  bool analysed = false;
  if (inRun_ && !resumed_) {
    const std::string text = inRun_->finish();
    std::cout << text;
    analysed = !text.empty();
  } else if (inRun_ && inRun_->enabled() && fs::exists(out / kContacts)) {
    // The samples of the interrupted process are in the dumps; analyse them all from there.
    AnalyzeOptions a;
    a.runDir = dir_;
    a.from = cfg_.analyzeFrom;
    a.plots = false;
    analysed = analyzeCommand(a) == 0;
  }
  if (opt_.plots) {
    if (runPlot("plot_run.py", dir_))
      std::cout << fmt::format("plots: {}/thermo.png\n", dir_);
    else
      std::cerr << "note: plotting skipped (needs /usr/bin/python3 with matplotlib)\n";
    if (analysed && drawAnalysisPlots(dir_))
      std::cout << fmt::format("plots: {}/analysis_*.png\n", dir_);
    if (protocol && runPlot("plot_sweep.py", dir_))
      std::cout << fmt::format("plots: {}/fig*.png\n", dir_);
  }
  std::error_code ec;
  fs::remove(out / kCheckpoint, ec); // a finished run needs no resume
}

namespace {
struct Prepared {
  RunConfig cfg;
  ParticleStore initial;
};

Prepared prepare(Settings& settings, const RunOptions& opt) {
  RunConfig cfg = RunConfig::from(settings);
  ParticleStore initial = makeInitialState(cfg); // reads init before anything is written
  // The box of an init file becomes the run's: config.toml (and checkpoints) then say it.
  settings.set("lx", fmt::format("{}", cfg.sim.box.lx));
  settings.set("ly", fmt::format("{}", cfg.sim.box.ly));
  prepareRunFolder(opt.outDir);
  writeFileAtomically((fs::path(opt.outDir) / "config.toml").string(),
                      [&](std::ostream& o) { o << settings.toToml(); });
  if (!opt.quiet)
    std::cerr << fmt::format("chute {}: {} spheres ({} mobile), box {} x {} d, theta = {} deg, "
                             "{} threads, run folder {}\n",
                             CHUTE_VERSION, initial.size(), initial.mobileCount(), cfg.sim.box.lx,
                             cfg.sim.box.ly, cfg.sim.thetaDeg, omp_get_max_threads(), opt.outDir);
  return {std::move(cfg), std::move(initial)};
}
} // namespace

int runCommand(Settings& settings, const RunOptions& opt) {
  Prepared p = prepare(settings, opt);
  Simulation sim(p.cfg.sim, std::move(p.initial));
  const std::int64_t steps = std::llround(p.cfg.time / p.cfg.sim.dt);
  RunSession session(settings, p.cfg, opt, RunSession::Mode::Run, false, steps);
  session.begin(sim);
  session.advance(sim, steps, "");
  session.finish(sim, nullptr);
  return 0;
}

int sweepCommand(Settings& settings, const RunOptions& opt) {
  Prepared p = prepare(settings, opt);
  p.cfg.sim.thetaDeg = p.cfg.protocol.flowAngles.front();
  Simulation sim(p.cfg.sim, std::move(p.initial));
  RunSession session(settings, p.cfg, opt, RunSession::Mode::Sweep, false, 0);
  session.begin(sim);
  TiltProtocol protocol(p.cfg.protocol, p.cfg.bulk);
  protocol.run(sim, session);
  session.finish(sim, &protocol);
  return 0;
}

int resumeCommand(const std::string& runDir, const RunOptions& optIn) {
  const fs::path dir(runDir);
  Checkpoint c = readCheckpoint((dir / kCheckpoint).string());
  Settings settings;
  settings.loadTomlText(c.configToml, (dir / kCheckpoint).string());
  RunConfig cfg = RunConfig::from(settings);
  RunOptions opt = optIn;
  opt.outDir = runDir;
  // Cut the time series and dumps back to the checkpoint: what follows is written again, the
  // same bit for bit.
  for (auto [name, bytes] : {std::pair{kThermo, c.thermoBytes}, std::pair{kDump, c.dumpBytes},
                             std::pair{kContacts, c.contactBytes}}) {
    const fs::path f = dir / name;
    if (fs::exists(f)) {
      if (fileBytes(f) < bytes)
        throw std::runtime_error(fmt::format("{}: shorter than the checkpoint says ({} < {} bytes)",
                                             f.string(), fileBytes(f), bytes));
      fs::resize_file(f, bytes);
    }
  }
  Simulation sim(cfg.sim, std::move(c.state));
  if (!opt.quiet)
    std::cerr << fmt::format("chute: resuming {} at t = {:.4g} tau (step {})\n", runDir, sim.time(),
                             sim.stepCount());
  if (c.protocolState == kRunProtocol) {
    const std::int64_t total = std::llround(cfg.time / cfg.sim.dt);
    RunSession session(settings, cfg, opt, RunSession::Mode::Run, true, total - sim.stepCount());
    session.advance(sim, total - sim.stepCount(), "");
    session.finish(sim, nullptr);
    return 0;
  }
  RunSession session(settings, cfg, opt, RunSession::Mode::Sweep, true, 0);
  TiltProtocol protocol(cfg.protocol, cfg.bulk);
  protocol.restore(c.protocolState);
  session.restoreRows(protocol.results());
  protocol.run(sim, session, c.protocolState);
  session.finish(sim, &protocol);
  return 0;
}

} // namespace chute
