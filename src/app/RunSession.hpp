// One run folder being written: the step loop's outputs (thermo, dumps, analysis samples,
// progress), exact checkpoints, and the closing files. `chute run`, `chute sweep` and
// `chute resume` all drive a simulation through it.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "analysis/Analysis.hpp"
#include "analysis/InRunAnalysis.hpp"
#include "app/ProgressBar.hpp"
#include "config/RunConfig.hpp"
#include "io/DumpWriter.hpp"
#include "io/ThermoWriter.hpp"
#include "protocol/TiltProtocol.hpp"

namespace chute {

struct RunOptions {
  std::string outDir;
  bool quiet = false; // no progress bar
  bool plots = true;  // draw PNGs with the tools/ scripts when python3 + matplotlib exist
};

class RunSession : public ProtocolHost {
public:
  enum class Mode { Run, Sweep };
  // resumed: the folder's files were cut back to a checkpoint and are continued, not started.
  RunSession(Settings settings, RunConfig cfg, RunOptions opt, Mode mode, bool resumed,
             std::int64_t totalSteps);

  void begin(const Simulation& sim); // the t = 0 thermo row and dump frame of a new run
  void advance(Simulation& sim, std::int64_t steps, const std::string& stage) override;
  void sample(const Simulation& sim, double thetaDeg, AngleState state) override;
  void angleDone(const AngleResult& r) override;
  void maybeCheckpoint(const Simulation& sim, const std::string& protocolState) override;
  // Final dump, final.data, in.lammps, summary.json, analysis and plots; prints the summary.
  void finish(const Simulation& sim, const TiltProtocol* protocol);
  // Rows completed before a resume (from the protocol's own record).
  void restoreRows(const std::vector<AngleResult>& rows);

private:
  void writeCheckpoint(const Simulation& sim, const std::string& protocolState);
  void writeSweepTable() const;

  Settings settings_;
  RunConfig cfg_;
  RunOptions opt_;
  Mode mode_;
  bool resumed_;
  std::string dir_;
  std::unique_ptr<ThermoWriter> thermo_;
  std::unique_ptr<DumpWriter> dump_;
  std::unique_ptr<InRunAnalysis> inRun_; // plain runs
  ProgressBar bar_;
  std::int64_t thermoSteps_, dumpSteps_, checkpointSteps_;
  std::int64_t lastCheckpoint_ = -1;
  std::int64_t stepsDone_ = 0;
  double wall_ = 0;
  // Sweeps: the analysis of the angle being sampled, and the table so far.
  std::optional<Analysis> angleAnalysis_;
  std::vector<AngleResult> rows_;
  std::vector<AnalysisResults> rowAnalysis_;
};

// Creates dir (and parents); throws when it exists and is not empty, so nothing is overwritten.
void prepareRunFolder(const std::string& dir);

int runCommand(Settings& settings, const RunOptions& options);
int sweepCommand(Settings& settings, const RunOptions& options);
int resumeCommand(const std::string& runDir, const RunOptions& options);

} // namespace chute
