// Settings -> typed run configuration.
#include "config/RunConfig.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include <fmt/format.h>

#include "model/Units.hpp"
#include "neighbours/CellList.hpp"

namespace chute {

RunConfig RunConfig::from(Settings& s) {
  RunConfig c;
  if (!s.isSet("kt"))
    s.set("kt", fmt::format("{}", 2.0 / 7.0 * s.real("kn")));
  c.sim.contact.model = s.text("law") == "hooke" ? ContactModel::Hooke : ContactModel::Hertz;
  c.sim.contact.kn = s.real("kn");
  c.sim.contact.kt = s.real("kt");
  c.sim.contact.gammaN = s.real("gamma_n");
  c.sim.contact.gammaT = s.real("gamma_t");
  c.sim.contact.mu = s.real("mu");
  c.sim.contact.bedInvMass = s.text("bed_damping_mass") == "half" ? 1.0 / kMass : 0.0;
  c.sim.box.lx = s.real("lx");
  c.sim.box.ly = s.real("ly");
  c.sim.dt = s.real("dt");
  c.sim.thetaDeg = s.real("theta");
  c.sim.skin = s.real("skin");
  c.sim.reorderEvery = static_cast<int>(s.integer("reorder_every"));
  c.sim.cellOrder = s.text("cell_order") == "rows" ? CellOrder::Rows : CellOrder::Morton;
  c.sim.kernel = *kernelNamed(s.text("kernel"));
  c.sim.globalDamping = s.real("damping");
  c.bed.thickness = s.real("bed_thickness");
  c.bed.packingFraction = s.real("bed_phi");
  c.pile.count = s.integer("n");
  c.bulk.bottomMargin = s.real("bulk_bottom");
  c.bulk.topMargin = s.real("bulk_top");
  c.time = s.real("time");
  c.thermoEvery = s.real("thermo_every");
  c.dumpEvery = s.real("dump_every");
  c.seed = static_cast<std::uint64_t>(s.integer("seed"));
  c.init = s.text("init");
  c.analyzeEvery = s.real("analyze_every");
  c.analyzeFrom = s.real("analyze_from");
  c.checkpointEvery = s.real("checkpoint_every");

  TiltProtocolParams& pr = c.protocol;
  pr.flowAngles.clear();
  {
    const std::string list = s.text("sweep_angles");
    std::size_t at = 0;
    while (at <= list.size()) {
      const std::size_t comma = std::min(list.find(',', at), list.size());
      const std::string item = list.substr(at, comma - at);
      char* end = nullptr;
      const double v = std::strtod(item.c_str(), &end);
      if (item.empty() || end == item.c_str() || *end != '\0' || !(v >= 0 && v < 90) ||
          (!pr.flowAngles.empty() && v >= pr.flowAngles.back()))
        throw std::invalid_argument(fmt::format(
            "setting 'sweep_angles' = '{}': expected descending angles in [0, 90) degrees, "
            "separated by commas",
            list));
      pr.flowAngles.push_back(v);
      at = comma + 1;
    }
  }
  pr.belowStep = s.real("sweep_below_step");
  pr.minAngle = s.real("sweep_min_angle");
  pr.block = s.real("steady_block");
  pr.stationarity.blocks = static_cast<std::size_t>(s.integer("steady_blocks"));
  pr.stationarity.maxBlocks = static_cast<std::size_t>(s.integer("steady_max_blocks"));
  pr.stationarity.keDrift = s.real("steady_ke_drift");
  pr.stationarity.phiDrift = s.real("steady_phi_drift");
  pr.stationarity.sigmas = s.real("steady_sigmas");
  pr.steadyTest =
      s.text("steady_test") == "correlated" ? SteadyTest::Correlated : SteadyTest::Trend;
  pr.steadyMinBlocks = static_cast<std::size_t>(s.integer("steady_min_blocks"));
  pr.maxWait = s.real("steady_max_wait");
  pr.average = s.real("average_time");
  pr.sampleEvery = s.real("sample_every");
  pr.stopKE = s.real("stop_ke");
  pr.restKE = s.real("rest_ke");
  pr.stopDamping = s.real("stop_damping");
  pr.maxRelax = s.real("max_relax");
  pr.staticConfigs = static_cast<int>(s.integer("static_configs"));
  pr.staticSpacing = s.real("static_spacing");

  c.stiffPoint = s.text("stiff_point") == "true";
  c.stiffKn = s.real("stiff_kn");
  c.stiffKt = s.text("stiff_kt").empty() ? 2.0 / 7.0 * c.stiffKn : s.real("stiff_kt");

  for (auto [key, len] : {std::pair{"lx", c.sim.box.lx}, std::pair{"ly", c.sim.box.ly}})
    if (!fitsCellList(len, c.sim.skin))
      throw std::invalid_argument(fmt::format(
          "setting '{}' = {}: expected at least 3 neighbour cells, {} d (3 x (1 + skin))", key, len,
          minBoxSide(c.sim.skin)));
  // A Hertz contact lasts about 3 (m_eff/k_n)^(2/5) v^(-1/5); ask for 20 steps in it at v = 10.
  const auto maxDt = [](double kn) {
    return 3.0 * std::pow(0.5 / kn, 0.4) * std::pow(10.0, -0.2) / 20.0;
  };
  if (c.sim.dt > maxDt(c.sim.contact.kn))
    throw std::invalid_argument(fmt::format(
        "setting 'dt' = {}: too large for kn = {}, expected at most {:.3g} (20 steps a contact)",
        c.sim.dt, c.sim.contact.kn, maxDt(c.sim.contact.kn)));
  if (c.stiffPoint) {
    const double dt = stiffTimeStep(c.sim.dt, c.sim.contact.kn, c.stiffKn);
    if (dt > maxDt(c.stiffKn))
      throw std::invalid_argument(fmt::format(
          "setting 'stiff_kn' = {}: the stiff point's step dt sqrt(kn/stiff_kn) = {:.3g} is too "
          "large for it, expected at most {:.3g} (20 steps a contact)",
          c.stiffKn, dt, maxDt(c.stiffKn)));
  }
  return c;
}

bool fitsCellList(double side, double skin) {
  // The cell list counts its cells in an int: a side of more cells than that is not cut.
  if (!(side / (kDiameter + skin) < 1.0e9))
    return false;
  return CellList::cellsAcross(side, kDiameter + skin) >= CellList::kMinCellsAcross;
}

double minBoxSide(double skin) {
  // 3 (1 + skin) rounded may fall a hair either side of the cell list's own division: step to
  // the exact edge.
  double side = CellList::kMinCellsAcross * (kDiameter + skin);
  while (!fitsCellList(side, skin))
    side = std::nextafter(side, 2.0 * side);
  while (fitsCellList(std::nextafter(side, 0.0), skin))
    side = std::nextafter(side, 0.0);
  return side;
}

double stiffTimeStep(double dt, double kn, double stiffKn) {
  return dt * std::sqrt(kn / stiffKn);
}

SavedSettings settingsFromToml(const std::string& toml, const std::string& file) {
  SavedSettings s;
  s.settings.loadTomlText(toml, file);
  s.cfg = RunConfig::from(s.settings);
  return s;
}

Settings stiffSettings(const Settings& sweep) {
  Settings s = sweep;
  const double kn = sweep.real("kn"), stiff = sweep.real("stiff_kn");
  const double kt = sweep.text("stiff_kt").empty() ? 2.0 / 7.0 * stiff : sweep.real("stiff_kt");
  s.set("kn", fmt::format("{}", stiff));
  s.set("kt", fmt::format("{}", kt));
  s.set("dt", fmt::format("{}", stiffTimeStep(sweep.real("dt"), kn, stiff)));
  return s;
}

} // namespace chute
