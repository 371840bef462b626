// The commands of a single folder: chute run, chute sweep (serial), and chute resume of any
// folder a command left with a checkpoint (branch sweeps go on in BranchSweep).
#pragma once

#include <string>

#include "app/RunFolder.hpp"
#include "config/Settings.hpp"

namespace chute {

int runCommand(Settings& settings, const RunOptions& options);
int sweepCommand(Settings& settings, const RunOptions& options);
int resumeCommand(const std::string& runDir, const RunOptions& options);

} // namespace chute
