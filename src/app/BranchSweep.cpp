// Branch sweep: the source stage, single branches, the local process pool, and the collector.
#include "app/BranchSweep.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <stdexcept>
#include <vector>

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <omp.h>

#include "app/Plotting.hpp"
#include "io/AtomicFile.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace chute {

namespace {
constexpr const char* kBranchesFile = "branches.json"; // how the sweep was started (jobs)
constexpr const char* kFinalState = "final.chk";       // a branch's exact end state
constexpr const char* kLogs = "logs";                  // the branch processes' output
constexpr const char* kSourceTag = "branch-source";
constexpr const char* kTailTag = "branch-tail";

enum class Kind { Sweep, Stiff }; // a flowing branch of the tilt-down protocol; the stiff point

struct Job {
  Kind kind = Kind::Sweep;
  std::size_t index = 0; // the angle's index in the protocol (sweep_angles)
  double theta = 0;
};

const char* kindName(Kind k) {
  return k == Kind::Stiff ? "stiff" : "sweep";
}

std::string label(const Job& j) {
  return j.kind == Kind::Stiff ? fmt::format("stiff point at {:g} deg", j.theta)
                               : fmt::format("{:g} deg", j.theta);
}

std::string runningName(const Job& j) {
  return angleFolderName(j.theta, j.kind == Kind::Stiff ? "stiff-running" : "running");
}

// The folder names a finished job may have.
std::vector<std::string> finishedNames(const Job& j) {
  if (j.kind == Kind::Stiff)
    return {angleFolderName(j.theta, "stiff")};
  return {angleFolderName(j.theta, "flowing"), angleFolderName(j.theta, "unsteady"),
          angleFolderName(j.theta, "stopped")};
}

// A folder argument as a path without a trailing separator, and the run folder above it.
fs::path cleanPath(const std::string& dir) {
  fs::path p(dir);
  if (!p.has_filename())
    p = p.parent_path();
  return p;
}
fs::path parentOf(const fs::path& p) {
  const fs::path up = p.parent_path();
  return up.empty() ? fs::path(".") : up;
}

enum class Status { Absent, Running, Done };
struct JobStatus {
  Status status = Status::Absent;
  fs::path folder;
  std::optional<SweepRow> row;
};

JobStatus statusOf(const fs::path& root, const Job& j) {
  JobStatus s;
  for (const auto& name : finishedNames(j))
    if (fs::exists(root / name / kRowFile)) {
      s.status = Status::Done;
      s.folder = root / name;
      s.row = readRowFile((s.folder / kRowFile).string());
      return s;
    }
  if (fs::exists(root / runningName(j))) {
    s.status = Status::Running;
    s.folder = root / runningName(j);
  }
  return s;
}

// A job killed after making its folder but before its first checkpoint has nothing to go on
// from; its folder holds only the first moments of a run that starts again the same, bit for
// bit. So such a folder (no checkpoint, no row) is removed and the job starts afresh; one that a
// running process holds is left alone (FolderLock throws).
JobStatus restartIfUnstarted(const JobStatus& s) {
  if (s.status != Status::Running || fs::exists(s.folder / kCheckpointFile) ||
      fs::exists(s.folder / kRowFile))
    return s;
  { const FolderLock inUse(s.folder.string()); }
  fs::remove_all(s.folder);
  return JobStatus{};
}

// The settings of the checkpoint in file; its exact state goes to keep if asked.
SavedSettings loadSettingsFrom(const fs::path& file, Checkpoint* keep = nullptr) {
  Checkpoint c = readCheckpoint(file.string());
  SavedSettings s = settingsFromToml(c.configToml, file.string());
  if (keep)
    *keep = std::move(c);
  return s;
}

SavedSettings loadSource(const fs::path& root, Checkpoint* keep = nullptr) {
  const fs::path f = root / kBranchSourceFile;
  if (!fs::exists(f))
    throw std::runtime_error(fmt::format(
        "{}: missing: {} is not a branch sweep, or its first stage has not finished (start one "
        "with chute sweep --branches, continue one with chute resume)",
        f.string(), root.string()));
  return loadSettingsFrom(f, keep);
}

std::vector<Job> flowingJobs(const RunConfig& cfg) {
  std::vector<Job> jobs;
  const auto& a = cfg.protocol.flowAngles;
  for (std::size_t i = 1; i < a.size(); ++i)
    jobs.push_back({Kind::Sweep, i, a[i]});
  return jobs;
}

Job lastJob(const RunConfig& cfg) {
  const auto& a = cfg.protocol.flowAngles;
  return {Kind::Sweep, a.size() - 1, a.back()};
}

std::string angleList(const RunConfig& cfg) {
  std::string s;
  for (const Job& j : flowingJobs(cfg))
    s += (s.empty() ? "" : ", ") + fmt::format("{:g}", j.theta);
  return s;
}

// The stiff point of the source in file (stiff_source.chk).
Job stiffJobFrom(const fs::path& file) {
  Checkpoint c;
  const RunConfig cfg = loadSettingsFrom(file, &c).cfg;
  const std::size_t i = stiffSourceIndex(c, cfg, file.string());
  return {Kind::Stiff, i, cfg.protocol.flowAngles[i]};
}

// Where a branch sweep's stiff point stands: Ready (its angle is known), Pending (a listed angle
// below the lowest steady one found so far is not done), or None (none flowed steadily).
struct StiffPlan {
  enum State { Pending, None, Ready } state = Pending;
  Job job;
};

// Each branch's end state is its folder's final.chk (the first angle's, branch_source.chk). Once
// the lowest steadily flowing angle is known, its state is copied to stiff_source.chk, the file
// the stiff point starts from in a serial sweep too (which writes it as it goes).
StiffPlan planStiffPoint(const fs::path& root, const RunConfig& cfg) {
  const fs::path file = root / kStiffSourceFile;
  if (fs::exists(file))
    return {StiffPlan::Ready, stiffJobFrom(file)};
  const auto& a = cfg.protocol.flowAngles;
  for (std::size_t i = a.size(); i-- > 0;) {
    const JobStatus st = statusOf(root, {Kind::Sweep, i, a[i]});
    if (st.status != Status::Done)
      return {StiffPlan::Pending, {}};
    if (!isStiffSourceRow(st.row->r))
      continue;
    const fs::path from = i == 0 ? root / kBranchSourceFile : st.folder / kFinalState;
    const Checkpoint c = readCheckpoint(from.string());
    writeStiffSource(file.string(), c.configToml, c.state, i);
    return {StiffPlan::Ready, {Kind::Stiff, i, a[i]}};
  }
  return {StiffPlan::None, {}};
}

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

// A branch folder whose row.json was written but which was not renamed yet (its checkpoint is
// removed just before the rename).
SweepRow commitFinishedFolder(const fs::path& work) {
  return commitBranchFolder(parentOf(work), work, readRowFile((work / kRowFile).string()));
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
  writeCheckpoint((work / kFinalState).string(), fin);
  const SweepRow row = session.rows().back();
  writeRowFile(work.string(), row);
  return commitBranchFolder(root, work, row);
}

SweepRow runBranchFresh(const fs::path& root, const Job& job, const RunOptions& optIn) {
  const fs::path sourceFile =
      root / (job.kind == Kind::Stiff ? kStiffSourceFile : kBranchSourceFile);
  Checkpoint src = readCheckpoint(sourceFile.string());
  SavedSettings saved = settingsFromToml(src.configToml, sourceFile.string());
  Settings& settings = saved.settings;
  RunConfig& cfg = saved.cfg;
  const double dtSource = settings.real("dt");
  if (job.kind == Kind::Stiff) {
    settings = stiffSettings(settings);
    cfg = RunConfig::from(settings);
  }
  for (const auto& name : finishedNames(job))
    if (fs::exists(root / name))
      throw std::runtime_error(fmt::format("{}: exists: the {} branch has run already",
                                           (root / name).string(), label(job)));
  const fs::path work = root / runningName(job);
  if (fs::exists(work))
    throw std::runtime_error(fmt::format("{}: exists: the {} branch is running or was "
                                         "interrupted; continue it with chute resume {}",
                                         work.string(), label(job), work.string()));
  RunOptions opt = optIn;
  opt.outDir = work.string();
  prepareRunFolder(opt.outDir);
  const FolderLock lock(opt.outDir);
  writeFileAtomically((work / "config.toml").string(),
                      [&](std::ostream& o) { o << settings.toToml(); });

  SimulationState state = std::move(src.state);
  if (job.kind == Kind::Stiff) // the clock goes on from the source's time at the new step
    state.step = std::llround(static_cast<double>(state.step) * dtSource / cfg.sim.dt);
  Simulation sim(cfg.sim, std::move(state));
  if (job.kind == Kind::Stiff)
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

// ---- the local process pool ----------------------------------------------------------------

std::string lastLine(const fs::path& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line)) {
    const auto cr = line.rfind('\r'); // a progress bar redraws its line
    if (cr != std::string::npos)
      line = line.substr(cr + 1);
    if (line.find_first_not_of(" \t") != std::string::npos)
      last = line;
  }
  return last;
}

