// Sampling a run for the analysis: dump frames for later, accumulation for now.
#include "app/InRunAnalysis.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "analysis/AnalysisReport.hpp"

namespace chute {

InRunAnalysis::InRunAnalysis(const std::string& runDir, double every, double from, double dt,
                             const AnalysisParams& p)
    : dir_(runDir), analysis_(p) {
  if (every > 0) {
    everySteps_ = std::max<std::int64_t>(1, std::llround(every / dt));
    fromStep_ = std::llround(from / dt);
  }
}

AnalysisParams analysisParamsFor(const RunConfig& cfg) {
  AnalysisParams p;
  p.bulk = cfg.bulk;
  return p;
}

void InRunAnalysis::sample(const Simulation& sim, DumpWriter& dump, bool particleFrameWritten) {
  const auto start = std::chrono::steady_clock::now();
  const Snapshot s = takeSnapshot(sim);
  if (!contacts_)
    contacts_ = std::make_unique<ContactDumpWriter>(
        (std::filesystem::path(dir_) / "dump.contacts").string());
  contacts_->write(s);
  if (!particleFrameWritten)
    dump.write(sim.stepCount(), sim.particles(), sim.params().box);
  analysis_.add(s);
  seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string InRunAnalysis::finish() {
  if (analysis_.frames() == 0)
    return "";
  const AnalysisResults r = analysis_.results();
  const nlohmann::json source = {
      {"mode", "in-run (full-precision snapshots)"},
      {"contact_dump", "dump.contacts"},
      {"particle_dump", "dump.lammpstrj"},
      {"sampling_wall_seconds", seconds_},
  };
  writeAnalysisReport(dir_, r, source);
  return analysisSummaryText(r) + fmt::format("analysis: CSVs and {} in {}\n", kAnalysisJson, dir_);
}

} // namespace chute
