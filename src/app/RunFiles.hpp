// The names of a run folder's time series, shared by the session's files (internal to src/app).
#pragma once

namespace chute {

inline constexpr const char* kThermoFile = "thermo.csv";
inline constexpr const char* kDumpFile = "dump.lammpstrj";
inline constexpr const char* kContactsFile = "dump.contacts";

} // namespace chute
