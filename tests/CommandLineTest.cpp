// The chute program as a user meets it: a short run's outputs, and one-line errors with a
// non-zero exit for bad settings, files and folders, with nothing already written lost.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <vector>

#include <nlohmann/json.hpp>

#include "ScratchFiles.hpp"
#include "TestSystems.hpp"
#include "config/Settings.hpp"
#include "io/Checkpoint.hpp"
#include "io/LammpsData.hpp"

namespace fs = std::filesystem;

namespace {
fs::path scratch(const std::string& name) {
  return chute::test::freshPath("chute_cli_", name);
}

using Result = chute::test::ChuteResult;
using chute::test::runChute;
using chute::test::slurp;
using chute::test::succeeded;

const char* kSmall = "--quiet --no-plots --set n=60 --set lx=4 --set ly=4 --set time=0.05";

using chute::test::expectOneLineError;
} // namespace

TEST(CommandLine, ShortRunWritesTheRunFolderAndRepeatsFromItsConfig) {
  const fs::path out = scratch("run");
  Result r = runChute(std::string("run ") + kSmall + " --out " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const char* f :
       {"config.toml", "thermo.csv", "dump.lammpstrj", "final.data", "in.lammps", "summary.json"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  std::ifstream thermo(out / "thermo.csv");
  std::string header;
  std::getline(thermo, header);
  EXPECT_EQ(header.rfind("step,t,theta,ke_trans,ke_rot,phi_bulk,vx_mean", 0), 0u);
  int rows = 0;
  for (std::string line; std::getline(thermo, line);)
    ++rows;
  EXPECT_EQ(rows, 2) << "t = 0 and t = 0.05 (thermo every 0.1 tau, plus the last step)";
  EXPECT_NE(r.out.find("bulk packing fraction"), std::string::npos);

  // The effective configuration reproduces the run exactly: same final state.
  const fs::path again = scratch("again");
  r = runChute("run " + (out / "config.toml").string() + " --quiet --no-plots --out " +
               again.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto a = chute::readLammpsData((out / "final.data").string());
  const auto b = chute::readLammpsData((again / "final.data").string());
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (std::size_t k = 0; k < a.particles.size(); ++k) {
    EXPECT_EQ(a.particles.x[k], b.particles.x[k]);
    EXPECT_EQ(a.particles.vz[k], b.particles.vz[k]);
  }

  // And a run can start from the written data file.
  const fs::path cont = scratch("continue");
  r = runChute(std::string("run --quiet --no-plots --set time=0.01 --set init=") +
               (out / "final.data").string() + " --out " + cont.string());
  EXPECT_EQ(r.exitCode, 0) << r.err;
}

// init may be a chute checkpoint: the run goes on from its exact state, contact history included,
// under its own settings (here another tilt and no global damping), in the checkpoint run's box,
// its clock and rebuild count from 0. The oracle is the checkpointed simulation itself,
// refreshed (a list rebuild, which carries the history) at the new tilt and damping and stepped
// on in this process; a start without the history parts from it within a few hundred steps.
TEST(CommandLine, ARunStartsFromTheExactStateOfACheckpointUnderItsOwnSettings) {
  const fs::path dir = scratch("from_checkpoint");
  fs::create_directories(dir);
  chute::Settings s;
  s.set("n", "250");
  s.set("lx", "5");
  s.set("ly", "5");
  s.set("seed", "3");
  s.set("damping", "0.5");
  chute::RunConfig cfg = chute::RunConfig::from(s);
  chute::Simulation sim = chute::startSimulation(cfg.sim, chute::makeInitialState(cfg));
  sim.run(60000); // 6 tau at 24 deg: the pile has landed, in contact everywhere
  std::size_t sheared = 0;
  for (std::size_t k = 0; k < sim.history().sx.size(); ++k)
    sheared += sim.history().touching[k] != 0 && sim.history().sx[k] != 0.0 ? 1 : 0;
  ASSERT_GT(sheared, 200u) << "the checkpoint must carry contact history";
  chute::Checkpoint c;
  c.configToml = s.toToml();
  c.state = sim.exportState();
  writeCheckpoint((dir / "source.chk").string(), c);

  const fs::path out = dir / "run";
  Result r = runChute("run --quiet --no-plots --set theta=20 --set lx=9 --set time=0.2 "
                      "--set dump_every=0 --set init=" +
                      (dir / "source.chk").string() + " --out " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  sim.setTheta(20.0);
  sim.setGlobalDamping(0.0);
  sim.refresh();
  sim.run(2000);
  const auto fin = chute::readLammpsData((out / "final.data").string());
  const chute::ParticleStore& want = sim.particles();
  ASSERT_EQ(fin.particles.size(), want.size());
  std::map<std::int32_t, std::size_t> slotOf;
  for (std::size_t k = 0; k < want.size(); ++k)
    slotOf[want.id[k]] = k;
  std::size_t same = 0;
  for (std::size_t k = 0; k < fin.particles.size(); ++k) {
    const std::size_t w = slotOf.at(fin.particles.id[k]);
    const chute::ParticleStore& got = fin.particles;
    same += got.x[k] == want.x[w] && got.y[k] == want.y[w] && got.z[k] == want.z[w] &&
                    got.vx[k] == want.vx[w] && got.vy[k] == want.vy[w] && got.vz[k] == want.vz[w] &&
                    got.wx[k] == want.wx[w] && got.wy[k] == want.wy[w] && got.wz[k] == want.wz[w]
                ? 1
                : 0;
  }
  EXPECT_EQ(same, want.size()) << "spheres in the exact continued state";
  EXPECT_EQ(fin.box.lx, 5.0) << "the checkpoint's box, not --set lx";
  const std::string config = slurp(out / "config.toml");
  EXPECT_NE(config.find("lx = 5 "), std::string::npos) << config;
  EXPECT_NE(config.find("n = 250 "), std::string::npos) << "the checkpoint's spheres: " << config;
  std::istringstream thermo(slurp(out / "thermo.csv"));
  std::string header, first;
  std::getline(thermo, header);
  std::getline(thermo, first);
  EXPECT_EQ(first.rfind("0,0.000000,20.0000,", 0), 0u) << first;
  std::vector<std::string> cells;
  std::istringstream row(first);
  for (std::string cell; std::getline(row, cell, ',');)
    cells.push_back(cell);
  ASSERT_EQ(cells.size(), 11u) << first;
  EXPECT_EQ(cells[9], "1") << "rebuilds counted from the run's start: " << first;

  // A damaged checkpoint as init: a one-line error naming it, and no run folder.
  const std::string whole = slurp(dir / "source.chk");
  std::ofstream(dir / "cut.chk", std::ios::binary) << whole.substr(0, whole.size() / 2);
  const fs::path out2 = dir / "run2";
  expectOneLineError(
      runChute("run --set init=" + (dir / "cut.chk").string() + " --out " + out2.string()),
      "cut.chk");
  EXPECT_FALSE(fs::exists(out2));
}

TEST(CommandLine, BadSettingsGiveOneLineErrorsNamingTheSetting) {
  const fs::path out = scratch("bad");
  expectOneLineError(runChute("run --set foo=1 --out " + out.string()), "'foo'");
  expectOneLineError(runChute("run --set n=0 --out " + out.string()), "'n'");
  expectOneLineError(runChute("run --set n=2.5 --out " + out.string()), "'n'");
  expectOneLineError(runChute("run --set dt=0 --out " + out.string()), "'dt'");
  expectOneLineError(runChute("run --set dt=0.01 --out " + out.string()), "'dt'");
  expectOneLineError(runChute("run --set mu=-0.1 --out " + out.string()), "'mu'");
  expectOneLineError(runChute("run --set lx=2 --out " + out.string()), "'lx'");
  expectOneLineError(runChute("run --set ly=abc --out " + out.string()), "'ly'");
  expectOneLineError(runChute("run --set law=linear --out " + out.string()), "'law'");
  expectOneLineError(runChute("sweep --set steady_max_blocks=-1 --out " + out.string()),
                     "'steady_max_blocks'");
  expectOneLineError(runChute("run --set theta --out " + out.string()), "KEY=VALUE");
  EXPECT_FALSE(fs::exists(out)) << "nothing is written for a rejected configuration";
}

TEST(CommandLine, BadConfigFilesAndDataFilesNameTheFile) {
  const fs::path dir = scratch("files");
  fs::create_directories(dir);
  const fs::path out = dir / "out";
  {
    std::ofstream(dir / "unknown.toml") << "n = 100\nfrobnicate = 2\n";
    std::ofstream(dir / "broken.toml") << "n = = 100\n";
    std::ofstream(dir / "garbage.data") << "this is not a data file\n";
    std::ofstream(dir / "truncated.data")
        << "LAMMPS data\n\n3 atoms\n2 atom types\n0 5 xlo xhi\n0 5 ylo yhi\n0 5 zlo zhi\n\n"
           "Atoms # sphere\n\n1 1 1 1.909859317102744 1 1 1\n";
    // Too small a box for the cell list at the default skin: 3 cells need 3.3 d.
    std::ofstream(dir / "small.data")
        << "LAMMPS data\n\n1 atoms\n2 atom types\n0 3 xlo xhi\n0 3 ylo yhi\n0 5 zlo zhi\n\n"
           "Atoms # sphere\n\n1 1 1 1.909859317102744 1 1 1\n";
  }
  expectOneLineError(runChute("run " + (dir / "unknown.toml").string() + " --out " + out.string()),
                     "frobnicate");
  expectOneLineError(runChute("run " + (dir / "broken.toml").string() + " --out " + out.string()),
                     "broken.toml");
  // What the command-line parser rejects exits 2, the rest 1.
  for (const auto& [args, mention] :
       {std::pair<std::string, std::string>{
            "run " + (dir / "absent.toml").string() + " --out " + out.string(), "absent.toml"},
        {"run --frobnicate --out " + out.string(), "--frobnicate"},
        {"resume", "run_dir"}}) {
    const Result r = runChute(args);
    expectOneLineError(r, mention);
    EXPECT_EQ(r.exitCode, 2) << args;
  }
  expectOneLineError(
      runChute("run --set init=" + (dir / "missing.data").string() + " --out " + out.string()),
      "missing.data");
  expectOneLineError(
      runChute("run --set init=" + (dir / "garbage.data").string() + " --out " + out.string()),
      "garbage.data");
  expectOneLineError(
      runChute("run --set init=" + (dir / "truncated.data").string() + " --out " + out.string()),
      "truncated.data");
  expectOneLineError(
      runChute("run --set init=" + (dir / "small.data").string() + " --out " + out.string()),
      "small.data: box lx = 3 d, expected at least 3 neighbour cells");
  EXPECT_FALSE(fs::exists(out));
}

TEST(CommandLine, RefusesToOverwriteAnEarlierRun) {
  const fs::path out = scratch("existing");
  fs::create_directories(out);
  std::ofstream(out / "thermo.csv") << "precious\n";
  expectOneLineError(runChute(std::string("run ") + kSmall + " --out " + out.string()),
                     "not empty");
  std::ifstream in(out / "thermo.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "precious");
}

TEST(CommandLine, ABlownUpSimulationStopsWithAnError) {
  const fs::path dir = scratch("blowup");
  fs::create_directories(dir);
  // Two spheres almost on top of each other: the contact force is enormous.
  std::ofstream(dir / "overlap.data")
      << "LAMMPS data\n\n2 atoms\n2 atom types\n0 6 xlo xhi\n0 6 ylo yhi\n0 6 zlo zhi\n\n"
         "Atoms # sphere\n\n1 1 1 1.909859317102744 3 3 3\n2 1 1 1.909859317102744 3 3 3.02\n";
  const fs::path out = dir / "out";
  const Result r =
      runChute("run --quiet --no-plots --set time=1 --set lx=6 --set ly=6 --set init=" +
               (dir / "overlap.data").string() + " --out " + out.string());
  expectOneLineError(r, "blew up");
  EXPECT_TRUE(fs::exists(out / "thermo.csv")) << "what was written before the failure is kept";
}

TEST(CommandLine, VersionPrintsTheVersion) {
  const Result r = runChute("--version");
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.out, std::string("chute ") + CHUTE_VERSION + "\n");
}

TEST(CommandLine, HelpListsEverySettingWithUnitAndDefault) {
  const Result r = runChute("--help");
  EXPECT_EQ(r.exitCode, 0);
  for (const char* key : {"n ", "lx", "ly", "theta", "time", "dt", "kn", "kt", "gamma_n", "gamma_t",
                          "mu", "seed", "law", "init"})
    EXPECT_NE(r.out.find(std::string("  ") + key), std::string::npos) << key;
  EXPECT_NE(r.out.find("m g/d"), std::string::npos);
  EXPECT_NE(r.out.find("tau"), std::string::npos);
}

// `chute sweep CONFIG`: the file's settings over --quick's, --set over the file's; and an angle
// that cannot pass the stationarity test within steady_max_wait is reported unsteady, in the table
// and on stderr, and the sweep goes on to the next angle (here to the end: nothing stops).
TEST(CommandLine, SweepTakesAConfigFileAndReportsAnAngleThatNeverBecameSteady) {
  const fs::path cfg = scratch("never_steady.toml"), out = scratch("never_steady");
  std::ofstream(cfg) << "n = 300\nlx = 5\nly = 5\ntheta = 30\nsweep_angles = \"24,23\"\n"
                        "sweep_min_angle = 23\nsteady_block = 0.5\nsteady_blocks = 2\n"
                        "steady_ke_drift = 1e-12\nsteady_phi_drift = 1e-12\n"
                        "steady_max_wait = 2\nstiff_point = \"false\"\n";
  const Result r =
      runChute("sweep " + cfg.string() + " --quick --no-plots --set steady_max_wait=3 " + "--out " +
               out.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::ifstream table(out / "sweep.csv");
  std::vector<std::string> rows;
  for (std::string line; std::getline(table, line);)
    if (!line.empty() && line[0] != '#' && line.rfind("theta", 0) != 0)
      rows.push_back(line);
  ASSERT_EQ(rows.size(), 2u) << slurp(out / "sweep.csv");
  EXPECT_EQ(rows[0].rfind("24,unsteady,3,", 0), 0u) << rows[0];
  EXPECT_EQ(rows[1].rfind("23,unsteady,3,", 0), 0u) << rows[1];
  for (const char* angle : {"24", "23"})
    EXPECT_NE(r.err.find(std::string("the flow at ") + angle + " deg never became steady"),
              std::string::npos)
        << r.err;
  // Nothing stopped above sweep_min_angle: no theta_r, said on stdout, stderr and in the summary.
  const std::string why = "no angle of repose: the flow never stopped down to sweep_min_angle "
                          "(23 deg), last moving (never steady) at 23 deg";
  EXPECT_NE(r.err.find("chute: warning: " + why), std::string::npos) << r.err;
  EXPECT_NE(r.out.find(why), std::string::npos) << r.out;
  const std::string summary = slurp(out / "summary.json");
  EXPECT_NE(summary.find("\"theta_r_bracketed\": false"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"theta_r_summary\": \"" + why), std::string::npos) << summary;
  const std::string config = slurp(out / "config.toml");
  EXPECT_NE(config.find("n = 300 "), std::string::npos) << "the file's n, not --quick's 2000";
  EXPECT_NE(config.find("steady_max_wait = 3 "), std::string::npos) << "--set over the file";
  // A sweep starts at its first angle, whatever theta (a plain run's tilt) says.
  EXPECT_NE(r.err.find("theta = 24 deg"), std::string::npos) << r.err;
}

// A stopped pile that max_relax cuts short of rest_ke is still measured, and a warning says so.
TEST(CommandLine, SweepWarnsOfAPileThatDidNotRelaxWithinMaxRelax) {
  const fs::path out = scratch("unrelaxed");
  const Result r = runChute("sweep --quick --no-plots --set n=300 --set lx=5 --set ly=5 "
                            "--set sweep_angles=24 --set sweep_below_step=16 "
                            "--set sweep_min_angle=8 --set stiff_point=false --set max_relax=0.5 "
                            "--set rest_ke=1e-14 --out " +
                            out.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::string table = slurp(out / "sweep.csv");
  ASSERT_NE(table.find("\n8,stopped,0.5,"), std::string::npos) << table;
  ASSERT_NE(table.find("\n0,static,0.5,"), std::string::npos) << table;
  for (const char* angle : {"8", "0"})
    EXPECT_NE(r.err.find(std::string("the pile at ") + angle +
                         " deg did not relax below rest_ke (1e-14 m g d) within max_relax (0.5"),
              std::string::npos)
        << r.err;
}

// A flow that passes the stationarity test and stops during its average is a stopped angle, and
// its analysis holds the configurations at rest only, none of the flowing samples before the stop.
TEST(CommandLine, ASweepDropsTheSamplesOfAFlowThatStopsDuringItsAverage) {
  const fs::path out = scratch("stopinaverage");
  const Result r = runChute("sweep --quick --no-plots --quiet --set n=300 --set lx=5 --set ly=5 "
                            "--set sweep_angles=24,8 --set sweep_min_angle=8 "
                            "--set stiff_point=false --set steady_blocks=2 "
                            "--set steady_ke_drift=100 --set steady_phi_drift=1 "
                            "--set average_time=8 --set static_configs=2 --out " +
                            out.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const std::string table = slurp(out / "sweep.csv");
  ASSERT_NE(table.find("\n8,stopped,"), std::string::npos) << table;
  const auto analysis = nlohmann::json::parse(slurp(out / "angle_08.00_stopped" / "analysis.json"));
  EXPECT_EQ(analysis["frames"].get<int>(), 2) << "the two static configurations only";
}

// A data file whose bed spheres have another mass than m is refused: the law takes them as m.
TEST(CommandLine, RefusesADataFileWhoseBedSpheresAreNotOfMassM) {
  const fs::path out = scratch("bedmass");
  ASSERT_TRUE(succeeded(runChute(std::string("run ") + kSmall + " --out " + out.string())));
  std::istringstream in(slurp(out / "final.data"));
  std::string text, line;
  bool changed = false;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    long id = 0;
    int type = 0;
    double diameter = 0, density = 0;
    if (!changed && (f >> id >> type >> diameter >> density) && type == 2) {
      std::ostringstream heavier;
      heavier << id << " 2 " << diameter << " " << 2.0 * density << line.substr(f.tellg());
      line = heavier.str();
      changed = true;
    }
    text += line + "\n";
  }
  ASSERT_TRUE(changed) << "no bed sphere in the data file";
  const fs::path data = scratch("heavybed.data");
  std::ofstream(data) << text;
  const Result r = runChute("run --quiet --no-plots --set time=0.01 --set init=" + data.string() +
                            " --out " + scratch("bedmassrun").string());
  expectOneLineError(r, "expected density 6/pi (m = 1)");
  EXPECT_NE(r.err.find("has mass 2."), std::string::npos) << r.err; // the density to 6 digits
}
