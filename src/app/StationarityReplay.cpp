// Forming the protocol's block means from a thermo table and judging them block by block.
#include "app/StationarityReplay.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>

#include "config/RunConfig.hpp"
#include "config/Settings.hpp"
#include "protocol/StationarityTest.hpp"

namespace fs = std::filesystem;

namespace chute {

namespace {
struct Row {
  double t, theta, ke, phi;
};

std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  for (std::string f; std::getline(s, f, ',');)
    out.push_back(f);
  return out;
}

std::vector<Row> readRows(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw std::runtime_error(fmt::format("{}: cannot open", path));
  std::string line;
  if (!std::getline(in, line))
    throw std::runtime_error(fmt::format("{}: empty, expected a header line", path));
  const std::vector<std::string> head = fields(line);
  const auto column = [&](const std::string& name) {
    for (std::size_t k = 0; k < head.size(); ++k)
      if (head[k] == name)
        return k;
    throw std::runtime_error(fmt::format("{}:1: no column '{}' in the header", path, name));
  };
  const std::size_t ct = column("t"), cth = column("theta"), cke = column("ke_trans"),
                    cphi = column("phi_bulk");
  std::vector<Row> rows;
  for (long n = 2; std::getline(in, line); ++n) {
    const std::vector<std::string> f = fields(line);
    if (f.size() != head.size())
      throw std::runtime_error(
          fmt::format("{}:{}: {} fields, expected {}", path, n, f.size(), head.size()));
    Row r{};
    double* into[] = {&r.t, &r.theta, &r.ke, &r.phi};
    const std::size_t from[] = {ct, cth, cke, cphi};
    for (int c = 0; c < 4; ++c) {
      std::size_t used = 0;
      try {
        *into[c] = std::stod(f[from[c]], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != f[from[c]].size() || !std::isfinite(*into[c]))
        throw std::runtime_error(fmt::format("{}:{}: '{}' in column {}, expected a finite number",
                                             path, n, f[from[c]], head[from[c]]));
    }
    if (!rows.empty() && !(r.t > rows.back().t))
      throw std::runtime_error(
          fmt::format("{}:{}: t = {} does not follow t = {}", path, n, r.t, rows.back().t));
    rows.push_back(r);
  }
  return rows;
}

} // namespace

std::vector<ReplayedAngle> replayStationarity(const std::string& thermoPath,
                                              const TiltProtocolParams& p) {
  const std::vector<Row> rows = readRows(thermoPath);
  const auto perBlock = static_cast<std::size_t>(std::llround(p.block / p.sampleEvery));
  const auto maxBlocks = static_cast<std::size_t>(std::llround(p.maxWait / p.block));
  std::vector<ReplayedAngle> angles;
  std::size_t k = 0;
  while (k < rows.size()) {
    // One stretch at one tilt; it begins where the tilt was set, at the row before it.
    const double theta = rows[k].theta;
    const double t0 = k > 0 ? rows[k - 1].t : rows[k].t;
    std::size_t end = k;
    while (end < rows.size() && rows[end].theta == theta)
      ++end;
    if (theta > 0) {
      ReplayedAngle a;
      a.thetaDeg = theta;
      double ke = 0, phi = 0;
      std::size_t samples = 0;
      for (std::size_t r = k; r < end && a.keMeans.size() < maxBlocks; ++r) {
        const double u = (rows[r].t - t0) / p.sampleEvery; // a sample time: a whole number
        if (std::abs(u - std::round(u)) > 1e-6 || u < 0.5)
          continue;
        ke += rows[r].ke;
        phi += rows[r].phi;
        if (++samples == perBlock) {
          a.keMeans.push_back(ke / static_cast<double>(perBlock));
          a.phiMeans.push_back(phi / static_cast<double>(perBlock));
          ke = phi = 0;
          samples = 0;
        }
      }
      StationarityTest trendTest(p.stationarityTest());
      const SteadyFlowParams sp = p.steadyFlowTest();
      for (std::size_t n = 1; n <= a.keMeans.size(); ++n) {
        trendTest.add(a.keMeans[n - 1], a.phiMeans[n - 1]);
        if (!a.trendPass && trendTest.verdict().steady)
          a.trendPass = n;
        if (!a.steadyPass) {
          const SteadyFlowVerdict v =
              judgeSteadyFlow(std::span(a.keMeans).first(n), std::span(a.phiMeans).first(n), sp);
          if (v.steady) {
            a.steadyPass = n;
            a.why = v.why;
          } else if (n == a.keMeans.size()) {
            a.why = v.why;
          }
        }
      }
      angles.push_back(std::move(a));
    }
    k = end;
  }
  return angles;
}

int stationarityCommand(const std::string& runDir, std::ostream& out) {
  const fs::path dir(runDir);
  const fs::path config = dir / "config.toml", thermo = dir / "thermo.csv";
  if (!fs::exists(config))
    throw std::runtime_error(fmt::format("{}: no config.toml, expected a run folder", runDir));
  Settings settings;
  settings.loadToml(config.string());
  const TiltProtocolParams p = RunConfig::from(settings).protocol;
  const double ratio = p.block / p.sampleEvery;
  if (std::abs(ratio - std::round(ratio)) > 1e-9)
    throw std::runtime_error(fmt::format("{}: steady_block {} is not a whole number of "
                                         "sample_every {}",
                                         config.string(), p.block, p.sampleEvery));
  const auto angles = replayStationarity(thermo.string(), p);
  const auto when = [&](std::size_t blocks) {
    return blocks ? fmt::format("{:g} tau", static_cast<double>(blocks) * p.block)
                  : std::string("never");
  };
  for (const ReplayedAngle& a : angles)
    out << fmt::format("{:g} deg: {} blocks of {:g} tau; the trend test passes: {}; the "
                       "correlated test passes: {}; {}\n",
                       a.thetaDeg, a.keMeans.size(), p.block, when(a.trendPass), when(a.steadyPass),
                       a.why);
  return 0;
}

} // namespace chute
