// The sweep with parallel flowing branches (the paper: a flowing angle gives the same state
// whether approached from above or below). Stages, each resumable from its own checkpoint:
//
//   1. source   chute sweep --branches: the first angle (26 deg) exactly as the serial sweep,
//               its end state saved exactly in RUN/branch_source.chk;
//   2. branches chute branch RUN --angle A, one process an angle, each from branch_source.chk,
//               in RUN/angle_<A>_running/, renamed to angle_<A>_<state>/ when done; once the
//               lowest angle that flowed steadily is known (the last one, if it did), its end
//               state is copied to RUN/stiff_source.chk, from which chute branch RUN --stiff
//               runs the stiff point into angle_<A>_stiff/;
//   3. collect  chute sweep --collect RUN: once every branch is done, the stop search and the
//               static piles continue serially in RUN from the last angle's end state (or tilt
//               the highest stopped branch to zero), then sweep.csv, summary.json, figures.
//
// `chute sweep --branches --jobs J` runs all three, with at most J branch processes at a time.
#pragma once

#include <optional>
#include <string>

#include "app/RunSession.hpp"
#include "app/StiffSource.hpp"
#include "app/SweepTable.hpp"
#include "config/Settings.hpp"
#include "io/Checkpoint.hpp"

namespace chute {

inline constexpr const char* kBranchSourceFile = "branch_source.chk";

struct BranchSweepOptions {
  int jobs = 1;             // branch processes at a time
  bool prepareOnly = false; // stop after the source stage (a cluster job array runs the rest)
};

// chute sweep --branches [--jobs J] [--prepare]
int branchSweepCommand(Settings& settings, const RunOptions& options, BranchSweepOptions branch);
// chute branch RUN_DIR --angle THETA | --stiff: one branch in this process.
int branchCommand(const std::string& runDir, const std::string& angle, bool stiff,
                  const RunOptions& options);
// chute sweep --collect RUN_DIR
int collectCommand(const std::string& runDir, const RunOptions& options);

// The stiff point of a serial sweep, in this process: run, continued, or already done; nothing
// when there is no stiff_source.chk.
std::optional<SweepRow> stiffPointInProcess(const std::string& runDir, const RunOptions& options);

// A branch's folder while it runs: angle_<theta>_running or angle_<theta>_stiff-running.
bool isBranchFolder(const std::string& dir);

// For chute resume: a checkpoint whose tag names a branch-sweep stage.
int resumeBranchSweepCheckpoint(const std::string& runDir, Checkpoint checkpoint,
                                const std::string& tag, const std::string& protocolState,
                                const RunOptions& options);
// For chute resume of a folder without checkpoint.chk: a branch sweep between its stages
// (continues it), or a finished branch not yet renamed (renames it). False: neither.
bool resumeBranchSweepWithoutCheckpoint(const std::string& runDir, const RunOptions& options,
                                        int& exitCode);

} // namespace chute
