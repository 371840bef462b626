// The analysis pass: every quantity accumulated configuration by configuration, from snapshots
// taken in a run or read back from a run folder, and the results with their errors.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "analysis/AnalysisParams.hpp"
#include "analysis/ContactStatistics.hpp"
#include "analysis/DepthProfiles.hpp"
#include "analysis/PairCorrelation.hpp"
#include "analysis/StructureFactor.hpp"
#include "sim/Snapshot.hpp"

namespace chute {

struct AnalysisResults {
  AnalysisParams params;
  std::size_t frames = 0;
  std::int64_t firstStep = 0, lastStep = 0;
  double firstTime = 0, lastTime = 0, thetaDeg = 0, mu = 0;
  PeriodicBox box;
  ContactStatisticsResult contacts;
  PairCorrelationResult gr;
  DepthProfilesResult profiles;
  StructureFactorResult sq;
};

class Analysis {
public:
  explicit Analysis(const AnalysisParams& p = {});
  // Reads s only. The first snapshot fixes the box and the height range of the profiles.
  void add(const Snapshot& s);
  std::size_t frames() const { return frames_; }
  AnalysisResults results() const;
  // Everything accumulated so far, exactly: a checkpoint taken in the middle of an average
  // carries it, and restoreState on an Analysis of the same parameters continues from it.
  std::string saveState() const;
  // Throws a one-line std::runtime_error naming `source` when the bytes are not such a state.
  void restoreState(const std::string& bytes, const std::string& source);

private:
  AnalysisParams p_;
  std::size_t frames_ = 0;
  std::int64_t firstStep_ = 0, lastStep_ = 0;
  double firstTime_ = 0, lastTime_ = 0, theta_ = 0, mu_ = 0;
  PeriodicBox box_;
  ContactStatistics contacts_;
  StructureFactor sq_;
  std::optional<PairCorrelation> gr_;
  std::optional<DepthProfiles> profiles_;
};

} // namespace chute
