// RunSession as the protocol's host: its writers, the step loop's outputs, and the rows.
#include "app/RunSession.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "analysis/AnalysisReport.hpp"
#include "app/RunFiles.hpp"
#include "app/StiffSource.hpp"
#include "app/StopRequest.hpp"
#include "io/FaultInjection.hpp"
#include "sim/Observables.hpp"
#include "sim/Snapshot.hpp"

namespace fs = std::filesystem;

namespace chute {

namespace {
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
} // namespace

RunSession::ModeChoices RunSession::choicesFor(Mode mode) {
  ModeChoices c;
  c.inRunAnalysis = c.ownCheckpoints = mode == Mode::Run;
  c.writesTable = mode == Mode::Sweep;
  c.folderIsAngle = c.summaryHasAngle = c.keepsCheckpoint = mode == Mode::Branch;
  c.clockFromZero = mode != Mode::Branch;
  return c;
}

RunSession::RunSession(Settings settings, RunConfig cfg, RunOptions opt, Mode mode, Start start,
                       std::int64_t totalSteps)
    : settings_(std::move(settings)), cfg_(std::move(cfg)), opt_(std::move(opt)),
      mode_(choicesFor(mode)), start_(start), dir_(opt_.outDir), bar_(totalSteps, !opt_.quiet),
      thermoSteps_(toSteps(cfg_.thermoEvery, cfg_.sim.dt)),
      dumpSteps_(toSteps(cfg_.dumpEvery, cfg_.sim.dt)),
      checkpointSteps_(toSteps(cfg_.checkpointEvery, cfg_.sim.dt)) {
  const fs::path out(dir_);
  thermo_ = std::make_unique<ThermoWriter>((out / kThermoFile).string(), start_ != Start::Fresh);
  dump_ = std::make_unique<DumpWriter>((out / kDumpFile).string());
  if (mode_.inRunAnalysis)
    inRun_ = std::make_unique<InRunAnalysis>(dir_, cfg_.analyzeEvery, cfg_.analyzeFrom, cfg_.sim.dt,
                                             analysisParamsFor(cfg_));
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
  fault::stageBegins(lastStep, steps, stage);
  for (std::int64_t k = 0; k < steps; ++k) {
    const auto t0 = Clock::now();
    sim.step();
    fault::afterStep(sim.stepCount());
    if (!mode_.ownCheckpoints && stopRequested()) [[unlikely]]
      stopBetweenResumePoints(sim);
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
    if (mode_.ownCheckpoints)
      maybeCheckpoint(sim, kRunProtocolState);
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
  return mode_.folderIsAngle ? fs::path(dir_) : fs::path(dir_) / row.folder;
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
    nlohmann::json source = {
        {"mode", "sweep"}, {"theta_deg", r.thetaDeg}, {"state", toString(r.state)}};
    if (rowKind_ != "sweep")
      source["kind"] = rowKind_;
    writeAnalysisReport(folder.string(), res, source);
  }
  angleAnalysis_.reset();
  rows_.push_back(row);
  if (mode_.writesTable) {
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
  if (mode_.writesTable)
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

} // namespace chute
