// One branch in this process: fresh or resumed, then completed and its folder committed.
#include "app/BranchRun.hpp"

#include <cmath>
#include <iostream>
#include <stdexcept>

#include <fmt/format.h>
#include <omp.h>

#include "app/BranchSweep.hpp"
#include "app/RunCheckpoints.hpp"
#include "app/RunSession.hpp"
#include "app/StiffSource.hpp"
#include "io/AtomicFile.hpp"

namespace fs = std::filesystem;

namespace chute {

namespace {
void configureBranchSession(RunSession& session, const Job& job) {
  session.setCheckpointTag(fmt::format("branch {} {}", kindName(job.kind), job.index));
  session.setRowKind(kindName(job.kind));
}

// The row is safe in row.json: drop the checkpoint and give the folder its final name.
SweepRow commitBranchFolder(const fs::path& root, const fs::path& work, const SweepRow& row) {
  std::error_code ec;
  fs::remove(work / kCheckpointFile, ec);
  const fs::path target = root / row.folder;
  if (fs::exists(target))
    throw std::runtime_error(
        fmt::format("{}: exists; the finished branch stays in {}", target.string(), work.string()));
  fs::rename(work, target);
  std::cout << fmt::format("branch {:g} deg{}: {} after {:g} tau, KE {:.4g}, phi {:.4f}; in {}\n",
                           row.r.thetaDeg, row.kind == "stiff" ? " (stiff point)" : "",
                           toString(row.r.state), row.r.tSteady, row.r.ke, row.r.phi,
                           target.string());
  return row;
}

// Closing files, the exact end state (the collector continues from it), the row, the rename.
SweepRow completeBranch(const fs::path& root, const fs::path& work, const Settings& settings,
                        const Simulation& sim, const TiltProtocol& protocol, RunSession& session) {
  if (session.rows().empty())
    throw std::runtime_error(fmt::format("{}: the branch ended without a result", work.string()));
  session.finish(sim, nullptr);
  Checkpoint fin;
  fin.configToml = settings.toToml();
  fin.protocolState = session.checkpointTag() + "\n" + protocol.state();
  fin.state = sim.exportState();
  writeCheckpoint((work / kBranchFinalState).string(), fin);
  const SweepRow row = session.rows().back();
  writeRowFile(work.string(), row);
  return commitBranchFolder(root, work, row);
}

// The folder of a job that has not run: refuses one that ran, or is running, already.
fs::path freshBranchFolder(const fs::path& root, const Job& job) {
  for (const auto& name : finishedNames(job))
    if (fs::exists(root / name))
      throw std::runtime_error(fmt::format("{}: exists: the {} branch has run already",
                                           (root / name).string(), label(job)));
  const fs::path work = root / runningName(job);
  if (fs::exists(work))
    throw std::runtime_error(fmt::format("{}: exists: the {} branch is running or was "
                                         "interrupted; continue it with chute resume {}",
                                         work.string(), label(job), work.string()));
  return work;
}
} // namespace

SweepRow runBranchFresh(const fs::path& root, const Job& job, const RunOptions& optIn) {
  const bool stiff = job.kind == Kind::Stiff;
  const fs::path sourceFile = root / (stiff ? kStiffSourceFile : kBranchSourceFile);
  Checkpoint src = readCheckpoint(sourceFile.string());
  SavedSettings saved = settingsFromToml(src.configToml, sourceFile.string());
  Settings& settings = saved.settings;
  RunConfig& cfg = saved.cfg;
  const double dtSource = settings.real("dt");
  if (stiff) {
    settings = stiffSettings(settings);
    cfg = RunConfig::from(settings);
  }
  const fs::path work = freshBranchFolder(root, job);
  RunOptions opt = optIn;
  opt.outDir = work.string();
  prepareRunFolder(opt.outDir);
  const FolderLock lock(opt.outDir);
  writeFileAtomically((work / "config.toml").string(),
                      [&](std::ostream& o) { o << settings.toToml(); });

  SimulationState state = std::move(src.state);
  if (stiff) // the clock goes on from the source's time at the new step
    state.step = std::llround(static_cast<double>(state.step) * dtSource / cfg.sim.dt);
  Simulation sim(cfg.sim, std::move(state));
  if (stiff)
    sim.refresh(); // the forces of the new law before the first step
  if (!opt.quiet)
    std::cerr << fmt::format("chute {}: branch {} from {} at t = {:.4g} tau, kn {}, dt {}, {} "
                             "threads, folder {}\n",
                             CHUTE_VERSION, label(job), sourceFile.string(), sim.time(),
                             cfg.sim.contact.kn, cfg.sim.dt, omp_get_max_threads(), work.string());
  RunSession session(settings, cfg, opt, RunSession::Mode::Branch, RunSession::Start::Fresh, 0);
  configureBranchSession(session, job);
  session.begin(sim);
  TiltProtocol protocol(cfg.protocol, cfg.bulk);
  protocol.startAt(job.index);
  protocol.stopAfter(job.index);
  session.checkpointNow(sim, protocol.state()); // resumable from the start
  protocol.run(sim, session);
  return completeBranch(root, work, settings, sim, protocol, session);
}

SweepRow resumeBranch(const fs::path& work, Checkpoint c, const Job& jobIn,
                      const std::string& protocolState, const RunOptions& optIn) {
  const fs::path root = parentOf(work);
  // The branch's own effective settings (the stiff ones for the stiff point).
  auto [settings, cfg] = settingsFromToml(c.configToml, (work / kCheckpointFile).string());
  Job job = jobIn;
  TiltProtocol protocol(cfg.protocol, cfg.bulk);
  job.theta = protocol.angleAt(job.index);
  RunOptions opt = optIn;
  opt.outDir = work.string();
  const FolderLock lock(opt.outDir);
  cutOutputsToCheckpoint(opt.outDir, c);
  Simulation sim(cfg.sim, std::move(c.state));
  if (!opt.quiet)
    std::cerr << fmt::format("chute: resuming the {} branch in {} at t = {:.4g} tau\n", label(job),
                             work.string(), sim.time());
  RunSession session(settings, cfg, opt, RunSession::Mode::Branch, RunSession::Start::Resumed, 0);
  configureBranchSession(session, job);
  protocol.stopAfter(job.index);
  protocol.restore(protocolState);
  session.restoreRows(protocol.results());
  session.restoreAngleAnalysis(c.analysisState, (work / kCheckpointFile).string());
  protocol.run(sim, session, protocolState);
  return completeBranch(root, work, settings, sim, protocol, session);
}

SweepRow commitFinishedFolder(const fs::path& work) {
  return commitBranchFolder(parentOf(work), work, readRowFile((work / kRowFile).string()));
}

} // namespace chute
