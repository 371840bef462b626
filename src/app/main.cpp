// The chute command line: run, sweep, branch, resume, analyze, help; the default run without
// arguments.
#include <cstdlib>
#include <ctime>
#include <exception>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "app/AnalyzeCommand.hpp"
#include "app/BranchSweep.hpp"
#include "app/RunCommands.hpp"
#include "app/StationarityReplay.hpp"
#include "app/StopRequest.hpp"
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
  chute::installStopHandlers();
  CLI::App app{"chute: DEM of dense granular flow down a rough incline "
               "(Silbert et al., Granular 'glass' transition).\n"
               "Units: d (diameter), m (mass), g (gravity), tau = sqrt(d/g).\n"
               "Without a command, runs the default job: bed, pile, flow at theta = 24 deg."};
  app.footer("\nSettings (config file keys and --set KEY=VALUE):\n" + chute::Settings::helpTable());
  app.require_subcommand(0, 1);
  app.set_version_flag("--version", std::string("chute ") + CHUTE_VERSION);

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

  std::string sweepConfig;
  bool quick = false;
  auto* sweep = app.add_subcommand(
      "sweep", "the paper's experiment: tilt down from 26 deg, steady flow and averages at each "
               "angle, arrest, static piles at the stopped angle and at 0 deg");
  sweep->add_option("config", sweepConfig, "TOML config file with settings")
      ->check(CLI::ExistingFile);
  sweep->add_option("--set", sets, "override a setting: KEY=VALUE (repeatable)");
  sweep->add_option("--out", out, "run folder (must not exist or be empty)");
  sweep->add_flag("--quick", quick,
                  "the test scale: N = 2000 on 10 x 10 d, angles 24, 22, then 10; short windows "
                  "(--set still overrides)");
  bool branches = false, prepareOnly = false;
  std::string jobsText, collectDir;
  sweep->add_flag("--branches", branches,
                  "reach every flowing angle after the first independently from the first one's "
                  "steady state, one process an angle (chute branch); then the stop search and "
                  "the static piles from the last angle's end state");
  sweep->add_option("--jobs", jobsText,
                    "with --branches: branch processes at a time (default 1; "
                    "each gets OMP_NUM_THREADS = max(1, threads / J))");
  sweep->add_flag("--prepare", prepareOnly,
                  "with --branches: only the first angle and RUN/branch_source.chk (for a "
                  "cluster job array of chute branch, then chute sweep --collect)");
  sweep->add_option("--collect", collectDir,
                    "gather the finished branches of RUN_DIR into sweep.csv and the figures; once "
                    "all are done, run the stop search and the static piles");
  sweep->add_flag("--quiet", quiet, "no progress line");
  sweep->add_flag("--no-plots", noPlots, "do not draw PNGs");

  std::string branchDir, branchAngle;
  bool branchStiff = false;
  auto* branch = app.add_subcommand(
      "branch",
      "one flowing branch of a branch sweep: from RUN_DIR/branch_source.chk, tilt to "
      "the angle, wait until steady, average, analyse into RUN_DIR/angle_<theta>_<state>/ "
      "(refuses an existing angle folder; continue an interrupted one with chute resume "
      "RUN_DIR/angle_<theta>_running)");
  branch->add_option("run_dir", branchDir, "run folder of chute sweep --branches")->required();
  branch->add_option("--angle", branchAngle,
                     "the branch's tilt, one of sweep_angles after the "
                     "first (degrees)");
  branch->add_flag("--stiff", branchStiff,
                   "the stiff point instead: from the end of the lowest branch that flowed "
                   "steadily (RUN_DIR/stiff_source.chk) with stiff_kn, into "
                   "angle_<theta>_stiff/");
  branch->add_flag("--quiet", quiet, "no progress line");
  branch->add_flag("--no-plots", noPlots, "do not draw PNGs");

  std::string resumeDir;
  auto* resume = app.add_subcommand("resume", "continue a killed run or sweep from its checkpoint");
  resume->add_option("run_dir", resumeDir, "run folder with checkpoint.chk")->required();
  resume->add_flag("--quiet", quiet, "no progress line");
  resume->add_flag("--no-plots", noPlots, "do not draw PNGs");

  std::string replayDir;
  auto* stationarity = app.add_subcommand(
      "stationarity", "replay the stationarity tests over a run folder's thermo.csv: for each "
                      "angle, when the trend test and the correlated one pass");
  stationarity->add_option("run_dir", replayDir, "run folder with config.toml and thermo.csv")
      ->required();

  chute::AnalyzeOptions an;
  auto* analyze = app.add_subcommand(
      "analyze", "analyse the snapshots of a run folder (dump.contacts + dump.lammpstrj) into "
                 "CSVs and analysis.json");
  analyze->add_option("run_dir", an.runDir, "run folder written by chute run")->required();
  analyze->add_option("--from", an.from, "leave out configurations before this time (tau)");
  analyze->add_option("--to", an.to, "leave out configurations after this time (tau)");
  analyze->add_option("--bulk-bottom", an.bulkBottom,
                      "bulk starts this far above the bed top (d; default: the run's bulk_bottom)");
  analyze->add_option("--bulk-top", an.bulkTop,
                      "bulk ends this far below the free surface (d; default: the run's bulk_top)");
  analyze->add_option("--force-slab", an.forceSlab,
                      "slab thickness for <F_n>(z) in P(f) (d, default 1)");
  analyze->add_option("--profile-bin", an.profileBin,
                      "height bin of the profiles (d, default 0.5)");
  analyze->add_option("--plastic-tolerance", an.plasticTolerance,
                      "a contact is plastic when zeta >= 1 - this (default 1e-6)");
  analyze->add_option("--gr-bin", an.grBin, "g(r) bin width (d, default 0.01)");
  analyze->add_option("--gr-max", an.grMax, "g(r) range (d, default 4, at most half the box)");
  analyze->add_option(
      "--blocks", an.blocks,
      "errors from N time blocks taken as independent (default: by blocking, correlation-aware)");
  analyze->add_flag("--quiet", an.quiet, "no summary on stdout");
  analyze->add_flag("--no-plots", noPlots, "do not draw PNGs");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version print their text and succeed; a bad command line is one line, like
    // every other error.
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success))
      return app.exit(e);
    fmt::print(stderr, "chute: error: {} (chute --help lists the commands and options)\n",
               e.what());
    return 2;
  }

  try {
    if (*stationarity)
      return chute::stationarityCommand(replayDir, std::cout);
    if (*analyze) {
      an.plots = !noPlots;
      return chute::analyzeCommand(an);
    }
    chute::RunOptions opt;
    opt.outDir = out.empty() ? defaultRunFolder() : out;
    opt.quiet = quiet;
    opt.plots = !noPlots;
    if (*resume)
      return chute::resumeCommand(resumeDir, opt);
    if (*branch)
      return chute::branchCommand(branchDir, branchAngle, branchStiff, opt);
    chute::BranchSweepOptions branchOpt;
    if (*sweep) {
      if (!collectDir.empty()) {
        if (branches || prepareOnly || !jobsText.empty() || quick || !sets.empty() ||
            !sweepConfig.empty() || !out.empty())
          throw std::invalid_argument("--collect RUN_DIR takes no other sweep options: the run's "
                                      "settings are in RUN_DIR/branch_source.chk");
        return chute::collectCommand(collectDir, opt);
      }
      if ((prepareOnly || !jobsText.empty()) && !branches)
        throw std::invalid_argument(
            fmt::format("{} goes with --branches", prepareOnly ? "--prepare" : "--jobs"));
      if (!jobsText.empty()) {
        char* end = nullptr;
        const long j = std::strtol(jobsText.c_str(), &end, 10);
        if (end == jobsText.c_str() || *end != '\0' || j < 1 || j > 4096)
          throw std::invalid_argument(fmt::format(
              "--jobs '{}': expected a whole number of processes, at least 1", jobsText));
        branchOpt.jobs = static_cast<int>(j);
      }
      branchOpt.prepareOnly = prepareOnly;
    }
    chute::Settings settings;
    if (*sweep && quick)
      for (const char* kv :
           {"n=2000", "lx=10", "ly=10", "sweep_angles=24,22", "sweep_below_step=12",
            "sweep_min_angle=10", "steady_block=1", "steady_test=trend", "steady_blocks=4",
            "steady_ke_drift=0.15", "steady_max_wait=15", "average_time=2", "max_relax=30",
            "rest_ke=1e-6", "static_configs=2", "static_spacing=0.5", "checkpoint_every=2",
            "dump_every=0"})
        settings.setAssignment(kv);
    const std::string& file = *sweep ? sweepConfig : config;
    if (!file.empty())
      settings.loadToml(file);
    for (const auto& kv : sets)
      settings.setAssignment(kv);
    if (*sweep && branches)
      return chute::branchSweepCommand(settings, opt, branchOpt);
    return *sweep ? chute::sweepCommand(settings, opt) : chute::runCommand(settings, opt);
  } catch (const chute::StopRequested& e) {
    std::cerr << "chute: stopped by " << e.what() << "\n";
    return chute::kExitStopped;
  } catch (const std::exception& e) {
    std::cerr << "chute: error: " << e.what() << "\n";
    return 1;
  }
}
