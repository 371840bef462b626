// The run folder's writer and the run, sweep and resume commands built on it.
#include "app/RunSession.hpp"

#include "app/BranchSweep.hpp"
#include "app/StiffSource.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <omp.h>

#include "analysis/AnalysisReport.hpp"
#include "sim/Snapshot.hpp"
#include "app/AnalyzeCommand.hpp"
#include "io/AtomicFile.hpp"
#include "io/Checkpoint.hpp"
#include "io/LammpsData.hpp"
#include "io/LammpsDeck.hpp"
#include "app/InitialState.hpp"
#include "app/Plotting.hpp"
#include "sim/Observables.hpp"

namespace fs = std::filesystem;

namespace chute {

namespace {
constexpr const char* kCheckpoint = kCheckpointFile;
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

// The contact statistics of an angle folder's analysis.json (folders written before row.json).
void readContactEstimates(const fs::path& json, SweepRow& row) {
  if (!fs::exists(json))
    return;
  try {
    std::ifstream in(json);
    const auto js = nlohmann::json::parse(in);
    auto est = [&](const char* key, Estimate& e) {
      if (js.contains(key) && js[key].is_object()) {
        if (js[key]["value"].is_number())
          e.value = js[key]["value"].get<double>();
        if (js[key]["error"].is_number())
          e.error = js[key]["error"].get<double>();
      }
    };
    est("z_c", row.zc);
    est("n_c", row.nc);
    est("s_c", row.sc);
  } catch (const std::exception&) {
    // The row itself is kept; only its contact columns stay empty.
  }
}

nlohmann::json rowJson(const SweepRow& r) {
  return {{"theta", r.r.thetaDeg}, {"state", toString(r.r.state)}, {"kind", r.kind},
          {"t_wait", r.r.tSteady},  {"ke", r.r.ke},                 {"phi", r.r.phi},
          {"kn", r.kn}};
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

FolderLock::FolderLock(const std::string& dir) {
  const std::string path = (fs::path(dir) / ".chute.lock").string();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw std::runtime_error(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    throw std::runtime_error(
        fmt::format("{}: in use by another chute process (it holds {})", dir, path));
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0)
    ::close(fd_); // releases the lock
}

RunSession::RunSession(Settings settings, RunConfig cfg, RunOptions opt, Mode mode, Start start,
                       std::int64_t totalSteps)
    : settings_(std::move(settings)), cfg_(std::move(cfg)), opt_(std::move(opt)), mode_(mode),
      start_(start), dir_(opt_.outDir), bar_(totalSteps, !opt_.quiet),
      thermoSteps_(toSteps(cfg_.thermoEvery, cfg_.sim.dt)),
      dumpSteps_(toSteps(cfg_.dumpEvery, cfg_.sim.dt)),
      checkpointSteps_(toSteps(cfg_.checkpointEvery, cfg_.sim.dt)) {
  const fs::path out(dir_);
  thermo_ = std::make_unique<ThermoWriter>((out / kThermo).string(), start_ != Start::Fresh);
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

SweepRow RunSession::rowFor(const AngleResult& r) const {
  SweepRow row;
  row.r = r;
  row.kind = rowKind_;
  row.kn = cfg_.sim.contact.kn;
  row.folder = angleFolderName(row);
  return row;
}

std::filesystem::path RunSession::folderOf(const SweepRow& row) const {
  // A branch's folder is its angle folder; a sweep has one folder an angle inside its own.
  return mode_ == Mode::Branch ? fs::path(dir_) : fs::path(dir_) / row.folder;
}

void RunSession::angleDone(const AngleResult& r) {
  SweepRow row = rowFor(r);
  const fs::path folder = folderOf(row);
  fs::create_directories(folder);
  if (angleAnalysis_ && angleAnalysis_->frames() > 0) {
    const AnalysisResults res = angleAnalysis_->results();
    row.zc = res.contacts.zc;
    row.nc = res.contacts.nc;
    row.sc = res.contacts.sc;
    nlohmann::json source = {{"mode", "sweep"}, {"theta_deg", r.thetaDeg},
                             {"state", toString(r.state)}};
    if (rowKind_ != "sweep")
      source["kind"] = rowKind_;
    writeAnalysisReport(folder.string(), res, source);
  }
  angleAnalysis_.reset();
  rows_.push_back(row);
  if (mode_ == Mode::Sweep) {
    writeRowFile(folder.string(), row);
    writeSweepTable(dir_, rows_);
  }
  if (!opt_.quiet)
    std::cerr << fmt::format(
        "\nangle {:g} deg: {} after {:g} tau, KE {:.4g} +- {:.2g}, phi {:.4f} "
        "+- {:.4f}{}\n",
        r.thetaDeg, toString(r.state), r.tSteady, r.ke, r.keErr, r.phi, r.phiErr,
        std::isfinite(r.keDrift) ? fmt::format("; across the average KE changed by {:+.1f}% "
                                               "and phi by {:+.4f}",
                                               100 * r.keDrift, r.phiDrift)
                                 : std::string());
  // Said even when quiet: the row is then not what the table's other rows are.
  for (const std::string& w : rowWarnings(r, cfg_.protocol))
    std::cerr << "chute: warning: " << w << "\n";
}

void RunSession::angleEnded(const Simulation& sim, const AngleResult& r, std::size_t angleIndex) {
  if (keepPath_.empty() || angleIndex >= cfg_.protocol.flowAngles.size() || !isStiffSourceRow(r))
    return;
  writeStiffSource(keepPath_, settings_.toToml(), sim.exportState(), angleIndex);
}

void RunSession::addRow(const SweepRow& row) {
  rows_.push_back(row);
  if (mode_ == Mode::Sweep)
    writeSweepTable(dir_, rows_);
}

void RunSession::restoreRows(const std::vector<AngleResult>& rows) {
  rows_.clear();
  for (const AngleResult& r : rows) {
    SweepRow row = rowFor(r);
    const fs::path folder = folderOf(row);
    if (fs::exists(folder / kRowFile)) {
      row = readRowFile((folder / kRowFile).string());
    } else {
      // The analysis of earlier angles is in their folders already.
      readContactEstimates(folder / kAnalysisJson, row);
    }
    rows_.push_back(row);
  }
}

void RunSession::restoreAngleAnalysis(const std::string& state, const std::string& source) {
  angleAnalysis_.reset();
  if (state.empty())
    return;
  angleAnalysis_.emplace(analysisParamsFor(cfg_));
  angleAnalysis_->restoreState(state, source);
}

void RunSession::maybeCheckpoint(const Simulation& sim, const std::string& protocolState) {
  if (checkpointSteps_ <= 0)
    return;
  if (lastCheckpoint_ < 0) // the schedule counts from the start, or from where this process began
    lastCheckpoint_ = start_ == Start::Fresh && mode_ != Mode::Branch ? 0 : sim.stepCount();
  if (sim.stepCount() - lastCheckpoint_ < checkpointSteps_)
    return;
  writeCheckpoint(sim, protocolState);
}

void RunSession::checkpointNow(const Simulation& sim, const std::string& protocolState) {
  if (checkpointSteps_ > 0)
    writeCheckpoint(sim, protocolState);
}

void RunSession::writeCheckpoint(const Simulation& sim, const std::string& protocolState) {
  const fs::path out(dir_);
  Checkpoint c;
  c.configToml = settings_.toToml();
  c.protocolState = tag_.empty() ? protocolState : tag_ + "\n" + protocolState;
  c.thermoBytes = fileBytes(out / kThermo);
  c.dumpBytes = fileBytes(out / kDump);
  c.contactBytes = fileBytes(out / kContacts);
  c.state = sim.exportState();
  if (angleAnalysis_)
    c.analysisState = angleAnalysis_->saveState();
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
  deck.floorZ = sim.floorZ();
  writeFileAtomically((out / "in.lammps").string(),
                      [&](std::ostream& o) { o << lammpsDeck(sim.params(), deck); });

  const Observables obs = measure(sim, cfg_.bulk);
  const double n = static_cast<double>(sim.particles().size());
  // A session resumed at its very end steps nothing: it has no rate to report, not a rate of 0
  // (a stiff point it then starts has a session, and a summary, of its own).
  const bool stepped = stepsDone_ > 0 && wall_ > 0;
  const double rate = stepped ? static_cast<double>(stepsDone_) / wall_ : 0.0;
  const auto orNull = [&](double x) { return stepped ? nlohmann::json(x) : nlohmann::json(); };
  nlohmann::json js = {
      {"simulated_time_tau", sim.time()},
      {"steps", sim.stepCount()},
      {"steps_this_process", stepsDone_},
      {"step_wall_seconds", wall_},
      {"steps_per_second", orNull(rate)},
      {"particle_steps_per_second", orNull(rate * n)},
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
      {"kn", sim.params().contact.kn},
      {"kt", sim.params().contact.kt},
      {"gamma_n", sim.params().contact.gammaN},
      {"gamma_t", sim.params().contact.gammaT},
      {"dt", sim.params().dt},
      {"resumed", start_ == Start::Resumed},
  };
  const TiltProtocol::Repose repose = protocol ? protocol->reposeSummary() : TiltProtocol::Repose{};
  if (protocol) {
    js["theta_r_last_flowing_deg"] = protocol->lastFlowing();
    js["theta_r_first_stopped_deg"] = protocol->firstStopped();
    js["theta_r_bracketed"] = repose.bracketed;
    js["theta_r_summary"] = repose.text;
    js["angles"] = nlohmann::json::array();
    for (const auto& r : rows_)
      js["angles"].push_back(rowJson(r));
  }
  if (mode_ == Mode::Branch && !rows_.empty())
    js["angle"] = rowJson(rows_.back());
  writeFileAtomically((out / "summary.json").string(),
                      [&](std::ostream& o) { o << js.dump(2) << "\n"; });

  const std::string speed =
      stepped ? fmt::format("{} in this process, {:.1f} s of stepping, {:.0f} steps/s, {:.3g} "
                            "particle-steps/s",
                            stepsDone_, wall_, rate, rate * n)
              : std::string("none since the resume");
  std::cout << fmt::format(
      "simulated {:.3f} tau in {} steps ({})\n"
      "KE per sphere {:.4g} m g d (translational), {:.4g} (rotational)\n"
      "bulk packing fraction {:.4f}, mean flow velocity {:.4g} sqrt(g d), pile height {:.2f} d\n"
      "{} contacts, {} neighbour rebuilds; outputs in {}\n",
      sim.time(), sim.stepCount(), speed, obs.keTrans, obs.keRot, obs.phiBulk, obs.meanVx,
      obs.surface - obs.bedTop, obs.contacts, sim.rebuildCount(), dir_);
  if (protocol) {
    std::cout << fmt::format("{}; table in {}/sweep.csv\n", repose.text, dir_);
    // Said even when quiet, as an unsteady angle is: the study has no theta_r.
    if (!repose.bracketed)
      std::cerr << "chute: warning: " << repose.text << "\n";
  }

  bool analysed = false;
  if (inRun_ && start_ == Start::Fresh) {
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
    if (drawPlots("plot-run", dir_))
      std::cout << fmt::format("plots: {}/thermo.png\n", dir_);
    if (analysed && drawPlots("plot-analysis", dir_))
      std::cout << fmt::format("plots: {}/analysis_*.png\n", dir_);
    if (protocol && drawPlots("plot-sweep", dir_))
      std::cout << fmt::format("plots: {}/fig*.png\n", dir_);
  }
  if (mode_ != Mode::Branch) {
    std::error_code ec;
    fs::remove(out / kCheckpoint, ec); // a finished run needs no resume
  }
}

PreparedRun prepareRun(Settings& settings, const RunOptions& opt, StartTilt tilt) {
  RunConfig cfg = RunConfig::from(settings);
  if (tilt == StartTilt::FirstSweepAngle)
    cfg.sim.thetaDeg = cfg.protocol.flowAngles.front();
  InitialState initial = makeInitialState(cfg); // reads init before anything is written
  // The box and sphere count of an init file become the run's: config.toml (and checkpoints)
  // then say them.
  settings.set("lx", fmt::format("{}", cfg.sim.box.lx));
  settings.set("ly", fmt::format("{}", cfg.sim.box.ly));
  if (!cfg.init.empty() && initial.store().mobileCount() > 0)
    settings.set("n", fmt::format("{}", initial.store().mobileCount()));
  prepareRunFolder(opt.outDir);
  writeFileAtomically((fs::path(opt.outDir) / "config.toml").string(),
                      [&](std::ostream& o) { o << settings.toToml(); });
  if (!opt.quiet)
    std::cerr << fmt::format("chute {}: {} spheres ({} mobile), box {} x {} d, theta = {} deg, "
                             "{} threads, run folder {}\n",
                             CHUTE_VERSION, initial.store().size(), initial.store().mobileCount(),
                             cfg.sim.box.lx, cfg.sim.box.ly, cfg.sim.thetaDeg,
                             omp_get_max_threads(), opt.outDir);
  return {std::move(cfg), std::move(initial)};
}

std::pair<std::string, std::string> splitCheckpointTag(const std::string& protocolState) {
  if (protocolState.rfind("branch", 0) != 0)
    return {"", protocolState};
  const auto eol = protocolState.find('\n');
  if (eol == std::string::npos)
    return {protocolState, ""};
  return {protocolState.substr(0, eol), protocolState.substr(eol + 1)};
}

void cutOutputsToCheckpoint(const std::string& dirName, const Checkpoint& c) {
  const fs::path dir(dirName);
  // What follows the checkpoint is written again, the same bit for bit.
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
}

int runCommand(Settings& settings, const RunOptions& opt) {
  PreparedRun p = prepareRun(settings, opt, StartTilt::Theta);
  const FolderLock lock(opt.outDir);
  Simulation sim = startSimulation(p.cfg.sim, std::move(p.initial));
  const std::int64_t steps = std::llround(p.cfg.time / p.cfg.sim.dt);
  RunSession session(settings, p.cfg, opt, RunSession::Mode::Run, RunSession::Start::Fresh, steps);
  session.begin(sim);
  session.advance(sim, steps, "");
  session.finish(sim, nullptr);
  return 0;
}

namespace {
// After the protocol: a checkpoint at its end (a kill in the stiff point resumes there), the
// stiff point in this process, then the closing files with the stiff row in the table.
void finishSerialSweep(Simulation& sim, TiltProtocol& protocol, RunSession& session,
                       const RunConfig& cfg, const RunOptions& opt) {
  session.checkpointNow(sim, protocol.state());
  if (cfg.stiffPoint) {
    if (auto row = stiffPointInProcess(opt.outDir, opt)) {
      session.addRow(*row);
    } else {
      // A sweep begun by a chute that kept only the last listed angle's state, resumed after
      // its lower steady angles had ended, has lost their states.
      const AngleResult* lowest = nullptr;
      const auto& rows = protocol.results();
      for (std::size_t k = 0; k < std::min(rows.size(), cfg.protocol.flowAngles.size()); ++k)
        if (isStiffSourceRow(rows[k]))
          lowest = &rows[k];
      if (!lowest)
        std::cerr << "note: no stiff point: no angle of sweep_angles flowed steadily\n";
      else
        std::cerr << fmt::format("note: no stiff point: {} is missing, though {:g} deg flowed "
                                 "steadily (its state was not kept when it ended)\n",
                                 (fs::path(opt.outDir) / kStiffSourceFile).string(),
                                 lowest->thetaDeg);
    }
  }
  session.finish(sim, &protocol);
}
} // namespace

int sweepCommand(Settings& settings, const RunOptions& opt) {
  PreparedRun p = prepareRun(settings, opt, StartTilt::FirstSweepAngle);
  const FolderLock lock(opt.outDir);
  Simulation sim = startSimulation(p.cfg.sim, std::move(p.initial));
  RunSession session(settings, p.cfg, opt, RunSession::Mode::Sweep, RunSession::Start::Fresh, 0);
  if (p.cfg.stiffPoint)
    session.keepSteadyStates((fs::path(opt.outDir) / kStiffSourceFile).string());
  session.begin(sim);
  TiltProtocol protocol(p.cfg.protocol, p.cfg.bulk);
  protocol.run(sim, session);
  finishSerialSweep(sim, protocol, session, p.cfg, opt);
  return 0;
}

int resumeCommand(const std::string& runDir, const RunOptions& optIn) {
  const fs::path dir(runDir);
  RunOptions opt = optIn;
  opt.outDir = runDir;
  // A branch's folder is locked by the branch code itself.
  std::optional<FolderLock> lock;
  if (!isBranchFolder(runDir) &&
      (fs::exists(dir / kCheckpoint) || fs::exists(dir / kBranchSourceFile)))
    lock.emplace(runDir);
  // Branch sweeps between their stages and finished branches not yet renamed have no checkpoint.
  if (!fs::exists(dir / kCheckpoint))
    if (int rc = 0; resumeBranchSweepWithoutCheckpoint(runDir, opt, rc))
      return rc;
  Checkpoint c = readCheckpoint((dir / kCheckpoint).string());
  auto [tag, protocolState] = splitCheckpointTag(c.protocolState);
  if (!tag.empty())
    return resumeBranchSweepCheckpoint(runDir, std::move(c), tag, protocolState, opt);
  auto [settings, cfg] = settingsFromToml(c.configToml, (dir / kCheckpoint).string());
  cutOutputsToCheckpoint(runDir, c);
  Simulation sim(cfg.sim, std::move(c.state));
  if (!opt.quiet)
    std::cerr << fmt::format("chute: resuming {} at t = {:.4g} tau (step {})\n", runDir, sim.time(),
                             sim.stepCount());
  if (protocolState == kRunProtocol) {
    const std::int64_t total = std::llround(cfg.time / cfg.sim.dt);
    RunSession session(settings, cfg, opt, RunSession::Mode::Run, RunSession::Start::Resumed,
                       total - sim.stepCount());
    session.advance(sim, total - sim.stepCount(), "");
    session.finish(sim, nullptr);
    return 0;
  }
  RunSession session(settings, cfg, opt, RunSession::Mode::Sweep, RunSession::Start::Resumed, 0);
  if (cfg.stiffPoint)
    session.keepSteadyStates((dir / kStiffSourceFile).string());
  TiltProtocol protocol(cfg.protocol, cfg.bulk);
  protocol.restore(protocolState);
  session.restoreRows(protocol.results());
  session.restoreAngleAnalysis(c.analysisState, (dir / kCheckpoint).string());
  protocol.run(sim, session, protocolState);
  finishSerialSweep(sim, protocol, session, cfg, opt);
  return 0;
}

} // namespace chute
