// Reading a run folder's snapshots into the analysis and writing its outputs.
#include "app/AnalyzeCommand.hpp"

#include <cmath>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include <fmt/format.h>

#include "analysis/Analysis.hpp"
#include "analysis/AnalysisReport.hpp"
#include "app/InRunAnalysis.hpp"
#include "app/Plotting.hpp"
#include "config/RunConfig.hpp"
#include "config/Settings.hpp"
#include "io/SnapshotReader.hpp"

namespace fs = std::filesystem;

namespace chute {

int analyzeCommand(const AnalyzeOptions& o) {
  std::error_code ec;
  if (!fs::is_directory(o.runDir, ec))
    throw std::runtime_error(fmt::format("{}: no such run folder", o.runDir));
  const fs::path dir(o.runDir);
  const fs::path config = dir / "config.toml", contacts = dir / "dump.contacts",
                 particles = dir / "dump.lammpstrj";
  for (const auto& f : {config, particles})
    if (!fs::exists(f, ec))
      throw std::runtime_error(fmt::format("{}: missing (not a chute run folder?)", f.string()));
  if (!fs::exists(contacts, ec))
    throw std::runtime_error(
        fmt::format("{}: missing; the run sampled no contacts (run with analyze_every > 0)",
                    contacts.string()));

  Settings settings;
  settings.loadToml(config.string());
  const RunConfig cfg = RunConfig::from(settings);
  SnapshotMeta meta;
  meta.dt = cfg.sim.dt;
  meta.thetaDeg = cfg.sim.thetaDeg;
  meta.mu = cfg.sim.contact.mu;
  meta.gravity = cfg.sim.gravity;

  AnalysisParams p = analysisParamsFor(cfg);
  auto over = [](double& target, double v) {
    if (!std::isnan(v))
      target = v;
  };
  auto check = [](const char* option, double v, bool ok, const char* expected) {
    if (!std::isnan(v) && !ok)
      throw std::invalid_argument(fmt::format("{} {}: expected {}", option, v, expected));
  };
  check("--bulk-bottom", o.bulkBottom, o.bulkBottom >= 0, "a distance >= 0");
  check("--bulk-top", o.bulkTop, o.bulkTop >= 0, "a distance >= 0");
  check("--force-slab", o.forceSlab, o.forceSlab > 0, "a thickness > 0");
  check("--profile-bin", o.profileBin, o.profileBin > 0, "a bin width > 0");
  check("--plastic-tolerance", o.plasticTolerance,
        o.plasticTolerance >= 0 && o.plasticTolerance < 1, "a value in [0, 1)");
  check("--gr-bin", o.grBin, o.grBin > 0, "a bin width > 0");
  check("--gr-max", o.grMax, o.grMax > 0, "a range > 0");
  if (o.blocks < 0)
    throw std::invalid_argument(fmt::format(
        "--blocks {}: expected a number of blocks > 0 (without it: errors by blocking)", o.blocks));
  if (!(o.to >= o.from))
    throw std::invalid_argument(
        fmt::format("--from {} --to {}: expected from <= to", o.from, o.to));
  over(p.bulk.bottomMargin, o.bulkBottom);
  over(p.bulk.topMargin, o.bulkTop);
  over(p.forceSlab, o.forceSlab);
  over(p.profileBin, o.profileBin);
  over(p.plasticTolerance, o.plasticTolerance);
  over(p.grBin, o.grBin);
  over(p.grMax, o.grMax);
  if (o.blocks > 0)
    p.blocks = static_cast<std::size_t>(o.blocks);

  // Everything is read and checked before the first output file is written.
  SnapshotReader reader(particles.string(), contacts.string(), meta);
  Analysis analysis(p);
  Snapshot s;
  std::size_t seen = 0;
  while (reader.next(s)) {
    ++seen;
    if (s.time + 0.5 * meta.dt < o.from || s.time - 0.5 * meta.dt > o.to)
      continue;
    analysis.add(s);
  }
  if (analysis.frames() == 0)
    throw std::runtime_error(
        fmt::format("{}: no contact frames in t = [{}, {}] tau ({} frames in the file)",
                    contacts.string(), o.from, o.to, seen));

  const AnalysisResults r = analysis.results();
  const nlohmann::json source = {
      {"mode", "chute analyze (dumps: positions 9 digits, velocities 7, forces 10)"},
      {"contact_dump", "dump.contacts"},
      {"particle_dump", "dump.lammpstrj"},
      {"from_tau", o.from},
      {"to_tau", std::isfinite(o.to) ? nlohmann::json(o.to) : nlohmann::json(nullptr)},
  };
  const auto files = writeAnalysisReport(dir.string(), r, source);
  if (!o.quiet) {
    std::cout << analysisSummaryText(r);
    std::cout << fmt::format("wrote {} files ({} and CSVs) in {}\n", files.size(), kAnalysisJson,
                             o.runDir);
  }
  if (o.plots) {
    if (drawPlots("plot-analysis", dir) && !o.quiet)
      std::cout << fmt::format("plots: {}/analysis_*.png\n", o.runDir);
  }
  return 0;
}

} // namespace chute
