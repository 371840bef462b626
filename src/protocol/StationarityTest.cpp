// Trend fit over the last blocks of the KE and phi series.
#include "protocol/StationarityTest.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace chute {

double trendPerBlock(const std::vector<double>& y) {
  const double n = static_cast<double>(y.size());
  if (y.size() < 2)
    return 0.0;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double x = static_cast<double>(k);
    sx += x, sy += y[k], sxx += x * x, sxy += x * y[k];
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

void StationarityTest::add(double ke, double phi) {
  ke_.push_back(ke);
  phi_.push_back(phi);
}

void StationarityTest::reset() {
  ke_.clear();
  phi_.clear();
}

StationarityVerdict StationarityTest::verdict() const {
  StationarityVerdict v;
  if (ke_.size() < p_.blocks || p_.blocks < 2)
    return v;
  const auto from = static_cast<std::ptrdiff_t>(ke_.size() - p_.blocks);
  const std::vector<double> ke(ke_.begin() + from, ke_.end()), phi(phi_.begin() + from, phi_.end());
  double mean = 0;
  for (double k : ke)
    mean += k / static_cast<double>(ke.size());
  const double span = static_cast<double>(p_.blocks - 1);
  v.keTrend = mean > 0 ? trendPerBlock(ke) * span / mean : 0.0;
  v.phiTrend = trendPerBlock(phi) * span;
  v.steady = std::fabs(v.keTrend) < p_.keDrift && std::fabs(v.phiTrend) < p_.phiDrift;
  return v;
}

std::string StationarityTest::serialize() const {
  std::ostringstream out;
  out << ke_.size();
  char buf[64];
  for (std::size_t k = 0; k < ke_.size(); ++k) {
    std::snprintf(buf, sizeof buf, " %a %a", ke_[k], phi_[k]);
    out << buf;
  }
  return out.str();
}

void StationarityTest::deserialize(const std::string& text) {
  std::istringstream in(text);
  std::size_t n = 0;
  if (!(in >> n))
    throw std::runtime_error("corrupt protocol state: stationarity series");
  reset();
  for (std::size_t k = 0; k < n; ++k) {
    std::string a, b;
    if (!(in >> a >> b))
      throw std::runtime_error("corrupt protocol state: stationarity series");
    add(std::strtod(a.c_str(), nullptr), std::strtod(b.c_str(), nullptr));
  }
}

} // namespace chute