// Starts /proc/self/exe (this very program) with args; stdout and stderr append to log.
pid_t launch(const std::vector<std::string>& args, const fs::path& log, int threads) {
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e)
    if (std::strncmp(*e, "OMP_NUM_THREADS=", 16) != 0)
      env.emplace_back(*e);
  env.push_back(fmt::format("OMP_NUM_THREADS={}", threads));
  std::vector<char*> argv, envp;
  static char exe[] = "/proc/self/exe";
  argv.push_back(exe);
  for (const auto& a : args)
    argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  for (auto& e : env)
    envp.push_back(e.data());
  envp.push_back(nullptr);
  const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (out < 0)
    throw std::runtime_error(
        fmt::format("{}: cannot open: {}", log.string(), std::strerror(errno)));
  const int in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    // Only async-signal-safe calls between fork and exec. A branch dies with its parent (it can
    // be continued from its checkpoint).
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent)
      ::_exit(127);
    if (in >= 0)
      ::dup2(in, 0);
    ::dup2(out, 1);
    ::dup2(out, 2);
    ::execve(exe, argv.data(), envp.data());
    ::_exit(127);
  }
  ::close(out);
  if (in >= 0)
    ::close(in);
  if (pid < 0)
    throw std::runtime_error(
        fmt::format("cannot start a branch process: {}", std::strerror(errno)));
  return pid;
}

