// chute run, chute sweep and chute resume: each drives a RunSession through its folder.
#include "app/RunCommands.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <optional>

#include <fmt/format.h>

#include "app/BranchSweep.hpp"
#include "app/RunCheckpoints.hpp"
#include "app/RunSession.hpp"
#include "app/StiffSource.hpp"

namespace fs = std::filesystem;

namespace chute {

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
      (fs::exists(dir / kCheckpointFile) || fs::exists(dir / kBranchSourceFile)))
    lock.emplace(runDir);
  // Branch sweeps between their stages and finished branches not yet renamed have no checkpoint.
  if (!fs::exists(dir / kCheckpointFile))
    if (int rc = 0; resumeBranchSweepWithoutCheckpoint(runDir, opt, rc))
      return rc;
  if (!fs::exists(dir / kCheckpointFile) && stoppedBeforeFirstCheckpoint(runDir))
    throw std::runtime_error(fmt::format(
        "{}: stopped before its first checkpoint, so there is nothing to resume; run the same "
        "command again with --out {} (the folder holds no results and is reused)",
        runDir, runDir));
  Checkpoint c = readCheckpoint((dir / kCheckpointFile).string());
  auto [tag, protocolState] = splitCheckpointTag(c.protocolState);
  if (!tag.empty())
    return resumeBranchSweepCheckpoint(runDir, std::move(c), tag, protocolState, opt);
  auto [settings, cfg] = settingsFromToml(c.configToml, (dir / kCheckpointFile).string());
  cutOutputsToCheckpoint(runDir, c);
  Simulation sim(cfg.sim, std::move(c.state));
  if (!opt.quiet)
    std::cerr << fmt::format("chute: resuming {} at t = {:.4g} tau (step {})\n", runDir, sim.time(),
                             sim.stepCount());
  if (protocolState == kRunProtocolState) {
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
  session.restoreAngleAnalysis(c.analysisState, (dir / kCheckpointFile).string());
  protocol.run(sim, session, protocolState);
  finishSerialSweep(sim, protocol, session, cfg, opt);
  return 0;
}

} // namespace chute
