// The branch sweep's commands (the source stage, chute branch, chute sweep --collect) and the
// dispatch of chute resume to the stage a folder is in.
#include "app/BranchSweep.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "app/BranchCollector.hpp"
#include "app/BranchJobs.hpp"
#include "app/BranchPool.hpp"
#include "app/BranchRun.hpp"
#include "app/RunCheckpoints.hpp"
#include "io/AtomicFile.hpp"

namespace fs = std::filesystem;

namespace chute {

namespace {
// The end of the source stage: its exact state, which every branch starts from.
void saveSource(const fs::path& root, const Settings& settings, const Simulation& sim,
                const TiltProtocol& protocol) {
  Checkpoint c;
  c.configToml = settings.toToml();
  c.protocolState = protocol.state();
  c.state = sim.exportState();
  writeCheckpoint((root / kBranchSourceFile).string(), c);
  std::error_code ec;
  fs::remove(root / kCheckpointFile, ec); // the source stage is done; branch_source.chk stays
}

// After the source stage: the branches in local processes, then the collector; or, for a sweep
// started with --prepare, the instructions for running them elsewhere. `chute resume` of a
// prepared sweep between its stages (local = true) runs them locally too.
int afterSource(const fs::path& root, const RunOptions& opt, bool local = false) {
  int jobs = 1;
  bool prepareOnly = false;
  if (std::ifstream in(root / kBranchesFile); in) {
    try {
      const auto js = nlohmann::json::parse(in);
      jobs = js.value("jobs", 1);
      prepareOnly = js.value("prepare_only", false);
    } catch (const std::exception&) {
      throw std::runtime_error(fmt::format("{}: malformed", (root / kBranchesFile).string()));
    }
  }
  const SavedSettings src = loadSource(root);
  if (prepareOnly && !local) {
    std::cout << fmt::format(
        "source state in {}; run each branch with\n  chute branch {} --angle A    (A = {})\n{}"
        "then gather them with\n  chute sweep --collect {}\n",
        (root / kBranchSourceFile).string(), root.string(), angleList(src.cfg),
        src.cfg.stiffPoint
            ? fmt::format("and, once the branches are done (the {:g} deg one alone if it flowed "
                          "steadily),\n  chute branch {} --stiff\n",
                          lastJob(src.cfg).theta, root.string())
            : "",
        root.string());
    return 0;
  }
  runBranchesLocally(root, src, jobs, opt);
  return collectInto(root, opt);
}

int resumeSource(const fs::path& root, Checkpoint c, const std::string& protocolState,
                 const RunOptions& opt) {
  auto [settings, cfg] = settingsFromToml(c.configToml, (root / kCheckpointFile).string());
  cutOutputsToCheckpoint(root.string(), c);
  {
    Simulation sim(cfg.sim, std::move(c.state));
    if (!opt.quiet)
      std::cerr << fmt::format("chute: resuming the first stage of the branch sweep {} at t = "
                               "{:.4g} tau\n",
                               root.string(), sim.time());
    RunSession session(settings, cfg, opt, RunSession::Mode::Sweep, RunSession::Start::Resumed, 0);
    session.setCheckpointTag(kSourceTag);
    TiltProtocol protocol(cfg.protocol, cfg.bulk);
    protocol.stopAfter(0);
    protocol.restore(protocolState);
    session.restoreRows(protocol.results());
    session.restoreAngleAnalysis(c.analysisState, (root / kCheckpointFile).string());
    protocol.run(sim, session, protocolState);
    saveSource(root, settings, sim, protocol);
  }
  return afterSource(root, opt);
}

} // namespace

int branchSweepCommand(Settings& settings, const RunOptions& opt, BranchSweepOptions branch) {
  {
    Settings probe = settings;
    const RunConfig cfg = RunConfig::from(probe);
    if (cfg.protocol.flowAngles.size() < 2)
      throw std::invalid_argument(fmt::format(
          "setting 'sweep_angles' = '{}': --branches needs at least two angles (the first is the "
          "source of the others)",
          settings.text("sweep_angles")));
  }
  PreparedRun p = prepareRun(settings, opt, StartTilt::FirstSweepAngle);
  const FolderLock lock(opt.outDir);
  const fs::path root = cleanPath(opt.outDir);
  writeFileAtomically((root / kBranchesFile).string(), [&](std::ostream& o) {
    o << nlohmann::json{{"jobs", branch.jobs}, {"prepare_only", branch.prepareOnly}}.dump(2)
      << "\n";
  });
  {
    Simulation sim = startSimulation(p.cfg.sim, std::move(p.initial));
    RunSession session(settings, p.cfg, opt, RunSession::Mode::Sweep, RunSession::Start::Fresh, 0);
    session.setCheckpointTag(kSourceTag);
    session.begin(sim);
    TiltProtocol protocol(p.cfg.protocol, p.cfg.bulk);
    protocol.stopAfter(0);
    protocol.run(sim, session);
    saveSource(root, settings, sim, protocol);
  }
  return afterSource(root, opt);
}

int branchCommand(const std::string& runDir, const std::string& angle, bool stiff,
                  const RunOptions& opt) {
  if (stiff == !angle.empty())
    throw std::invalid_argument("chute branch: give either --angle THETA or --stiff");
  const fs::path root = cleanPath(runDir);
  const SavedSettings src = loadSource(root);
  Job job;
  if (stiff) {
    if (!src.cfg.stiffPoint)
      throw std::invalid_argument(
          fmt::format("--stiff: the sweep in {} has stiff_point = false", root.string()));
    const StiffPlan plan = planStiffPoint(root, src.cfg);
    if (plan.state == StiffPlan::Pending)
      throw std::runtime_error(fmt::format(
          "{}: missing: the stiff point starts from the lowest of the angles {} that flowed "
          "steadily (run chute branch {} --angle A for each first)",
          (root / kStiffSourceFile).string(), angleList(src.cfg), root.string()));
    if (plan.state == StiffPlan::None)
      throw std::runtime_error(fmt::format(
          "{}: no stiff point: no angle of sweep_angles flowed steadily", root.string()));
    job = plan.job;
  } else {
    char* end = nullptr;
    const double theta = std::strtod(angle.c_str(), &end);
    bool found = end != angle.c_str() && *end == '\0' && std::isfinite(theta);
    if (found) {
      found = false;
      for (const Job& j : flowingJobs(src.cfg))
        if (std::fabs(j.theta - theta) < 1e-9) {
          job = j;
          found = true;
        }
    }
    if (!found)
      throw std::invalid_argument(fmt::format(
          "--angle '{}': expected one of the branch angles {} (sweep_angles after the first)",
          angle, angleList(src.cfg)));
  }
  runBranchFresh(root, job, opt);
  return 0;
}

int collectCommand(const std::string& runDir, const RunOptions& opt) {
  if (!fs::is_directory(runDir))
    throw std::runtime_error(fmt::format("--collect {}: not a folder", runDir));
  const FolderLock lock(runDir);
  return collectInto(cleanPath(runDir), opt);
}

bool isBranchFolder(const std::string& dir) {
  const std::string name = cleanPath(dir).filename().string();
  return name.rfind("angle_", 0) == 0 && name.size() > 7 &&
         name.compare(name.size() - 7, 7, "running") == 0;
}

std::optional<SweepRow> stiffPointInProcess(const std::string& runDir, const RunOptions& opt) {
  const fs::path root = cleanPath(runDir);
  const fs::path source = root / kStiffSourceFile;
  if (!fs::exists(source))
    return std::nullopt;
  const Job job = stiffJobFrom(source);
  const JobStatus st = restartIfUnstarted(statusOf(root, job));
  if (st.status == Status::Done)
    return st.row;
  if (st.status == Status::Running) {
    // restartIfUnstarted removed a folder with neither checkpoint nor row: this one has its
    // row, so the stiff point finished and was killed before its rename.
    if (!fs::exists(st.folder / kCheckpointFile))
      return commitFinishedFolder(st.folder);
    Checkpoint c = readCheckpoint((st.folder / kCheckpointFile).string());
    auto [tag, state] = splitCheckpointTag(c.protocolState);
    return resumeBranch(st.folder, std::move(c), job, state, opt);
  }
  return runBranchFresh(root, job, opt);
}

int resumeBranchSweepCheckpoint(const std::string& runDir, Checkpoint c, const std::string& tag,
                                const std::string& protocolState, const RunOptions& opt) {
  const fs::path dir = cleanPath(runDir);
  if (tag == kSourceTag)
    return resumeSource(dir, std::move(c), protocolState, opt);
  if (tag == kTailTag)
    return resumeTail(dir, std::move(c), protocolState, opt);
  char kind[16] = {};
  std::size_t index = 0;
  if (std::sscanf(tag.c_str(), "branch %15s %zu", kind, &index) == 2 &&
      (std::strcmp(kind, "sweep") == 0 || std::strcmp(kind, "stiff") == 0)) {
    Job job;
    job.kind = std::strcmp(kind, "stiff") == 0 ? Kind::Stiff : Kind::Sweep;
    job.index = index;
    resumeBranch(dir, std::move(c), job, protocolState, opt);
    return 0;
  }
  throw std::runtime_error(fmt::format("{}: checkpoint of an unknown kind ('{}')",
                                       (dir / kCheckpointFile).string(), tag));
}

bool resumeBranchSweepWithoutCheckpoint(const std::string& runDir, const RunOptions& opt,
                                        int& exitCode) {
  const fs::path dir = cleanPath(runDir);
  const bool running = isBranchFolder(runDir);
  if (running && fs::exists(dir / kRowFile)) { // finished, killed before its rename
    commitFinishedFolder(dir);
    exitCode = 0;
    return true;
  }
  if (running)
    throw std::runtime_error(fmt::format(
        "{}: no checkpoint: the branch was stopped before its first one; remove the folder and "
        "run its chute branch again",
        dir.string()));
  if (fs::exists(dir / kBranchSourceFile) && !fs::exists(dir / "summary.json")) {
    exitCode = afterSource(dir, opt, true);
    return true;
  }
  return false;
}

} // namespace chute
