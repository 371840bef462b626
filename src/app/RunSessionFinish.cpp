// RunSession::finish, step by step: the final files, summary.json, the printed summary, the
// analysis of a plain run, and the plots.
#include "app/RunSession.hpp"

#include <filesystem>
#include <iostream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <omp.h>

#include "app/AnalyzeCommand.hpp"
#include "app/Plotting.hpp"
#include "app/RunFiles.hpp"
#include "io/AtomicFile.hpp"
#include "io/LammpsData.hpp"
#include "io/LammpsDeck.hpp"
#include "sim/Observables.hpp"

namespace fs = std::filesystem;

namespace chute {

namespace {
nlohmann::json rowJson(const SweepRow& r) {
  return {{"theta", r.r.thetaDeg},
          {"state", toString(r.r.state)},
          {"kind", r.kind},
          {"t_wait", r.r.tSteady},
          {"ke", r.r.ke},
          {"phi", r.r.phi},
          {"kn", r.kn}};
}
} // namespace

void RunSession::finish(const Simulation& sim, const TiltProtocol* protocol) {
  writeFinalFiles(sim);
  const Observables obs = measure(sim, cfg_.bulk);
  writeSummary(sim, obs, protocol);
  printSummary(sim, obs, protocol);
  const bool analysed = analyseRun();
  drawRunPlots(analysed, protocol != nullptr);
  if (!mode_.keepsCheckpoint) {
    std::error_code ec;
    fs::remove(fs::path(dir_) / kCheckpointFile, ec); // a finished run needs no resume
  }
}

RunSession::StepRate RunSession::stepRate() const {
  // A session resumed at its very end steps nothing: it has no rate to report, not a rate of 0
  // (a stiff point it then starts has a session, and a summary, of its own).
  const bool stepped = stepsDone_ > 0 && wall_ > 0;
  return {stepped, stepped ? static_cast<double>(stepsDone_) / wall_ : 0.0};
}

void RunSession::writeFinalFiles(const Simulation& sim) {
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
}

void RunSession::writeSummary(const Simulation& sim, const Observables& obs,
                              const TiltProtocol* protocol) const {
  const double n = static_cast<double>(sim.particles().size());
  const StepRate rate = stepRate();
  const auto orNull = [&](double x) { return rate.stepped ? nlohmann::json(x) : nlohmann::json(); };
  nlohmann::json js = {
      {"simulated_time_tau", sim.time()},
      {"steps", sim.stepCount()},
      {"steps_this_process", stepsDone_},
      {"step_wall_seconds", wall_},
      {"steps_per_second", orNull(rate.perSecond)},
      {"particle_steps_per_second", orNull(rate.perSecond * n)},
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
  if (protocol) {
    const TiltProtocol::Repose repose = protocol->reposeSummary();
    js["theta_r_last_flowing_deg"] = protocol->lastFlowing();
    js["theta_r_first_stopped_deg"] = protocol->firstStopped();
    js["theta_r_bracketed"] = repose.bracketed;
    js["theta_r_summary"] = repose.text;
    js["angles"] = nlohmann::json::array();
    for (const auto& r : rows_)
      js["angles"].push_back(rowJson(r));
  }
  if (mode_.summaryHasAngle && !rows_.empty())
    js["angle"] = rowJson(rows_.back());
  writeFileAtomically((fs::path(dir_) / "summary.json").string(),
                      [&](std::ostream& o) { o << js.dump(2) << "\n"; });
}

void RunSession::printSummary(const Simulation& sim, const Observables& obs,
                              const TiltProtocol* protocol) const {
  const double n = static_cast<double>(sim.particles().size());
  const StepRate rate = stepRate();
  const std::string speed =
      rate.stepped ? fmt::format("{} in this process, {:.1f} s of stepping, {:.0f} steps/s, "
                                 "{:.3g} particle-steps/s",
                                 stepsDone_, wall_, rate.perSecond, rate.perSecond * n)
                   : std::string("none since the resume");
  std::cout << fmt::format(
      "simulated {:.3f} tau in {} steps ({})\n"
      "KE per sphere {:.4g} m g d (translational), {:.4g} (rotational)\n"
      "bulk packing fraction {:.4f}, mean flow velocity {:.4g} sqrt(g d), pile height {:.2f} d\n"
      "{} contacts, {} neighbour rebuilds; outputs in {}\n",
      sim.time(), sim.stepCount(), speed, obs.keTrans, obs.keRot, obs.phiBulk, obs.meanVx,
      obs.surface - obs.bedTop, obs.contacts, sim.rebuildCount(), dir_);
  if (protocol) {
    const TiltProtocol::Repose repose = protocol->reposeSummary();
    std::cout << fmt::format("{}; table in {}/sweep.csv\n", repose.text, dir_);
    // Said even when quiet, as an unsteady angle is: the study has no theta_r.
    if (!repose.bracketed)
      std::cerr << "chute: warning: " << repose.text << "\n";
  }
}

// A plain run's analysis: the samples in memory of a run that went straight through, or, after a
// resume, `chute analyze` of them all from the dumps (the interrupted process's are there too).
bool RunSession::analyseRun() {
  if (inRun_ && start_ == Start::Fresh) {
    const std::string text = inRun_->finish();
    std::cout << text;
    return !text.empty();
  }
  if (inRun_ && inRun_->enabled() && fs::exists(fs::path(dir_) / kContactsFile)) {
    AnalyzeOptions a;
    a.runDir = dir_;
    a.from = cfg_.analyzeFrom;
    a.plots = false;
    return analyzeCommand(a) == 0;
  }
  return false;
}

void RunSession::drawRunPlots(bool analysed, bool sweep) const {
  if (!opt_.plots)
    return;
  if (drawPlots("plot-run", dir_))
    std::cout << fmt::format("plots: {}/thermo.png\n", dir_);
  if (analysed && drawPlots("plot-analysis", dir_))
    std::cout << fmt::format("plots: {}/analysis_*.png\n", dir_);
  if (sweep && drawPlots("plot-sweep", dir_))
    std::cout << fmt::format("plots: {}/fig*.png\n", dir_);
}

} // namespace chute
