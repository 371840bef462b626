// A run's figures, drawn by tools/chute-tools in a Python that has matplotlib. The run's own
// results never depend on it: a failure here is reported in one line and nothing else changes.
#pragma once

#include <filesystem>
#include <string>

namespace chute {

// Runs `chute-tools SUBCOMMAND RUN_DIR` (plot-run, plot-sweep or plot-analysis) with its output
// discarded and its errors shown. The interpreter is $CHUTE_PYTHON when set, otherwise the first
// of `python3` on PATH and Debian's /usr/bin/python3 that can import matplotlib; the tools are
// found in $CHUTE_TOOLS_DIR, or in the `tools/` folder beside or above the executable, so that a
// moved checkout still plots. Returns true when the figures were drawn; otherwise prints one
// line to stderr saying why.
bool drawPlots(const std::string& subcommand, const std::filesystem::path& runDir);

} // namespace chute
