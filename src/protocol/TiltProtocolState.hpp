// A TiltProtocol's exact state as a checkpoint carries it, and its encodings: the binary records
// of io/BinaryArchive (written), and the hex text that older checkpoints hold (still read).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "protocol/TiltProtocol.hpp"

namespace chute {

struct TiltProtocolState {
  int stage = 0; // TiltProtocol's stage: 0 wait, 1 average, 2 relax, 3 tilt to zero, 4 done
  std::size_t angleIndex = 0;
  double theta = 0;
  double waited = 0;                         // tau in the current stage
  std::vector<double> seriesKe, seriesPhi;   // the stationarity test's block means
  std::vector<AngleResult> rows;             // `relaxed` is not kept (reads back true)
  std::vector<double> averageKe, averagePhi; // the samples of the average under way
};

// The binary form, beginning with the 8 bytes kTiltStateMagic: not "branch", so that a serial
// sweep's checkpoint is not taken for a tagged one (splitCheckpointTag), and not "stage", the
// start of the text form.
inline constexpr char kTiltStateMagic[8] = {'C', 'H', 'U', 'T', 'E', 'T', 'P', '1'};
std::string encodeTiltProtocolState(const TiltProtocolState& s);

// Either form, told apart by the magic. Of the text, also the forms written before the drifts
// ("results" rows without them, which stay NaN) and before the average's samples (none).
// Throws std::runtime_error when the state is corrupt.
TiltProtocolState decodeTiltProtocolState(const std::string& bytes);

} // namespace chute
