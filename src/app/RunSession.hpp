// One run folder being written: the step loop's outputs (thermo, dumps, analysis samples,
// progress), exact checkpoints, and the closing files. `chute run`, `chute sweep`, `chute branch`
// and `chute resume` all drive a simulation through it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "analysis/Analysis.hpp"
#include "app/InRunAnalysis.hpp"
#include "app/InitialState.hpp"
#include "app/ProgressBar.hpp"
#include "app/RunCheckpoints.hpp"
#include "app/RunFolder.hpp"
#include "app/SweepTable.hpp"
#include "config/RunConfig.hpp"
#include "io/Checkpoint.hpp"
#include "io/DumpWriter.hpp"
#include "io/ThermoWriter.hpp"
#include "protocol/TiltProtocol.hpp"

namespace chute {

class RunSession : public ProtocolHost {
public:
  // Run: a plain run. Sweep: the tilt-down protocol, one angle folder per row. Branch: one angle
  // of a branch sweep, whose folder is the angle folder itself.
  enum class Mode { Run, Sweep, Branch };
  // Fresh: a new folder. Resumed: the folder's files were cut back to a checkpoint and are
  // continued. Appended: a new stage that goes on writing the folder's time series (the stop
  // search of a branch sweep).
  enum class Start { Fresh, Resumed, Appended };
  RunSession(Settings settings, RunConfig cfg, RunOptions opt, Mode mode, Start start,
             std::int64_t totalSteps);

  void begin(const Simulation& sim); // a thermo row and dump frame of the starting state
  void advance(Simulation& sim, std::int64_t steps, const std::string& stage) override;
  void sample(const Simulation& sim, double thetaDeg, AngleState state) override;
  void discardSamples() override { angleAnalysis_.reset(); }
  void angleDone(const AngleResult& r) override;
  void angleEnded(const Simulation& sim, const AngleResult& r, std::size_t angleIndex) override;
  void maybeCheckpoint(const Simulation& sim, const std::string& protocolState) override;
  // A checkpoint now, whatever the interval (unless checkpoints are off).
  void checkpointNow(const Simulation& sim, const std::string& protocolState);
  // A line written before the protocol state in every checkpoint: it tells `chute resume` which
  // command the folder belongs to (empty: a serial sweep).
  void setCheckpointTag(std::string tag) { tag_ = std::move(tag); }
  // Rows of this session are of this kind ("sweep" or "stiff").
  void setRowKind(std::string kind) { rowKind_ = std::move(kind); }
  // When an angle of sweep_angles ends steadily flowing, write its exact state to path: the last
  // one written, the lowest such angle, is the source of the stiff point.
  void keepSteadyStates(std::string path) { keepPath_ = std::move(path); }

  // Final dump, final.data, in.lammps, summary.json, analysis and plots; prints the summary.
  // Removes the checkpoint, except in a branch (whose driver removes it once its row is safe).
  void finish(const Simulation& sim, const TiltProtocol* protocol);
  // Rows completed before a resume (from the protocol's own record); their contact statistics
  // come from the angle folders.
  void restoreRows(const std::vector<AngleResult>& rows);
  // The analysis of an average that a checkpoint interrupted (Checkpoint::analysisState; empty
  // when the checkpoint was not taken inside an average). `source` names the file for errors.
  void restoreAngleAnalysis(const std::string& state, const std::string& source);
  void setRows(std::vector<SweepRow> rows) { rows_ = std::move(rows); }
  // A row measured elsewhere (the stiff point) joins the table.
  void addRow(const SweepRow& row);
  const std::vector<SweepRow>& rows() const { return rows_; }
  const std::string& checkpointTag() const { return tag_; }

private:
  // What the mode changes, decided once (choicesFor) rather than at each place it matters.
  struct ModeChoices {
    bool inRunAnalysis = false;   // samples the analysis as it steps (a plain run)
    bool ownCheckpoints = false;  // checkpoints from advance(): no protocol asks (a plain run)
    bool writesTable = false;     // each row to its row.json and sweep.csv at once (a sweep)
    bool folderIsAngle = false;   // the run folder is the row's angle folder (a branch)
    bool clockFromZero = false;   // a fresh session counts its checkpoints from step 0; a
                                  // branch's clock goes on from its source's
    bool summaryHasAngle = false; // summary.json gives the row as "angle" (a branch)
    bool keepsCheckpoint = false; // finish() leaves the checkpoint to the driver, which removes
                                  // it once the row is safe (a branch)
  };
  static ModeChoices choicesFor(Mode mode);

  SweepRow rowFor(const AngleResult& r) const; // this session's row of an angle's result
  std::filesystem::path folderOf(const SweepRow& row) const;
  void writeCheckpoint(const Simulation& sim, const std::string& protocolState);
  Checkpoint checkpointOf(const Simulation& sim, const std::string& protocolState) const;
  // A stop request between the protocol's resume points: the last of them is written (if it is
  // not on disk already) and the run stops at this step (see pendingResume_).
  [[noreturn]] void stopBetweenResumePoints(const Simulation& sim);

  // The steps of finish().
  struct StepRate {
    bool stepped = false; // false when resumed at the very end: no rate, not a rate of 0
    double perSecond = 0;
  };
  StepRate stepRate() const;
  void writeFinalFiles(const Simulation& sim); // last thermo row and frame, final.data, in.lammps
  void writeSummary(const Simulation& sim, const Observables& obs,
                    const TiltProtocol* protocol) const;
  void printSummary(const Simulation& sim, const Observables& obs,
                    const TiltProtocol* protocol) const;
  bool analyseRun(); // true when there is an analysis to plot
  void drawRunPlots(bool analysed, bool sweep) const;

  Settings settings_;
  RunConfig cfg_;
  RunOptions opt_;
  ModeChoices mode_;
  Start start_;
  std::string dir_;
  std::unique_ptr<ThermoWriter> thermo_;
  std::unique_ptr<DumpWriter> dump_;
  std::unique_ptr<InRunAnalysis> inRun_; // plain runs
  ProgressBar bar_;
  std::int64_t thermoSteps_, dumpSteps_, checkpointSteps_;
  std::int64_t lastCheckpoint_ = -1;
  // The protocol's last resume point that no checkpoint on disk holds yet (a sweep or branch):
  // what a stop request inside the protocol's next stretch of steps writes, so that the run stops
  // at once and resumes bit for bit from there (it steps that stretch again).
  std::optional<Checkpoint> pendingResume_;
  std::int64_t stepsDone_ = 0;
  double wall_ = 0;
  std::string tag_;
  std::string rowKind_ = "sweep";
  std::string keepPath_;
  // Sweeps: the analysis of the angle being sampled, and the table so far.
  std::optional<Analysis> angleAnalysis_;
  std::vector<SweepRow> rows_;
};

} // namespace chute