void runBranchesLocally(const fs::path& root, const SavedSettings& src, int jobs,
                        const RunOptions& opt) {
  const int threads = std::max(1, omp_get_max_threads() / jobs);
  const Job last = lastJob(src.cfg);
  // The last angle first: the stiff point (the longest job, dt ten times smaller) starts from
  // its end state as soon as it is done, if it flowed steadily.
  std::deque<Job> queue;
  bool stiffQueued = false;
  auto queueStiffIfDue = [&] {
    if (!src.cfg.stiffPoint || stiffQueued)
      return;
    const StiffPlan plan = planStiffPoint(root, src.cfg);
    if (plan.state == StiffPlan::Ready && statusOf(root, plan.job).status != Status::Done) {
      queue.push_front(plan.job);
      stiffQueued = true;
    }
  };
  std::vector<Job> order = {last};
  for (const Job& j : flowingJobs(src.cfg))
    if (j.index != last.index)
      order.push_back(j);
  for (const Job& j : order)
    if (statusOf(root, j).status != Status::Done)
      queue.push_back(j);
  queueStiffIfDue();
  fs::create_directories(root / kLogs);
  auto logOf = [&](const Job& j) {
    return root / kLogs /
           (angleFolderName(j.theta, j.kind == Kind::Stiff ? "stiff" : "branch") + ".log");
  };

  std::map<pid_t, Job> running;
  std::vector<std::string> failures;
  int finished = 0;
  while (!queue.empty() || !running.empty()) {
    while (static_cast<int>(running.size()) < jobs && !queue.empty()) {
      const Job j = queue.front();
      queue.pop_front();
      std::vector<std::string> args;
      const JobStatus st = restartIfUnstarted(statusOf(root, j));
      if (st.status == Status::Running)
        args = {"resume", st.folder.string()};
      else if (j.kind == Kind::Stiff)
        args = {"branch", root.string(), "--stiff"};
      else
        args = {"branch", root.string(), "--angle", fmt::format("{}", j.theta)};
      args.push_back("--quiet");
      if (!opt.plots)
        args.push_back("--no-plots");
      const pid_t pid = launch(args, logOf(j), threads);
      running[pid] = j;
      if (!opt.quiet)
        std::cerr << fmt::format("chute: {} the {} branch ({} threads, log {})\n",
                                 st.status == Status::Running ? "continuing" : "started", label(j),
                                 threads, logOf(j).string());
    }
    int status = 0;
    const pid_t w = ::waitpid(-1, &status, 0);
    if (w < 0) {
      if (errno == EINTR)
        continue;
      throw std::runtime_error(fmt::format("waiting for the branches: {}", std::strerror(errno)));
    }
    const auto it = running.find(w);
    if (it == running.end())
      continue;
    const Job j = it->second;
    running.erase(it);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      ++finished;
      if (!opt.quiet)
        std::cerr << fmt::format("chute: the {} branch is done ({} finished, {} running, {} "
                                 "waiting)\n",
                                 label(j), finished, running.size(), queue.size());
      if (j.kind == Kind::Sweep)
        queueStiffIfDue();
    } else {
      const std::string why = WIFEXITED(status)
                                  ? fmt::format("exit code {}", WEXITSTATUS(status))
                                  : fmt::format("killed by signal {}", WTERMSIG(status));
      std::string msg = lastLine(logOf(j));
      if (msg.rfind("chute: error: ", 0) == 0)
        msg = msg.substr(14);
      failures.push_back(fmt::format("{} ({}{}{})", label(j), why, msg.empty() ? "" : ": ", msg));
    }
  }
  if (!failures.empty()) {
    std::string all;
    for (const auto& f : failures)
      all += (all.empty() ? "" : "; ") + f;
    throw std::runtime_error(fmt::format("{} branch{} failed: {}; logs in {}", failures.size(),
                                         failures.size() > 1 ? "es" : "", all,
                                         (root / kLogs).string()));
  }
}

