// The collector of a branch sweep: what is still missing, and the tail stage after the branches.
#include "app/BranchCollector.hpp"

#include <iostream>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "app/BranchJobs.hpp"
#include "app/BranchSweep.hpp"
#include "app/Plotting.hpp"
#include "app/RunCheckpoints.hpp"
#include "app/RunSession.hpp"
#include "app/SweepTable.hpp"

namespace fs = std::filesystem;

namespace chute {

namespace {
// The rows of the stiff point(s) among gathered rows, and the others.
std::vector<SweepRow> rowsOfKind(const std::vector<SweepRow>& rows, bool stiff) {
  std::vector<SweepRow> out;
  for (const auto& r : rows)
    if ((r.kind == "stiff") == stiff)
      out.push_back(r);
  return out;
}

void drawSweepPlots(const fs::path& root, const RunOptions& opt) {
  if (!opt.plots)
    return;
  drawPlots("plot-sweep", root);
}

int finishTail(const fs::path& root, Simulation& sim, TiltProtocol& protocol, RunSession& session) {
  protocol.run(sim, session);
  for (const auto& row : rowsOfKind(gatherRows(root.string()), true))
    session.addRow(row);
  session.finish(sim, &protocol);
  return 0;
}

// The jobs not done yet, as the error names them.
std::vector<std::string> missingJobs(const fs::path& root, const RunConfig& cfg) {
  std::vector<std::string> missing;
  auto note = [&](const Job& j, const JobStatus& s) {
    if (s.status == Status::Running)
      missing.push_back(fmt::format("{} (unfinished: {})", label(j), s.folder.string()));
    else if (s.status == Status::Absent)
      missing.push_back(fmt::format("{} (not started)", label(j)));
  };
  for (const Job& j : flowingJobs(cfg))
    note(j, statusOf(root, j));
  if (cfg.stiffPoint) {
    const StiffPlan plan = planStiffPoint(root, cfg);
    if (plan.state == StiffPlan::Pending)
      missing.push_back("the stiff point (once the branches are done)");
    else if (plan.state == StiffPlan::Ready)
      note(plan.job, statusOf(root, plan.job));
  }
  return missing;
}

// The rows of the listed angles (the source and the branches); folders a killed earlier attempt
// at the stop search may have left are not among them.
std::vector<SweepRow> listedRows(const std::vector<SweepRow>& rows, const RunConfig& cfg) {
  std::vector<SweepRow> listed;
  for (const auto& r : rowsOfKind(rows, false))
    for (double a : cfg.protocol.flowAngles)
      if (r.r.thetaDeg == a && r.r.state != AngleState::Static)
        listed.push_back(r);
  return listed;
}

// The stop search continues serially from the last angle's end state; if a branch stopped, the
// highest stopped pile is tilted to zero instead. Returns the state file it starts from.
fs::path startTail(const fs::path& root, const RunConfig& cfg, const fs::path& lastFolder,
                   const std::vector<SweepRow>& listed, TiltProtocol& protocol, bool& tiltToZero) {
  std::vector<AngleResult> done;
  for (const auto& r : listed)
    done.push_back(r.r);
  const SweepRow* stopped = nullptr;
  for (const auto& r : listed)
    if (r.r.state == AngleState::Stopped) {
      stopped = &r;
      break;
    }
  tiltToZero = stopped != nullptr;
  if (!stopped) {
    protocol.startAt(cfg.protocol.flowAngles.size(), done);
    return lastFolder / kBranchFinalState;
  }
  protocol.startTiltToZero(done);
  return stopped->r.thetaDeg == cfg.protocol.flowAngles.front()
             ? root / kBranchSourceFile
             : root / stopped->folder / kBranchFinalState;
}
} // namespace

int resumeTail(const fs::path& root, Checkpoint c, const std::string& protocolState,
               const RunOptions& optIn) {
  auto [settings, cfg] = settingsFromToml(c.configToml, (root / kCheckpointFile).string());
  RunOptions opt = optIn;
  opt.outDir = root.string();
  cutOutputsToCheckpoint(opt.outDir, c);
  Simulation sim(cfg.sim, std::move(c.state));
  if (!opt.quiet)
    std::cerr << fmt::format("chute: resuming the stop search of the branch sweep {} at t = "
                             "{:.4g} tau\n",
                             root.string(), sim.time());
  RunSession session(settings, cfg, opt, RunSession::Mode::Sweep, RunSession::Start::Resumed, 0);
  session.setCheckpointTag(kTailTag);
  TiltProtocol protocol(cfg.protocol, cfg.bulk);
  protocol.restore(protocolState);
  session.restoreRows(protocol.results());
  session.restoreAngleAnalysis(c.analysisState, (root / kCheckpointFile).string());
  return finishTail(root, sim, protocol, session);
}

int collectInto(const fs::path& root, const RunOptions& optIn) {
  RunOptions opt = optIn;
  opt.outDir = root.string();
  if (fs::exists(root / kCheckpointFile)) {
    Checkpoint c = readCheckpoint((root / kCheckpointFile).string());
    auto [tag, state] = splitCheckpointTag(c.protocolState);
    if (tag == kTailTag)
      return resumeTail(root, std::move(c), state, opt);
    throw std::runtime_error(fmt::format("{}: the sweep's first stage is unfinished; continue it "
                                         "with chute resume {}",
                                         root.string(), root.string()));
  }
  if (fs::exists(root / "summary.json"))
    throw std::runtime_error(fmt::format(
        "{}: the sweep is collected already (summary.json); nothing to do", root.string()));
  const SavedSettings src = loadSource(root);

  const std::vector<std::string> missing = missingJobs(root, src.cfg);
  const JobStatus lastStatus = statusOf(root, lastJob(src.cfg));
  const std::vector<SweepRow> rows = gatherRows(root.string());
  writeSweepTable(root.string(), rows);
  if (!missing.empty()) {
    drawSweepPlots(root, opt);
    std::string all;
    for (const auto& m : missing)
      all += (all.empty() ? "" : ", ") + m;
    throw std::runtime_error(fmt::format("{}: not collected, still missing: {}; sweep.csv has the "
                                         "{} rows so far",
                                         root.string(), all, rows.size()));
  }

  const std::vector<SweepRow> listed = listedRows(rows, src.cfg);
  TiltProtocol protocol(src.cfg.protocol, src.cfg.bulk);
  bool tiltToZero = false;
  const fs::path from = startTail(root, src.cfg, lastStatus.folder, listed, protocol, tiltToZero);
  Checkpoint fc = readCheckpoint(from.string());
  Simulation sim(src.cfg.sim, std::move(fc.state));
  if (!opt.quiet)
    std::cerr << fmt::format("chute: every branch is done; {} in {} from {} at t = {:.4g} tau\n",
                             tiltToZero ? "the static pile at 0 deg" : "the stop search",
                             root.string(), from.string(), sim.time());
  RunSession session(src.settings, src.cfg, opt, RunSession::Mode::Sweep,
                     RunSession::Start::Appended, 0);
  session.setCheckpointTag(kTailTag);
  session.setRows(listed);
  session.checkpointNow(sim, protocol.state()); // resumable from the start
  return finishTail(root, sim, protocol, session);
}

} // namespace chute
