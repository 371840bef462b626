// The analysis as a run samples it: every analyze_every tau, a contact dump frame and a
// particle dump frame for `chute analyze`, and the same snapshot accumulated in memory for the
// CSVs written at the end. It reads the simulation through const references only.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "analysis/Analysis.hpp"
#include "config/RunConfig.hpp"
#include "io/ContactDumpWriter.hpp"
#include "io/DumpWriter.hpp"
#include "sim/Simulation.hpp"

namespace chute {

class InRunAnalysis {
public:
  // every (tau) = 0 switches the sampling off; samples start at time `from` (tau).
  InRunAnalysis(const std::string& runDir, double every, double from, double dt,
                const AnalysisParams& p);
  bool enabled() const { return everySteps_ > 0; }
  bool due(std::int64_t step) const {
    return everySteps_ > 0 && step > 0 && step >= fromStep_ && step % everySteps_ == 0;
  }
  // Writes the contact frame, and a particle frame unless the run wrote one at this step.
  void sample(const Simulation& sim, DumpWriter& dump, bool particleFrameWritten);
  std::size_t samples() const { return analysis_.frames(); }
  // Writes the CSVs and analysis.json into the run folder when anything was sampled; returns
  // the terminal summary, or an empty string.
  std::string finish();

private:
  std::string dir_;
  std::int64_t everySteps_ = 0, fromStep_ = 0;
  Analysis analysis_;
  std::unique_ptr<ContactDumpWriter> contacts_;
  double seconds_ = 0; // wall time spent sampling, reported in analysis.json
};

// The analysis definitions a run's settings imply (the bulk region of bulk_bottom/bulk_top).
AnalysisParams analysisParamsFor(const RunConfig& cfg);

} // namespace chute
