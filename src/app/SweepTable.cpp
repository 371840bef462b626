// row.json and sweep.csv.
#include "app/SweepTable.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "io/AtomicFile.hpp"

namespace fs = std::filesystem;

namespace chute {

namespace {
nlohmann::json number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

double numberFrom(const nlohmann::json& j) {
  return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN();
}

nlohmann::json estimate(const Estimate& e) {
  return {{"value", number(e.value)}, {"error", number(e.error)}};
}

Estimate estimateFrom(const nlohmann::json& j) {
  Estimate e;
  if (j.is_object()) {
    e.value = numberFrom(j.value("value", nlohmann::json()));
    e.error = numberFrom(j.value("error", nlohmann::json()));
  }
  return e;
}

// A count held in an int: a whole number from 0 to INT_MAX (a JSON 2e300 converted to int would
// be undefined behaviour).
int countFrom(const nlohmann::json& j, const char* key) {
  const bool whole = j.is_number_unsigned() ? j.get<std::uint64_t>() <= INT_MAX
                     : j.is_number_integer()
                         ? j.get<std::int64_t>() >= 0 && j.get<std::int64_t>() <= INT_MAX
                         : false;
  if (!whole)
    throw std::invalid_argument(
        fmt::format("'{}' = {}: expected a whole number from 0 to {}", key, j.dump(), INT_MAX));
  return static_cast<int>(j.get<std::int64_t>());
}

int stateOrder(AngleState s) {
  return s == AngleState::Static ? 2 : s == AngleState::Stopped ? 1 : 0;
}
} // namespace

std::string angleFolderName(double thetaDeg, const std::string& suffix) {
  return fmt::format("angle_{:05.2f}_{}", thetaDeg, suffix);
}

std::string angleFolderName(const SweepRow& row) {
  return angleFolderName(row.r.thetaDeg, row.kind == "stiff" ? "stiff" : toString(row.r.state));
}

AngleState angleStateFromString(const std::string& s) {
  for (AngleState a :
       {AngleState::Flowing, AngleState::Unsteady, AngleState::Stopped, AngleState::Static})
    if (s == toString(a))
      return a;
  throw std::invalid_argument(fmt::format("unknown angle state '{}'", s));
}

void writeRowFile(const std::string& folder, const SweepRow& row) {
  const AngleResult& r = row.r;
  const nlohmann::json js = {
      {"theta_deg", r.thetaDeg},
      {"state", toString(r.state)},
      {"kind", row.kind},
      {"t_wait_tau", r.tSteady},
      {"ke", r.ke},
      {"ke_err", r.keErr},
      {"phi", r.phi},
      {"phi_err", r.phiErr},
      {"ke_drift", number(r.keDrift)},
      {"phi_drift", number(r.phiDrift)},
      {"configurations", r.configurations},
      {"kn", row.kn},
      {"z_c", estimate(row.zc)},
      {"n_c", estimate(row.nc)},
      {"s_c", estimate(row.sc)},
      {"folder", row.folder},
  };
  writeFileAtomically((fs::path(folder) / kRowFile).string(),
                      [&](std::ostream& o) { o << js.dump(2) << "\n"; });
}

SweepRow readRowFile(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error(fmt::format("{}: cannot open", path));
  try {
    const auto js = nlohmann::json::parse(in);
    SweepRow row;
    row.r.thetaDeg = js.at("theta_deg").get<double>();
    row.r.state = angleStateFromString(js.at("state").get<std::string>());
    row.kind = js.at("kind").get<std::string>();
    row.r.tSteady = numberFrom(js.at("t_wait_tau"));
    row.r.ke = numberFrom(js.at("ke"));
    row.r.keErr = numberFrom(js.at("ke_err"));
    row.r.phi = numberFrom(js.at("phi"));
    row.r.phiErr = numberFrom(js.at("phi_err"));
    // Absent from the row files of runs from before the window drifts were reported.
    row.r.keDrift = numberFrom(js.value("ke_drift", nlohmann::json()));
    row.r.phiDrift = numberFrom(js.value("phi_drift", nlohmann::json()));
    row.r.configurations = countFrom(js.at("configurations"), "configurations");
    row.kn = js.at("kn").get<double>();
    row.zc = estimateFrom(js.at("z_c"));
    row.nc = estimateFrom(js.at("n_c"));
    row.sc = estimateFrom(js.at("s_c"));
    row.folder = js.at("folder").get<std::string>();
    return row;
  } catch (const std::exception& e) {
    throw std::runtime_error(fmt::format("{}: malformed row file: {}", path, e.what()));
  }
}

std::vector<SweepRow> gatherRows(const std::string& runDir) {
  std::vector<SweepRow> rows;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(runDir, ec)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_directory() || name.rfind("angle_", 0) != 0 ||
        !fs::exists(entry.path() / kRowFile))
      continue;
    rows.push_back(readRowFile((entry.path() / kRowFile).string()));
  }
  std::sort(rows.begin(), rows.end(), [](const SweepRow& a, const SweepRow& b) {
    const bool sa = a.kind == "stiff", sb = b.kind == "stiff";
    if (sa != sb)
      return sb;
    if (a.r.thetaDeg != b.r.thetaDeg)
      return a.r.thetaDeg > b.r.thetaDeg;
    return stateOrder(a.r.state) < stateOrder(b.r.state);
  });
  return rows;
}

void writeSweepTable(const std::string& runDir, const std::vector<SweepRow>& rows) {
  writeFileAtomically((fs::path(runDir) / "sweep.csv").string(), [&](std::ostream& o) {
    o << "# one row per tilt angle: state, time waited or relaxed (tau), block-averaged KE per "
         "sphere (m g d) and bulk phi, and the bulk contact statistics (z_c with bed contacts and "
         "rattlers, n_c at zeta >= 1 - 1e-6, s_c = (3 - n_c) z_c / 2); kn (m g/d) marks the "
         "stiff point (paper Fig. 4 *), the last row when there is one; ke_drift (relative) and "
         "phi_drift are the changes across the averaging window by the line fitted through its "
         "configurations; errors are correlation-aware standard errors: of KE and phi the "
         "larger of sqrt(s^2 g / N) over the window's N configurations and that of a mean of "
         "the window's length over the whole steady stretch in blocks of steady_block, g the "
         "statistical inefficiency (integrated autocorrelation, pymbar's estimator), of z_c, "
         "n_c and s_c by blocking "
         "(Flyvbjerg & Petersen 1989, block length by the rule of Lee et al. 2011)\n";
    o << "theta,state,t_wait,ke,ke_err,phi,phi_err,configurations,z_c,z_c_err,n_c,n_c_err,s_c,"
         "s_c_err,kn,ke_drift,phi_drift\n";
    for (const SweepRow& row : rows) {
      const AngleResult& r = row.r;
      o << fmt::format(
          "{},{},{:.6g},{:.8g},{:.3g},{:.6f},{:.2g},{},{:.5f},{:.2g},{:.5f},{:.2g},{:.5f},"
          "{:.2g},{},{:.3g},{:.2g}\n",
          r.thetaDeg, toString(r.state), r.tSteady, r.ke, r.keErr, r.phi, r.phiErr,
          r.configurations, row.zc.value, row.zc.error, row.nc.value, row.nc.error, row.sc.value,
          row.sc.error, row.kn, r.keDrift, r.phiDrift);
    }
  });
}

} // namespace chute
