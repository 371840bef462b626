// `chute run`: set up, step, write the run folder, print the summary.
#pragma once

#include <string>

#include "config/Settings.hpp"

namespace chute {

struct RunOptions {
  std::string outDir; // must not exist or be empty
  bool quiet = false; // no progress bar, summary only
  bool plots = true;  // draw PNGs with tools/plot_run.py when python3 + matplotlib exist
};

int runCommand(Settings& settings, const RunOptions& options);

// Creates dir (and parents); throws when it exists and is not empty, so nothing is overwritten.
void prepareRunFolder(const std::string& dir);

} // namespace chute
