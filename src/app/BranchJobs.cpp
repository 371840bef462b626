// A branch sweep's jobs: their folder names, where each stands, the source, the stiff point's plan.
#include "app/BranchJobs.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "app/BranchSweep.hpp"
#include "app/RunCheckpoints.hpp"
#include "app/RunFolder.hpp"
#include "app/StiffSource.hpp"

namespace fs = std::filesystem;

namespace chute {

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

std::vector<std::string> finishedNames(const Job& j) {
  if (j.kind == Kind::Stiff)
    return {angleFolderName(j.theta, "stiff")};
  return {angleFolderName(j.theta, "flowing"), angleFolderName(j.theta, "unsteady"),
          angleFolderName(j.theta, "stopped")};
}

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

SavedSettings loadSettingsFrom(const fs::path& file, Checkpoint* keep) {
  Checkpoint c = readCheckpoint(file.string());
  SavedSettings s = settingsFromToml(c.configToml, file.string());
  if (keep)
    *keep = std::move(c);
  return s;
}

SavedSettings loadSource(const fs::path& root, Checkpoint* keep) {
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

Job stiffJobFrom(const fs::path& file) {
  Checkpoint c;
  const RunConfig cfg = loadSettingsFrom(file, &c).cfg;
  const std::size_t i = stiffSourceIndex(c, cfg, file.string());
  return {Kind::Stiff, i, cfg.protocol.flowAngles[i]};
}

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
    const fs::path from = i == 0 ? root / kBranchSourceFile : st.folder / kBranchFinalState;
    const Checkpoint c = readCheckpoint(from.string());
    writeStiffSource(file.string(), c.configToml, c.state, i);
    return {StiffPlan::Ready, {Kind::Stiff, i, a[i]}};
  }
  return {StiffPlan::None, {}};
}

} // namespace chute
