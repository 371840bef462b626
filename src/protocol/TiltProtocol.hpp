// The paper's experiment as a state machine: erase history at 26 degrees, lower the tilt in unit
// steps waiting for steady flow and averaging at each, find the angle where flow stops, relax
// that pile with extra damping, then tilt it to zero and relax again.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "protocol/StationarityTest.hpp"
#include "protocol/SteadyFlowTest.hpp"
#include "sim/Observables.hpp"
#include "sim/Simulation.hpp"

namespace chute {

// Which stationarity test decides that a flow is steady: the fitted trend of the last blocks
// (StationarityTest), or the correlation-aware test (SteadyFlowTest).
enum class SteadyTest { Trend, Correlated };

struct TiltProtocolParams {
  std::vector<double> flowAngles = {26, 25, 24, 23, 22, 21, 20}; // degrees, descending
  double belowStep = 0.5;          // degrees: below the last flowing angle, step down by this
  double minAngle = 10.0;          // degrees: give up looking for arrest below this
  double block = 10.0;             // tau: one block of the stationarity series
  double maxWait = 2000.0;         // tau: an angle that is not steady by then is reported unsteady
  double average = 200.0;          // tau: averaging window in steady flow
  double sampleEvery = 0.2;        // tau: configurations in the window (paper: 1000 in 200 tau)
  double stopKE = 1e-3;            // m g d per sphere: below this the flow has stopped
  double restKE = 1e-8;            // m g d per sphere: a static pile (paper footnote 5)
  double stopDamping = 2.0;        // sqrt(g/d): global damping added once the flow stopped
  double maxRelax = 1000.0;        // tau: relaxation limit of a stopped pile
  int staticConfigs = 5;           // configurations measured in a static pile
  double staticSpacing = 1.0;      // tau between them
  StationarityParams stationarity; // its horizonBlocks is set by stationarityTest()
  SteadyTest steadyTest = SteadyTest::Correlated;
  std::size_t steadyMinBlocks = 40; // Correlated: blocks after the transient, at least

  // The test as the protocol runs it: the drift that matters is the one the average would see,
  // so it is projected over average / block blocks.
  StationarityParams stationarityTest() const {
    StationarityParams s = stationarity;
    s.horizonBlocks = average / block;
    return s;
  }
  // The correlated test with the same allowances, horizon and sigmas.
  SteadyFlowParams steadyFlowTest() const {
    SteadyFlowParams s;
    s.horizonBlocks = average / block;
    s.keDrift = stationarity.keDrift;
    s.phiDrift = stationarity.phiDrift;
    s.sigmas = stationarity.sigmas;
    s.minBlocks = steadyMinBlocks;
    return s;
  }
};

enum class AngleState { Flowing, Unsteady, Stopped, Static };
const char* toString(AngleState s);

// The row of the sweep table for one angle.
struct AngleResult {
  double thetaDeg = 0;
  AngleState state = AngleState::Flowing;
  double tSteady = 0; // tau spent waiting (flowing) or relaxing (stopped, static)
  double ke = 0, keErr = 0, phi = 0, phiErr = 0;
  int configurations = 0;
  // False when max_relax ended a stopped or static pile's relaxation with KE still at or above
  // rest_ke. Only the live report of the row reads it, so it is not serialised.
  bool relaxed = true;
  // The change across the averaging window by the least-squares line through its samples: of KE
  // relative to the mean, of phi absolute. The block error treats the window as stationary; what
  // the test let through of a slow trend is reported beside it. NaN without an average.
  double keDrift = std::numeric_limits<double>::quiet_NaN();
  double phiDrift = std::numeric_limits<double>::quiet_NaN();
};

// What a row's reader must be told (each one line, without the "chute: warning: " prefix): an
// angle that never became steady, a pile that did not relax below rest_ke within max_relax, or
// one that did but whose configurations, measured after, average above it.
std::vector<std::string> rowWarnings(const AngleResult& r, const TiltProtocolParams& p);

// What the protocol needs from the program that runs it: stepping with output and progress,
// analysis samples, checkpoints, and the table rows as they complete.
class ProtocolHost {
public:
  virtual ~ProtocolHost() = default;
  virtual void advance(Simulation& sim, std::int64_t steps, const std::string& stage) = 0;
  virtual void sample(const Simulation& sim, double thetaDeg, AngleState state) = 0;
  // Forget the samples of the angle under way: its flow stopped during the average, and the
  // angle is measured again as a stopped pile.
  virtual void discardSamples() = 0;
  virtual void angleDone(const AngleResult& r) = 0;
  // Called wherever a run may resume from (block boundaries, each sample of an average, each
  // chunk of a relaxation, each finished row); the host decides whether the interval calls for a
  // checkpoint.
  virtual void maybeCheckpoint(const Simulation& sim, const std::string& protocolState) = 0;
  // Called right after angleDone with the state the angle ended in and the angle's index (the
  // listed angles first, then the steps below them); a host may keep that state, e.g. as the
  // source of the stiff point.
  virtual void angleEnded(const Simulation& /*sim*/, const AngleResult& /*r*/,
                          std::size_t /*angleIndex*/) {}
};

class TiltProtocol {
public:
  // Starts at the first listed angle, waiting for steady flow.
  TiltProtocol(TiltProtocolParams p, BulkRegion bulk);
  // Runs to the end (or to the stopAfter angle), or continues from a state written by an earlier
  // maybeCheckpoint.
  void run(Simulation& sim, ProtocolHost& host, const std::string& resumeFrom = "");
  const std::vector<AngleResult>& results() const { return results_; }
  // Loads a state written by maybeCheckpoint, or the hex text of an older chute's checkpoint
  // (run() with resumeFrom does the same).
  void restore(const std::string& state) { deserialize(state); }
  // The exact state, as maybeCheckpoint hands it to the host: binary (TiltProtocolState.hpp).
  std::string state() const { return serialize(); }

