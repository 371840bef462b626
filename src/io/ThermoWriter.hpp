// The thermo time series of a run as CSV, one row per thermo interval.
#pragma once

#include <fstream>
#include <string>

#include "sim/Observables.hpp"

namespace chute {

struct ThermoRow {
  std::int64_t step;
  double time;
  Observables obs;
  std::int64_t rebuilds;
  double stepsPerSecond;
  double thetaDeg;
};

class ThermoWriter {
public:
  // append: continue an existing file (a resumed run) instead of starting one with a header; a
  // missing or empty one is started with its header all the same.
  explicit ThermoWriter(const std::string& path, bool append = false);
  void write(const ThermoRow& row);
  static const char* header();

private:
  std::string path_;
  std::ofstream out_;
};

} // namespace chute
