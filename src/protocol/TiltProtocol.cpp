// The tilt-down state machine; every decision is a test on measured KE and phi.
#include "protocol/TiltProtocol.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <span>
#include <utility>

#include <fmt/format.h>

#include "analysis/BlockAverage.hpp"
#include "analysis/TimeSeriesStatistics.hpp"
#include "protocol/TiltProtocolState.hpp"

namespace chute {

namespace {
// Mean and correlation-aware standard error of a series of configurations: sqrt(s^2 g / N), g
// the statistical inefficiency (pymbar's estimator): a static pile's few configurations.
Estimate seriesMean(const std::vector<double>& v) {
  const MeanWithError m = meanWithError(v);
  return {.value = m.mean, .error = m.error};
}

} // namespace

const char* toString(AngleState s) {
  switch (s) {
  case AngleState::Flowing:
    return "flowing";
  case AngleState::Unsteady:
    return "unsteady";
  case AngleState::Stopped:
    return "stopped";
  case AngleState::Static:
    return "static";
  }
  return "?";
}

std::int64_t TiltProtocol::steps(const Simulation& sim, double tau) const {
  return std::max<std::int64_t>(1, std::llround(tau / sim.params().dt));
}

TiltProtocol::TiltProtocol(TiltProtocolParams p, BulkRegion bulk)
    : p_(std::move(p)), bulk_(bulk), series_(p_.stationarityTest()) {
  theta_ = p_.flowAngles.at(0);
}

double TiltProtocol::angleAt(std::size_t index) const {
  const std::size_t n = p_.flowAngles.size();
  return index < n ? p_.flowAngles[index]
                   : p_.flowAngles.back() - p_.belowStep * static_cast<double>(index - n + 1);
}

void TiltProtocol::startAt(std::size_t angleIndex, std::vector<AngleResult> done) {
  angleIndex_ = angleIndex;
  theta_ = angleAt(angleIndex);
  series_.reset();
  waited_ = 0;
  stage_ = theta_ < p_.minAngle - 1e-12 ? Stage::Done : Stage::Wait;
  results_ = std::move(done);
}

void TiltProtocol::startTiltToZero(std::vector<AngleResult> done) {
  series_.reset();
  waited_ = 0;
  theta_ = 0.0;
  stage_ = Stage::TiltToZero;
  results_ = std::move(done);
}

void TiltProtocol::nextAngle() {
  ++angleIndex_;
  theta_ = angleAt(angleIndex_);
  series_.reset();
  waited_ = 0;
  stage_ = theta_ < p_.minAngle - 1e-12 ? Stage::Done : Stage::Wait;
}

void TiltProtocol::rowDone(Simulation& sim, ProtocolHost& host) {
  const AngleResult& r = results_.back();
  host.angleDone(r);
  host.angleEnded(sim, r, angleIndex_);
  if (r.state == AngleState::Static || angleIndex_ == stopAfter_) {
    stage_ = Stage::Done;
  } else if (r.state == AngleState::Stopped) {
    stage_ = Stage::TiltToZero;
    theta_ = 0.0;
    waited_ = 0;
  } else {
    nextAngle();
  }
}

std::pair<const AngleResult*, const AngleResult*> TiltProtocol::reposeRows() const {
  const AngleResult* moving = nullptr;
  const AngleResult* stopped = nullptr;
  for (const auto& r : results_) {
    const bool notStopped = r.state == AngleState::Flowing || r.state == AngleState::Unsteady;
    if (notStopped && (!moving || r.thetaDeg < moving->thetaDeg))
      moving = &r;
    if (r.state == AngleState::Stopped && (!stopped || r.thetaDeg > stopped->thetaDeg))
      stopped = &r;
  }
  return {moving, stopped};
}

double TiltProtocol::lastFlowing() const {
  const AngleResult* moving = reposeRows().first;
  return moving ? moving->thetaDeg : std::numeric_limits<double>::quiet_NaN();
}

double TiltProtocol::firstStopped() const {
  const AngleResult* stopped = reposeRows().second;
  return stopped ? stopped->thetaDeg : std::numeric_limits<double>::quiet_NaN();
}

TiltProtocol::Repose TiltProtocol::reposeSummary() const {
  const auto rows = reposeRows();
  const AngleResult* moving = rows.first;
  const AngleResult* stopped = rows.second;
  // An unsteady angle brackets theta_r as well as a steady one: its flow had not stopped.
  const auto movingText = [&] {
    return fmt::format("{} at {:g} deg",
                       moving->state == AngleState::Unsteady ? "moving (never steady)" : "flowing",
                       moving->thetaDeg);
  };
  // Branches reach each angle independently; one that stopped above one that did not (only they
  // can) brackets nothing.
  if (moving && stopped && stopped->thetaDeg >= moving->thetaDeg)
    return {false, fmt::format("no single angle of repose: stopped at {:g} deg, yet {}",
                               stopped->thetaDeg, movingText())};
  if (moving && stopped)
    return {true,
            fmt::format("angle of repose between {:g} and {:g} deg: {}, stopped at {:g} deg",
                        stopped->thetaDeg, moving->thetaDeg, movingText(), stopped->thetaDeg)};
  if (moving)
    return {false, fmt::format("no angle of repose: the flow never stopped down to "
                               "sweep_min_angle ({:g} deg), last {}; no static pile was made",
                               p_.minAngle, movingText())};
  if (stopped)
    return {false, fmt::format("no angle of repose: the pile had stopped already at the first "
                               "angle, {:g} deg; theta_r is above it",
                               stopped->thetaDeg)};
  return {false, "no angle of repose: no angle was measured"};
}

std::vector<std::string> rowWarnings(const AngleResult& r, const TiltProtocolParams& p) {
  std::vector<std::string> out;
  if (r.state == AngleState::Unsteady)
    out.push_back(fmt::format("the flow at {:g} deg never became steady within steady_max_wait "
                              "({:g} tau waited); its row holds the last block's KE and phi, not "
                              "an average",
                              r.thetaDeg, r.tSteady));
  const bool pile = r.state == AngleState::Stopped || r.state == AngleState::Static;
  if (pile && !r.relaxed)
    out.push_back(fmt::format("the pile at {:g} deg did not relax below rest_ke ({:g} m g d) "
                              "within max_relax ({:g} tau); its row is measured all the same",
                              r.thetaDeg, p.restKE, p.maxRelax));
  else if (pile && r.ke >= p.restKE)
    out.push_back(fmt::format("the pile at {:g} deg relaxed below rest_ke ({:g} m g d), but its "
                              "{} configurations, measured after, average KE {:.3g} m g d per "
                              "sphere: something in it still moves",
                              r.thetaDeg, p.restKE, r.configurations, r.ke));
  return out;
}

std::string TiltProtocol::waitNote() const {
  if (p_.steadyTest == SteadyTest::Correlated)
    return series_.blocks() == 0
               ? "block 1"
               : judgeSteadyFlow(series_.keMeans(), series_.phiMeans(), p_.steadyFlowTest()).why;
  const StationarityParams& sp = p_.stationarity;
  if (series_.blocks() < sp.blocks)
    return fmt::format("block {} of the {} fitted", series_.blocks() + 1, sp.blocks);
  const StationarityVerdict v = series_.verdict();
  const std::string note = fmt::format(
      "drift over the average at {:g} sigma, fitted over {} blocks: KE {:.1f}% ({:.3g}% allowed), "
      "phi {:.4f} ({:.4f} allowed)",
      sp.sigmas, v.window, 100 * v.keBound, 100 * sp.keDrift, v.phiBound, sp.phiDrift);
  // Said, because such a wait may pass only by luck or run to steady_max_wait.
  if (v.keScatter >= sp.keDrift || v.phiScatter >= sp.phiDrift)
    return note +
           fmt::format("; the scatter alone gives KE {:.1f}%, phi {:.4f}{}", 100 * v.keScatter,
                       v.phiScatter,
                       sp.maxBlocks > sp.blocks ? "" : " (steady_max_blocks widens the fit)");
  return note;
}

void TiltProtocol::run(Simulation& sim, ProtocolHost& host, const std::string& resumeFrom) {
  if (!resumeFrom.empty())
    deserialize(resumeFrom);
  while (stage_ != Stage::Done) {
    sim.setTheta(theta_);
    switch (stage_) {
    case Stage::Wait:
      waitForSteadyFlow(sim, host);
      break;
    case Stage::Average:
      average(sim, host);
      break;
    case Stage::Relax:
    case Stage::TiltToZero:
      relaxAndMeasurePile(sim, host);
      break;
    case Stage::Done:
      break;
    }
  }
}

std::string TiltProtocol::label() const {
  return fmt::format("{:g} deg", theta_);
}

void TiltProtocol::startRelax() {
  stage_ = Stage::Relax;
  waited_ = 0;
}

// One block of the wait: its means join the series, which says whether the flow has stopped, is
// steady, or has been waited for as long as allowed.
void TiltProtocol::waitForSteadyFlow(Simulation& sim, ProtocolHost& host) {
  sim.setGlobalDamping(0.0);
  const auto [ke, phi] = blockMeans(sim, host);
  series_.add(ke, phi);
  waited_ += p_.block;
  if (ke < p_.stopKE) {
    startRelax();
  } else if (p_.steadyTest == SteadyTest::Correlated
                 ? judgeSteadyFlow(series_.keMeans(), series_.phiMeans(), p_.steadyFlowTest())
                       .steady
                 : series_.verdict().steady) {
    stage_ = Stage::Average;
  } else if (waited_ >= p_.maxWait) {
    // The last block, not an average: no error to give.
    const double none = std::numeric_limits<double>::quiet_NaN();
    results_.push_back({.thetaDeg = theta_,
                        .state = AngleState::Unsteady,
                        .tSteady = waited_,
                        .ke = ke,
                        .keErr = none,
                        .phi = phi,
                        .phiErr = none,
                        .configurations = 0});
    rowDone(sim, host);
  }
  host.maybeCheckpoint(sim, serialize());
}

std::pair<double, double> TiltProtocol::blockMeans(Simulation& sim, ProtocolHost& host) {
  const std::int64_t sampleSteps = steps(sim, p_.sampleEvery);
  const auto perBlock = std::max<std::int64_t>(1, std::llround(p_.block / p_.sampleEvery));
  const std::string wait = "waiting for steady flow at " + label() + " (" + waitNote() + ")";
  double ke = 0, phi = 0;
  for (std::int64_t k = 0; k < perBlock; ++k) {
    host.advance(sim, sampleSteps, wait);
    const Observables o = measure(sim, bulk_);
    ke += o.keTrans / static_cast<double>(perBlock);
    phi += o.phiBulk / static_cast<double>(perBlock);
  }
  return {ke, phi};
}

void TiltProtocol::average(Simulation& sim, ProtocolHost& host) {
  const auto n = static_cast<std::size_t>(
      std::max<std::int64_t>(1, std::llround(p_.average / p_.sampleEvery)));
  if (!sampleAverage(sim, host, n)) {
    averageKe_.clear();
    averagePhi_.clear();
    host.discardSamples();
    startRelax();
    host.maybeCheckpoint(sim, serialize());
    return;
  }
  const AngleResult row = averageRow(n);
  averageKe_.clear();
  averagePhi_.clear();
  results_.push_back(row);
  rowDone(sim, host);
  host.maybeCheckpoint(sim, serialize());
}

// Sample by sample, with a checkpoint allowed after each: a resumed run continues the average
// where it was (the host's checkpoint carries its analysis of the samples).
bool TiltProtocol::sampleAverage(Simulation& sim, ProtocolHost& host, std::size_t samples) {
  const std::int64_t sampleSteps = steps(sim, p_.sampleEvery);
  while (averageKe_.size() < samples) {
    host.advance(sim, sampleSteps, "averaging steady flow at " + label());
    const Observables o = measure(sim, bulk_);
    // A flow near the angle of repose may pass the test and still stop (footnote 5 applies
    // whenever KE falls below stop_ke): the angle is then a stopped one, not an average of flow
    // and rest.
    if (o.keTrans < p_.stopKE)
      return false;
    averageKe_.push_back(o.keTrans);
    averagePhi_.push_back(o.phiBulk);
    host.sample(sim, theta_, AngleState::Flowing);
    if (averageKe_.size() < samples)
      host.maybeCheckpoint(sim, serialize());
  }
  return true;
}

AngleResult TiltProtocol::averageRow(std::size_t samples) const {
  // Where the steady stretch starts: the correlated test's end of the transient, or the blocks
  // the trend test fitted.
  const std::size_t start =
      p_.steadyTest == SteadyTest::Correlated
          ? judgeSteadyFlow(series_.keMeans(), series_.phiMeans(), p_.steadyFlowTest()).transientEnd
          : series_.blocks() - std::min(series_.blocks(), series_.verdict().window);
  const auto perBlock =
      static_cast<std::size_t>(std::max<std::int64_t>(1, std::llround(p_.block / p_.sampleEvery)));
  const auto since = [&](const std::vector<double>& blocks) {
    return std::span<const double>(blocks).subspan(std::min(start, blocks.size()));
  };
  const MeanWithError k = windowMeanWithError(averageKe_, since(series_.keMeans()), perBlock);
  const MeanWithError f = windowMeanWithError(averagePhi_, since(series_.phiMeans()), perBlock);
  AngleResult row{.thetaDeg = theta_,
                  .state = AngleState::Flowing,
                  .tSteady = waited_,
                  .ke = k.mean,
                  .keErr = k.error,
                  .phi = f.mean,
                  .phiErr = f.error,
                  .configurations = static_cast<int>(samples)};
  // Over the window's length, as the stationarity test projects its drift; one sample has no
  // trend to report.
  if (samples >= 2) {
    const double across = static_cast<double>(samples);
    if (k.mean > 0)
      row.keDrift = fitTrend(averageKe_).slope * across / k.mean;
    row.phiDrift = fitTrend(averagePhi_).slope * across;
  }
  return row;
}

// Relax (stopped at theta_) or TiltToZero (the stopped pile at theta = 0).
void TiltProtocol::relaxAndMeasurePile(Simulation& sim, ProtocolHost& host) {
  // Paper, footnote 5: extra global damping once KE < 1e-3 m g d, until KE < 1e-8 m g d.
  sim.setGlobalDamping(p_.stopDamping);
  const std::int64_t chunk = steps(sim, p_.staticSpacing);
  const double ke = relax(sim, host, chunk);
  results_.push_back(measurePile(sim, host, chunk, ke < p_.restKE));
  rowDone(sim, host);
  host.maybeCheckpoint(sim, serialize());
}

double TiltProtocol::relax(Simulation& sim, ProtocolHost& host, std::int64_t chunk) {
  // At least one chunk (waited_ is 0 on entry): a pile that was at rest before a change of tilt
  // is not at rest after. A run resumed from a checkpoint taken in this loop tests the pile
  // before it steps, as the uninterrupted loop does after that checkpoint.
  double ke = measure(sim, bulk_).keTrans;
  while (waited_ == 0 || (ke >= p_.restKE && waited_ < p_.maxRelax)) {
    host.advance(sim, chunk, "relaxing the stopped pile at " + label());
    waited_ += p_.staticSpacing;
    ke = measure(sim, bulk_).keTrans;
    host.maybeCheckpoint(sim, serialize());
  }
  return ke;
}

AngleResult TiltProtocol::measurePile(Simulation& sim, ProtocolHost& host, std::int64_t chunk,
                                      bool relaxed) {
  const AngleState state = stage_ == Stage::Relax ? AngleState::Stopped : AngleState::Static;
  std::vector<double> kes, phis;
  for (int c = 0; c < p_.staticConfigs; ++c) {
    if (c > 0)
      host.advance(sim, chunk, "measuring the static pile at " + label());
    const Observables o = measure(sim, bulk_);
    kes.push_back(o.keTrans);
    phis.push_back(o.phiBulk);
    host.sample(sim, theta_, state);
  }
  const Estimate k = seriesMean(kes), f = seriesMean(phis);
  return {.thetaDeg = theta_,
          .state = state,
          .tSteady = waited_,
          .ke = k.value,
          .keErr = k.error,
          .phi = f.value,
          .phiErr = f.error,
          .configurations = p_.staticConfigs,
          .relaxed = relaxed};
}

std::string TiltProtocol::serialize() const {
  TiltProtocolState s;
  s.stage = static_cast<int>(stage_);
  s.angleIndex = angleIndex_;
  s.theta = theta_;
  s.waited = waited_;
  s.seriesKe = series_.keMeans();
  s.seriesPhi = series_.phiMeans();
  s.rows = results_;
  s.averageKe = averageKe_;
  s.averagePhi = averagePhi_;
  return encodeTiltProtocolState(s);
}

void TiltProtocol::deserialize(const std::string& state) {
  TiltProtocolState s = decodeTiltProtocolState(state);
  stage_ = static_cast<Stage>(s.stage);
  angleIndex_ = s.angleIndex;
  theta_ = s.theta;
  waited_ = s.waited;
  series_.restore(std::move(s.seriesKe), std::move(s.seriesPhi));
  results_ = std::move(s.rows);
  averageKe_ = std::move(s.averageKe);
  averagePhi_ = std::move(s.averagePhi);
}

} // namespace chute
