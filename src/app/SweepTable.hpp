// The sweep's table: one row per angle (and the stiff point), kept exactly in row.json inside
// each angle folder, and sweep.csv written from the rows. A branch sweep gathers its rows from
// the folders its separate processes wrote.
#pragma once

#include <string>
#include <vector>

#include "analysis/BlockAverage.hpp"
#include "protocol/TiltProtocol.hpp"

namespace chute {

inline constexpr const char* kRowFile = "row.json";

struct SweepRow {
  AngleResult r;
  std::string kind = "sweep"; // "sweep": the tilt-down protocol; "stiff": the stiff point
  double kn = 0;              // m g/d: the normal stiffness the row was measured with
  Estimate zc, nc, sc;        // bulk contact statistics; NaN without analysis samples
  std::string folder;         // the angle folder, relative to the run folder
};

// angle_<theta, 05.2f>_<suffix>, e.g. angle_25.00_flowing, angle_20.00_stiff.
std::string angleFolderName(double thetaDeg, const std::string& suffix);
// The folder a row's analysis goes to: its state, or "stiff" for the stiff point.
std::string angleFolderName(const SweepRow& row);
AngleState angleStateFromString(const std::string& s); // throws std::invalid_argument

// row.json, written atomically; doubles are written with round-trip precision.
void writeRowFile(const std::string& folder, const SweepRow& row);
// Throws std::runtime_error naming the file when it is missing or malformed.
SweepRow readRowFile(const std::string& path);
// Every angle_*/row.json of a run folder: the protocol's rows by descending tilt (a stopped pile
// before the static one at the same tilt), then the stiff point.
std::vector<SweepRow> gatherRows(const std::string& runDir);

// RUN_DIR/sweep.csv, atomically.
void writeSweepTable(const std::string& runDir, const std::vector<SweepRow>& rows);

} // namespace chute
