// A branch sweep's jobs (the branches and the stiff point), their folders and where each stands,
// and the source they start from. Internal to the branch sweep's files (see BranchSweep.hpp).
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "app/SweepTable.hpp"
#include "config/RunConfig.hpp"
#include "config/Settings.hpp"
#include "io/Checkpoint.hpp"

namespace chute {

inline constexpr const char* kBranchesFile = "branches.json"; // how the sweep was started (jobs)
inline constexpr const char* kBranchFinalState = "final.chk"; // a branch's exact end state
inline constexpr const char* kBranchLogs = "logs";            // the branch processes' output
// The tag lines of the source stage's and the tail stage's checkpoints (a branch's is
// "branch sweep|stiff INDEX").
inline constexpr const char* kSourceTag = "branch-source";
inline constexpr const char* kTailTag = "branch-tail";

enum class Kind { Sweep, Stiff }; // a flowing branch of the tilt-down protocol; the stiff point

struct Job {
  Kind kind = Kind::Sweep;
  std::size_t index = 0; // the angle's index in the protocol (sweep_angles)
  double theta = 0;
};

const char* kindName(Kind k);    // "sweep" or "stiff", as rows and checkpoint tags say it
std::string label(const Job& j); // "24 deg", "stiff point at 21 deg"
std::string runningName(const Job& j);
// The folder names a finished job may have.
std::vector<std::string> finishedNames(const Job& j);

// A folder argument as a path without a trailing separator, and the run folder above it.
std::filesystem::path cleanPath(const std::string& dir);
std::filesystem::path parentOf(const std::filesystem::path& p);

enum class Status { Absent, Running, Done };
struct JobStatus {
  Status status = Status::Absent;
  std::filesystem::path folder;
  std::optional<SweepRow> row;
};
JobStatus statusOf(const std::filesystem::path& root, const Job& j);
// A running job with neither checkpoint nor row is removed, so that it starts afresh.
JobStatus restartIfUnstarted(const JobStatus& s);

// The settings of the checkpoint in file; its exact state goes to keep if asked.
SavedSettings loadSettingsFrom(const std::filesystem::path& file, Checkpoint* keep = nullptr);
// The same of root's branch_source.chk, which must exist.
SavedSettings loadSource(const std::filesystem::path& root, Checkpoint* keep = nullptr);

std::vector<Job> flowingJobs(const RunConfig& cfg); // every listed angle after the first
Job lastJob(const RunConfig& cfg);
std::string angleList(const RunConfig& cfg); // the branch angles, "25, 24, 23"

// The stiff point of the source in file (stiff_source.chk).
Job stiffJobFrom(const std::filesystem::path& file);

// Where a branch sweep's stiff point stands: Ready (its angle is known), Pending (a listed angle
// below the lowest steady one found so far is not done), or None (none flowed steadily).
struct StiffPlan {
  enum State { Pending, None, Ready } state = Pending;
  Job job;
};
// Writes stiff_source.chk once the lowest steadily flowing angle is known.
StiffPlan planStiffPoint(const std::filesystem::path& root, const RunConfig& cfg);

} // namespace chute
