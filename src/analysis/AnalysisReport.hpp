// The analysis output of a run folder: one CSV per quantity (with its definition in '#' lines)
// and analysis.json with the scalars, their errors and every definition and parameter.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/Analysis.hpp"

namespace chute {

// The summary file; summary.json belongs to `chute run` and is never touched by the analysis.
inline constexpr const char* kAnalysisJson = "analysis.json";

// Writes every file into dir, each through a temporary and a rename, so that an interrupted
// write leaves the earlier version intact. `source` records where the snapshots came from.
// Returns the names of the files written.
std::vector<std::string> writeAnalysisReport(const std::string& dir, const AnalysisResults& r,
                                             const nlohmann::json& source);

nlohmann::json analysisJson(const AnalysisResults& r);

// A few lines for the terminal: phi, KE, z_c, n_c, s_c, Bagnold depth, stress check.
std::string analysisSummaryText(const AnalysisResults& r);

} // namespace chute