// ---- after the source stage, and the collector ---------------------------------------------

int collectInto(const fs::path& root, const RunOptions& opt);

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

  // Which branches are done?
  std::vector<std::string> missing;
  auto note = [&](const Job& j, const JobStatus& s) {
    if (s.status == Status::Running)
      missing.push_back(fmt::format("{} (unfinished: {})", label(j), s.folder.string()));
    else if (s.status == Status::Absent)
      missing.push_back(fmt::format("{} (not started)", label(j)));
  };
  for (const Job& j : flowingJobs(src.cfg))
    note(j, statusOf(root, j));
  const JobStatus lastStatus = statusOf(root, lastJob(src.cfg));
  if (src.cfg.stiffPoint) {
    const StiffPlan plan = planStiffPoint(root, src.cfg);
    if (plan.state == StiffPlan::Pending)
      missing.push_back("the stiff point (once the branches are done)");
    else if (plan.state == StiffPlan::Ready)
      note(plan.job, statusOf(root, plan.job));
  }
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

  // The stop search continues serially from the last angle's end state; if a branch stopped,
  // the highest stopped pile is tilted to zero instead.
  // The rows of the listed angles (the source and the branches); folders a killed earlier
  // attempt at the stop search may have left are not among them.
  std::vector<SweepRow> main;
  for (const auto& r : rowsOfKind(rows, false))
    for (double a : src.cfg.protocol.flowAngles)
      if (r.r.thetaDeg == a && r.r.state != AngleState::Static)
        main.push_back(r);
  std::vector<AngleResult> done;
  for (const auto& r : main)
    done.push_back(r.r);
  TiltProtocol protocol(src.cfg.protocol, src.cfg.bulk);
  fs::path from = lastStatus.folder / kFinalState;
  const SweepRow* stopped = nullptr;
  for (const auto& r : main)
    if (r.r.state == AngleState::Stopped) {
      stopped = &r;
      break;
    }
  if (stopped) {
    from = stopped->r.thetaDeg == src.cfg.protocol.flowAngles.front()
               ? root / kBranchSourceFile
               : root / stopped->folder / kFinalState;
    protocol.startTiltToZero(done);
  } else {
    protocol.startAt(src.cfg.protocol.flowAngles.size(), done);
  }
  Checkpoint fc = readCheckpoint(from.string());
  Simulation sim(src.cfg.sim, std::move(fc.state));
  if (!opt.quiet)
    std::cerr << fmt::format("chute: every branch is done; {} in {} from {} at t = {:.4g} tau\n",
                             stopped ? "the static pile at 0 deg" : "the stop search",
                             root.string(), from.string(), sim.time());
  RunSession session(src.settings, src.cfg, opt, RunSession::Mode::Sweep,
                     RunSession::Start::Appended, 0);
  session.setCheckpointTag(kTailTag);
  session.setRows(main);
  session.checkpointNow(sim, protocol.state()); // resumable from the start
  return finishTail(root, sim, protocol, session);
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
