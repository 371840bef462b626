// The chute command line: run, analyze, help; the default run when called without arguments.
#include <ctime>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "app/RunCommand.hpp"
#include "config/Settings.hpp"

namespace {
std::string defaultRunFolder() {
  const std::time_t now = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof buf, "run-%Y%m%d-%H%M%S", std::localtime(&now));
  return buf;
}
} // namespace

int main(int argc, char** argv) {
  CLI::App app{"chute: DEM of dense granular flow down a rough incline "
               "(Silbert et al., Granular 'glass' transition).\n"
               "Units: d (diameter), m (mass), g (gravity), tau = sqrt(d/g).\n"
               "Without a command, runs the default job: bed, pile, flow at theta = 24 deg."};
  app.footer("\nSettings (config file keys and --set KEY=VALUE):\n" + chute::Settings::helpTable());
  app.require_subcommand(0, 1);

  std::string config, out;
  std::vector<std::string> sets;
  bool quiet = false, noPlots = false;
  auto* run = app.add_subcommand("run", "run a simulation from a config file and overrides");
  run->add_option("config", config, "TOML config file with settings (see the list below)")
      ->check(CLI::ExistingFile);
  run->add_option("--set", sets, "override a setting: KEY=VALUE (repeatable)");
  run->add_option("--out", out, "run folder (must not exist or be empty)");
  run->add_flag("--quiet", quiet, "no progress bar");
  run->add_flag("--no-plots", noPlots, "do not draw PNGs");

  std::string runDir;
  auto* analyze = app.add_subcommand("analyze", "analyse a finished run folder");
  analyze->add_option("run_dir", runDir, "run folder written by chute run")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  try {
    if (*analyze) {
      std::cerr << "chute analyze: not available yet in this version\n";
      return 2;
    }
    chute::Settings settings;
    if (!config.empty())
      settings.loadToml(config);
    for (const auto& kv : sets)
      settings.setAssignment(kv);
    chute::RunOptions opt;
    opt.outDir = out.empty() ? defaultRunFolder() : out;
    opt.quiet = quiet;
    opt.plots = !noPlots;
    return chute::runCommand(settings, opt);
  } catch (const std::exception& e) {
    std::cerr << "chute: error: " << e.what() << "\n";
    return 1;
  }
}
