// `chute analyze RUN_DIR`: the analysis pass over the snapshots a run folder holds.
#pragma once

#include <limits>
#include <string>

#include "analysis/AnalysisParams.hpp"

namespace chute {

struct AnalyzeOptions {
  std::string runDir;
  double from = 0; // tau: configurations before this are left out (the transient)
  double to = std::numeric_limits<double>::infinity();
  // Overrides of the analysis definitions; NaN keeps the default (or the run's bulk_* setting).
  double bulkBottom = std::numeric_limits<double>::quiet_NaN();
  double bulkTop = std::numeric_limits<double>::quiet_NaN();
  double forceSlab = std::numeric_limits<double>::quiet_NaN();
  double profileBin = std::numeric_limits<double>::quiet_NaN();
  double plasticTolerance = std::numeric_limits<double>::quiet_NaN();
  double grBin = std::numeric_limits<double>::quiet_NaN();
  double grMax = std::numeric_limits<double>::quiet_NaN();
  int blocks = 0;
  bool quiet = false;
  bool plots = true;
};

// Reads RUN_DIR/config.toml, dump.contacts and dump.lammpstrj completely before writing
// anything, then writes the CSVs and analysis.json (summary.json is the run's and stays).
// Throws std::runtime_error / std::invalid_argument with a one-line message naming the file.
int analyzeCommand(const AnalyzeOptions& options);

} // namespace chute