  // Branch runs (chute sweep --branches). Begin at the angle with this index instead of the
  // first, waiting for steady flow there; `done` are the rows of the angles before it.
  void startAt(std::size_t angleIndex, std::vector<AngleResult> done = {});
  // Begin with the tilt of a stopped pile to zero (the last stage of the experiment).
  void startTiltToZero(std::vector<AngleResult> done);
  // End run() as soon as the row of this angle index is done (flowing, unsteady or stopped):
  // one branch, or the source stage at the first angle. Not part of the saved state.
  void stopAfter(std::size_t angleIndex) { stopAfter_ = angleIndex; }
  // The tilt of the angle with this index.
  double angleAt(std::size_t angleIndex) const;
  std::size_t listedAngles() const { return p_.flowAngles.size(); }
  // theta_r bracketed by the lowest angle whose flow did not stop (steady or not) and the highest
  // stopped one, whatever order the rows came in; NaN when not found.
  double lastFlowing() const;
  double firstStopped() const;
  // The run summary's line on theta_r: the bracket, or why there is none (the flow never stopped
  // above sweep_min_angle, had stopped already at the first angle, or branches disagree).
  struct Repose {
    bool bracketed = false;
    std::string text;
  };
  Repose reposeSummary() const;

private:
  enum class Stage { Wait, Average, Relax, TiltToZero, Done };
  std::string serialize() const;
  void deserialize(const std::string& state);
  // The stages, each run() step one of them: a block of the wait for steady flow, the average,
  // and a stopped (Relax) or tilted (TiltToZero) pile relaxed with damping, then measured.
  void waitForSteadyFlow(Simulation& sim, ProtocolHost& host);
  void average(Simulation& sim, ProtocolHost& host);
  void relaxAndMeasurePile(Simulation& sim, ProtocolHost& host);
  // Their parts: the KE and phi of one block; the average's samples (false: the flow stopped
  // during it); the damped relaxation (returns the KE it ended with); the static pile's row.
  std::pair<double, double> blockMeans(Simulation& sim, ProtocolHost& host);
  bool sampleAverage(Simulation& sim, ProtocolHost& host, std::size_t samples);
  double relax(Simulation& sim, ProtocolHost& host, std::int64_t chunk);
  AngleResult measurePile(Simulation& sim, ProtocolHost& host, std::int64_t chunk, bool relaxed);
  AngleResult averageRow(std::size_t samples) const;
  void startRelax();
  std::string label() const; // the tilt, as the progress line names it
  void nextAngle();
  // After the row of a flowing, unsteady or stopped angle: the next stage, or Done at stopAfter.
  void rowDone(Simulation& sim, ProtocolHost& host);
  std::int64_t steps(const Simulation& sim, double tau) const;
  // The rows of lastFlowing and firstStopped; null where there is none.
  std::pair<const AngleResult*, const AngleResult*> reposeRows() const;
  // Where the wait stands, for the progress line: the blocks so far, or the test's margins.
  std::string waitNote() const;

  TiltProtocolParams p_;
  BulkRegion bulk_;
  Stage stage_ = Stage::Wait;
  std::size_t angleIndex_ = 0;
  double theta_ = 0;
  double waited_ = 0; // tau in the current stage
  StationarityTest series_;
  std::vector<double> averageKe_, averagePhi_; // the samples of the average under way
  std::vector<AngleResult> results_;
  std::size_t stopAfter_ = static_cast<std::size_t>(-1);
};

} // namespace chute
