// A run folder's checkpoints: RunSession writing them on its schedule, the tag split off the
// protocol state, and the outputs cut back to a checkpoint's lengths for a resume.
#include "app/RunCheckpoints.hpp"
#include "app/StopRequest.hpp"

#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

#include "app/RunFiles.hpp"
#include "app/RunSession.hpp"

namespace fs = std::filesystem;

namespace chute {

namespace {
std::uint64_t fileBytes(const fs::path& p) {
  std::error_code ec;
  const auto n = fs::file_size(p, ec);
  return ec ? 0 : n;
}
} // namespace

void RunSession::maybeCheckpoint(const Simulation& sim, const std::string& protocolState) {
  // A stop request is served at the first chance to checkpoint: every step of a plain run, the
  // next sample or block end of the protocol.
  if (stopRequested()) {
    writeCheckpoint(sim, protocolState);
    throw StopRequested(fmt::format("{} at t = {:.6g} tau: the checkpoint is written; continue "
                                    "with chute resume {}",
                                    signalName(stopSignal()), sim.time(), dir_));
  }
  if (lastCheckpoint_ < 0) // the schedule counts from the start, or from where this process began
    lastCheckpoint_ = start_ == Start::Fresh && mode_.clockFromZero ? 0 : sim.stepCount();
  if (checkpointSteps_ > 0 && sim.stepCount() - lastCheckpoint_ >= checkpointSteps_) {
    writeCheckpoint(sim, protocolState);
  } else if (!mode_.ownCheckpoints) {
    // Kept in memory (a copy of the state at each resume point of the protocol: every sample,
    // block end or relaxation chunk), so that a stop request need not wait for the next one.
    pendingResume_ = checkpointOf(sim, protocolState);
  }
}

void RunSession::stopBetweenResumePoints(const Simulation& sim) {
  const fs::path file = fs::path(dir_) / kCheckpointFile;
  if (pendingResume_) {
    chute::writeCheckpoint(file.string(), *pendingResume_);
    lastCheckpoint_ = pendingResume_->state.step;
  }
  const std::string name = signalName(stopSignal());
  if (!fs::exists(file))
    throw StopRequested(fmt::format("{} at t = {:.6g} tau, before the first checkpoint: nothing to "
                                    "resume; run the same command again with --out {}",
                                    name, sim.time(), dir_));
  const double at = static_cast<double>(lastCheckpoint_) * sim.params().dt;
  throw StopRequested(fmt::format("{} at t = {:.6g} tau: the checkpoint of t = {:.6g} tau (the "
                                  "last resume point) is written; continue with chute resume {}",
                                  name, sim.time(), at, dir_));
}

void RunSession::checkpointNow(const Simulation& sim, const std::string& protocolState) {
  if (checkpointSteps_ > 0)
    writeCheckpoint(sim, protocolState);
}

void RunSession::writeCheckpoint(const Simulation& sim, const std::string& protocolState) {
  chute::writeCheckpoint((fs::path(dir_) / kCheckpointFile).string(),
                         checkpointOf(sim, protocolState));
  lastCheckpoint_ = sim.stepCount();
  pendingResume_.reset();
}

Checkpoint RunSession::checkpointOf(const Simulation& sim, const std::string& protocolState) const {
  const fs::path out(dir_);
  Checkpoint c;
  c.configToml = settings_.toToml();
  c.protocolState = tag_.empty() ? protocolState : tag_ + "\n" + protocolState;
  c.thermoBytes = fileBytes(out / kThermoFile);
  c.dumpBytes = fileBytes(out / kDumpFile);
  c.contactBytes = fileBytes(out / kContactsFile);
  c.state = sim.exportState();
  if (angleAnalysis_)
    c.analysisState = angleAnalysis_->saveState();
  return c;
}

std::pair<std::string, std::string> splitCheckpointTag(const std::string& protocolState) {
  if (protocolState.rfind("branch", 0) != 0)
    return {"", protocolState};
  const auto eol = protocolState.find('\n');
  if (eol == std::string::npos)
    return {protocolState, ""};
  return {protocolState.substr(0, eol), protocolState.substr(eol + 1)};
}

void cutOutputsToCheckpoint(const std::string& dirName, const Checkpoint& c) {
  const fs::path dir(dirName);
  // What follows the checkpoint is written again, the same bit for bit. An output the folder
  // does not have (carried without it, tools/carry-run.sh) starts afresh: the checkpoint is
  // first rewritten with its length 0, so that a kill before the next checkpoint still resumes.
  Checkpoint fresh;
  bool missing = false;
  for (auto [name, bytes] : {std::pair{kThermoFile, &Checkpoint::thermoBytes},
                             std::pair{kDumpFile, &Checkpoint::dumpBytes},
                             std::pair{kContactsFile, &Checkpoint::contactBytes}}) {
    const fs::path f = dir / name;
    if (fs::exists(f)) {
      if (fileBytes(f) < c.*bytes)
        throw std::runtime_error(fmt::format("{}: shorter than the checkpoint says ({} < {} bytes)",
                                             f.string(), fileBytes(f), c.*bytes));
      fs::resize_file(f, c.*bytes);
    } else if (c.*bytes > 0) {
      if (!missing)
        fresh = c;
      missing = true;
      fresh.*bytes = 0;
    }
  }
  if (missing)
    chute::writeCheckpoint((dir / kCheckpointFile).string(), fresh);
}

} // namespace chute
