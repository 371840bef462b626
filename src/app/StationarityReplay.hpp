// `chute stationarity RUN_DIR`: the stationarity tests replayed over a recorded thermo.csv, to
// say for each angle when the trend test (StationarityTest) and the correlated one (SteadyFlowTest)
// pass, and why not before.
#pragma once

#include <cstddef>
#include <iosfwd>
#include <string>
#include <vector>

#include "protocol/SteadyFlowTest.hpp"
#include "protocol/TiltProtocol.hpp"

namespace chute {

// The block means of one angle's stretch of the table, as the protocol forms them: samples every
// sampleEvery from the tilt on, block / sampleEvery samples a block, at most maxWait / block
// blocks.
struct ReplayedAngle {
  double thetaDeg = 0;
  std::vector<double> keMeans, phiMeans;
  std::size_t trendPass = 0;  // the block after which the trend test passes (0: never)
  std::size_t steadyPass = 0; // the same for SteadyFlowTest
  std::string why;            // SteadyFlowTest's verdict at its pass, else at the end
};

// Reads thermo.csv rows (columns t, theta, ke_trans, phi_bulk found by name) and splits them into
// the angles the table visits in turn (theta > 0). Throws naming the file and line.
std::vector<ReplayedAngle> replayStationarity(const std::string& thermoPath,
                                              const TiltProtocolParams& p);

// The command: RUN_DIR/config.toml for the settings, RUN_DIR/thermo.csv for the series; prints
// one line per angle on out.
int stationarityCommand(const std::string& runDir, std::ostream& out);

} // namespace chute
