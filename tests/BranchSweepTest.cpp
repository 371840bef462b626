// The branch sweep (chute sweep --branches, chute branch, chute sweep --collect) and the stiff
// point: a branch is the same, bit for bit, as the same angle advanced here from the source
// state; parallel branch processes give the table that branches run one by one give; a killed
// branch resumes bit for bit; the stiff point runs with the scaled step and stiffness; bad
// input gives one-line errors. Everything at a tiny scale (300 spheres, short windows).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include <signal.h>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "KillMoments.hpp"
#include "ScratchFiles.hpp"
#include "config/RunConfig.hpp"
#include "io/Checkpoint.hpp"
#include "protocol/StationarityTest.hpp"
#include "sim/Observables.hpp"
#include "sim/Simulation.hpp"

namespace fs = std::filesystem;
using namespace chute;

namespace {
using chute::test::slurp;
fs::path scratch(const std::string& name) {
  return chute::test::freshPath("chute_branch_", name);
}

using Result = chute::test::ChuteResult;
using chute::test::runChute;
using chute::test::succeeded;

using chute::test::expectOneLineError;

// The quick sweep at a tiny scale: angles 24 (the source), 23, 22 (the branches), then 8
// degrees; a flow below stop_ke counts as stopped. A few seconds in all. (The physics is not the
// point: the pile is still landing when the branches start.)
const std::string kTiny =
    "sweep --quick --quiet --no-plots --set n=300 --set lx=5 --set ly=5 --set dt=4e-4 "
    "--set sweep_angles=24,23,22 --set sweep_below_step=14 --set sweep_min_angle=5 "
    "--set steady_block=1 --set steady_blocks=2 --set steady_ke_drift=0.15 "
    "--set steady_phi_drift=0.01 --set steady_max_wait=4 --set average_time=0.4 "
    "--set stop_ke=0.1 --set max_relax=1 --set rest_ke=1e-4 --set static_configs=1 "
    "--set static_spacing=0.4 --set checkpoint_every=0.4";
const std::string kNoStiff = " --set stiff_point=false";

SimulationState finalState(const fs::path& folder) {
  return readCheckpoint((folder / "final.chk").string()).state;
}

void expectSameState(const SimulationState& a, const SimulationState& b) {
  ASSERT_EQ(a.step, b.step);
  ASSERT_EQ(a.particles.size(), b.particles.size());
  for (std::size_t k = 0; k < a.particles.size(); ++k) {
    ASSERT_EQ(a.particles.id[k], b.particles.id[k]) << k;
    ASSERT_EQ(a.particles.x[k], b.particles.x[k]) << k;
    ASSERT_EQ(a.particles.y[k], b.particles.y[k]) << k;
    ASSERT_EQ(a.particles.z[k], b.particles.z[k]) << k;
    ASSERT_EQ(a.particles.vx[k], b.particles.vx[k]) << k;
    ASSERT_EQ(a.particles.vz[k], b.particles.vz[k]) << k;
    ASSERT_EQ(a.particles.wy[k], b.particles.wy[k]) << k;
  }
  ASSERT_EQ(a.history.sx, b.history.sx);
}

nlohmann::json json(const fs::path& p) {
  return nlohmann::json::parse(slurp(p));
}

// The table without its comment line.
std::string tableRows(const fs::path& csv) {
  const std::string t = slurp(csv);
  return t.substr(t.find('\n') + 1);
}
} // namespace

TEST(BranchSweep, ABranchIsTheSameAngleAdvancedDirectlyFromTheSourceState) {
  const fs::path run = scratch("direct");
  ASSERT_TRUE(
      succeeded(runChute(kTiny + kNoStiff + " --branches --prepare --out " + run.string())));
  ASSERT_TRUE(fs::exists(run / "branch_source.chk"));
  ASSERT_TRUE(succeeded(runChute("branch --quiet --no-plots " + run.string() + " --angle 22")));
  const fs::path folder = run / "angle_22.00_flowing";
  ASSERT_TRUE(fs::exists(folder / "row.json")) << "the 22 deg branch flows";
  for (const char* f : {"analysis.json", "gr.csv", "pzeta.csv", "thermo.csv", "summary.json"})
    EXPECT_TRUE(fs::exists(folder / f)) << f;
  EXPECT_FALSE(fs::exists(run / "angle_22.00_running"));
  EXPECT_FALSE(fs::exists(folder / "checkpoint.chk"));

  // The same angle here, without the protocol code: the source state, tilted to 22 degrees,
  // advanced in blocks until the stationarity test says steady, then averaged.
  Checkpoint src = readCheckpoint((run / "branch_source.chk").string());
  Settings settings;
  settings.loadTomlText(src.configToml, "branch_source.chk");
  const RunConfig cfg = RunConfig::from(settings);
  const TiltProtocolParams& p = cfg.protocol;
  Simulation sim(cfg.sim, std::move(src.state));
  sim.setTheta(22.0);
  sim.setGlobalDamping(0.0);
  const auto sampleSteps = std::max<std::int64_t>(1, std::llround(p.sampleEvery / cfg.sim.dt));
  const auto perBlock = std::max<std::int64_t>(1, std::llround(p.block / p.sampleEvery));
  StationarityTest series(p.stationarityTest());
  double waited = 0;
  bool steady = false;
  for (;;) {
    double ke = 0, phi = 0;
    for (std::int64_t k = 0; k < perBlock; ++k) {
      sim.run(sampleSteps);
      const Observables o = measure(sim, cfg.bulk);
      ke += o.keTrans / static_cast<double>(perBlock);
      phi += o.phiBulk / static_cast<double>(perBlock);
    }
    series.add(ke, phi);
    waited += p.block;
    ASSERT_GE(ke, p.stopKE) << "the flow does not stop at 22 degrees";
    if ((steady = series.verdict().steady) || waited >= p.maxWait)
      break;
  }
  ASSERT_TRUE(steady);
  const auto n = std::max<std::int64_t>(1, std::llround(p.average / p.sampleEvery));
  std::vector<double> kes;
  for (std::int64_t k = 0; k < n; ++k) {
    sim.run(sampleSteps);
    kes.push_back(measure(sim, cfg.bulk).keTrans);
  }
  double mean = 0;
  for (double k : kes)
    mean += k / static_cast<double>(kes.size());

  expectSameState(finalState(folder), sim.exportState());
  const auto row = json(folder / "row.json");
  EXPECT_EQ(row["theta_deg"].get<double>(), 22.0);
  EXPECT_EQ(row["state"], "flowing");
  EXPECT_EQ(row["t_wait_tau"].get<double>(), waited);
  EXPECT_EQ(row["configurations"].get<int>(), n);
  EXPECT_DOUBLE_EQ(row["ke"].get<double>(), mean);
  // The drift across the window by the line through its configurations (fitTrend is checked
  // against the closed form in TiltProtocolTest).
  const double drift = fitTrend(kes).slope * static_cast<double>(n) / mean;
  EXPECT_NEAR(row["ke_drift"].get<double>(), drift, 1e-12 * std::fabs(drift) + 1e-15);
}

TEST(BranchSweep, TheFirstBranchIsTheSerialSweepsNextAngleBitForBit) {
  // The serial sweep's 23 degrees starts from the end of 24 degrees: the source state.
  const std::string fast = kNoStiff + " --set steady_ke_drift=100 --set steady_phi_drift=1";
  const fs::path serial = scratch("serial");
  ASSERT_TRUE(succeeded(runChute(kTiny + fast + " --out " + serial.string())));
  const fs::path run = scratch("first");
  ASSERT_TRUE(succeeded(runChute(kTiny + fast + " --branches --prepare --out " + run.string())));
  ASSERT_TRUE(succeeded(runChute("branch --quiet --no-plots " + run.string() + " --angle 23")));
  const fs::path a = serial / "angle_23.00_flowing", b = run / "angle_23.00_flowing";
  ASSERT_TRUE(fs::exists(a / "row.json"));
  for (const auto& f : fs::directory_iterator(a))
    EXPECT_EQ(slurp(f.path()), slurp(b / f.path().filename())) << f.path().filename();
  EXPECT_EQ(slurp(serial / "angle_24.00_flowing" / "row.json"),
            slurp(run / "angle_24.00_flowing" / "row.json"));
}

TEST(BranchSweep, ParallelBranchProcessesGiveTheTableOfBranchesRunOneByOne) {
  const fs::path par = scratch("parallel");
  ASSERT_TRUE(succeeded(runChute(kTiny + kNoStiff + " --branches --jobs 2 --out " + par.string())));
  const fs::path seq = scratch("sequential");
  ASSERT_TRUE(
      succeeded(runChute(kTiny + kNoStiff + " --branches --prepare --out " + seq.string())));
  for (const char* a : {"23", "22"})
    ASSERT_TRUE(succeeded(runChute("branch --quiet --no-plots " + seq.string() + " --angle " + a)));
  // The 23 degree branch as a chute from before the drifts would have left it: no such keys.
  const fs::path old = seq / "angle_23.00_flowing" / "row.json";
  auto oldRow = json(old);
  ASSERT_TRUE(oldRow.at("ke_drift").is_number() && oldRow.at("phi_drift").is_number());
  oldRow.erase("ke_drift");
  oldRow.erase("phi_drift");
  std::ofstream(old) << oldRow.dump(2);
  const Result collect = runChute("sweep --collect " + seq.string() + " --quiet --no-plots");
  ASSERT_EQ(collect.exitCode, 0) << collect.err;

  const std::string rows = tableRows(par / "sweep.csv");
  std::printf("[ branches ]\n%s", rows.c_str());
  // The same table but for that row's drifts, which are nan; rows without an average have none.
  const auto lineOf = [](const std::string& table, const std::string& start) {
    const auto at = table.find("\n" + start);
    EXPECT_NE(at, std::string::npos) << start << " in\n" << table;
    return at == std::string::npos ? std::string()
                                   : table.substr(at + 1, table.find('\n', at + 1) - at - 1);
  };
  const std::string par23 = lineOf(rows, "23,flowing,");
  ASSERT_FALSE(par23.empty());
  std::string expected = rows;
  const std::string old23 = par23.substr(0, par23.rfind(',', par23.rfind(',') - 1)) + ",nan,nan";
  expected.replace(expected.find(par23), par23.size(), old23);
  EXPECT_EQ(tableRows(seq / "sweep.csv"), expected);
  for (const char* stop : {"8,stopped,", "0,static,"})
    EXPECT_TRUE(lineOf(rows, stop).ends_with(",nan,nan")) << rows;
  EXPECT_FALSE(lineOf(rows, "22,flowing,").ends_with(",nan,nan")) << "averaged: drifts";
  EXPECT_FALSE(par23.ends_with(",nan,nan"));
  // No error where there is none to give: the unsteady row (its last block) and the static pile
  // of static_configs = 1; ke_err and phi_err are the 5th and 7th columns.
  const auto field = [](const std::string& line, int k) {
    std::istringstream in(line);
    std::string f;
    for (int i = 0; i <= k; ++i)
      std::getline(in, f, ',');
    return f;
  };
  for (const char* start : {"24,unsteady,", "0,static,"}) {
    EXPECT_EQ(field(lineOf(rows, start), 4), "nan") << start;
    EXPECT_EQ(field(lineOf(rows, start), 6), "nan") << start;
  }
  EXPECT_NE(field(par23, 4), "nan");
  EXPECT_NE(rows.find("\n24,"), std::string::npos);
  EXPECT_NE(rows.find("\n23,flowing,"), std::string::npos);
  EXPECT_NE(rows.find("\n22,flowing,"), std::string::npos);
  EXPECT_NE(rows.find("\n8,stopped,"), std::string::npos) << "the stop search after the branches";
  EXPECT_NE(rows.find("\n0,static,"), std::string::npos);
  EXPECT_EQ(slurp(par / "final.data"), slurp(seq / "final.data"));
  EXPECT_FALSE(fs::exists(par / "angle_22.00_stiff")) << "stiff_point = false";
  // Two jobs on two threads: one thread each.
  EXPECT_EQ(json(par / "angle_23.00_flowing" / "summary.json")["threads"], 1);
  EXPECT_EQ(json(par / "summary.json")["theta_r_first_stopped_deg"], 8.0);
  // Everything is collected: a second collection has nothing to do and says so.
  expectOneLineError(runChute("sweep --collect " + seq.string()), "collected already");
}

TEST(BranchSweep, TheStiffPointRunsWithTheScaledStepAndStiffness) {
  const fs::path run = scratch("stiff");
  // A serial sweep; the stiff point continues from the steady 22 degree state in this process.
  // (A stiff_kn below the paper's keeps the test short; the next test runs the default 2e7.)
  const std::string fast = " --set steady_ke_drift=100 --set steady_phi_drift=1 "
                           "--set stiff_kn=5e6";
  ASSERT_TRUE(succeeded(runChute(kTiny + fast + " --out " + run.string())));
  const fs::path folder = run / "angle_22.00_stiff";
  ASSERT_TRUE(fs::exists(folder / "analysis.json"));
  const double dt = 4e-4, kn = 2e5, stiffKn = 5e6;
  const double dtStiff = dt * std::sqrt(kn / stiffKn);
  Settings written;
  written.loadToml((folder / "config.toml").string());
  EXPECT_DOUBLE_EQ(written.real("kn"), stiffKn);
  EXPECT_DOUBLE_EQ(written.real("kt"), 2.0 / 7.0 * stiffKn);
  EXPECT_DOUBLE_EQ(written.real("dt"), dtStiff);
  EXPECT_DOUBLE_EQ(written.real("gamma_n"), 50.0) << "damping unchanged";
  const auto summary = json(folder / "summary.json");
  EXPECT_DOUBLE_EQ(summary["kn"].get<double>(), stiffKn);
  EXPECT_DOUBLE_EQ(summary["kt"].get<double>(), 2.0 / 7.0 * stiffKn);
  EXPECT_DOUBLE_EQ(summary["dt"].get<double>(), dtStiff);
  // Its clock goes on from the 22 degree state: started where that angle ended.
  const SimulationState source = readCheckpoint((run / "stiff_source.chk").string()).state;
  const double t0 = static_cast<double>(source.step) * dt;
  const auto row = json(folder / "row.json");
  EXPECT_EQ(row["kind"], "stiff");
  const double span = row["t_wait_tau"].get<double>() + 0.4; // waited + average_time
  EXPECT_NEAR(summary["simulated_time_tau"].get<double>(), t0 + span, 1e-6);
  // The last row of the table, marked by its kn, and the main sweep's rows before it.
  const std::string rows = tableRows(run / "sweep.csv");
  const std::string last = rows.substr(rows.rfind('\n', rows.size() - 2) + 1);
  EXPECT_EQ(last.rfind("22,", 0), 0u) << last;
  EXPECT_NE(last.find(",5000000,"), std::string::npos) << last;
  EXPECT_NE(rows.find("\n8,"), std::string::npos) << "the main sweep goes on below the list";
  EXPECT_EQ(json(run / "summary.json")["angles"].back()["kind"], "stiff");
  EXPECT_FALSE(fs::exists(run / "checkpoint.chk"));
}

// A sweep killed in its stiff point before the stiff point's first checkpoint (here: its folder
// exists and has no checkpoint) starts the stiff point again on resume and ends with the table
// of a sweep that was never killed; one killed after the stiff point's row was written but
// before its folder was renamed (row.json, no checkpoint) takes that row.
TEST(BranchSweep, AStiffPointKilledBeforeItsFirstCheckpointOrItsRenameFinishesOnResume) {
  const std::string fast = " --set steady_ke_drift=100 --set steady_phi_drift=1 "
                           "--set stiff_kn=5e6";
  const fs::path whole = scratch("stiffwhole"), cut = scratch("stiffcut");
  ASSERT_TRUE(succeeded(runChute(kTiny + fast + " --out " + whole.string())));

  const fs::path pidFile = scratch("stiffpid");
  ASSERT_EQ(
      std::system(("OMP_NUM_THREADS=2 " + std::string(CHUTE_BINARY) + " " + kTiny + fast +
                   " --out " + cut.string() + " > /dev/null 2>&1 & echo $! > " + pidFile.string())
                      .c_str()),
      0);
  const fs::path stiff = cut / "angle_22.00_stiff-running";
  for (int k = 0; k < 90000 && !fs::exists(stiff); ++k) // up to 3 min on a loaded host
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ASSERT_EQ(::kill(static_cast<pid_t>(std::stol(slurp(pidFile))), SIGKILL), 0)
      << "the sweep ended before it could be killed";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_TRUE(fs::exists(stiff)) << "killed before the stiff point began";
  // The same sweep killed between the removal of the finished stiff point's checkpoint and the
  // rename of its folder: the finished folder of the whole run, under the running name.
  const fs::path renameCut = scratch("stiffrename");
  fs::copy(cut, renameCut, fs::copy_options::recursive);
  fs::remove_all(renameCut / "angle_22.00_stiff-running");
  fs::copy(whole / "angle_22.00_stiff", renameCut / "angle_22.00_stiff-running",
           fs::copy_options::recursive);
  fs::remove(stiff / "checkpoint.chk"); // as if killed before its first one
  // The same sweep with its stiff source lost (as in a sweep begun by a chute that kept only
  // the last angle's state, whose last angle did not flow steadily): it ends without a stiff
  // point and says which angle's state is missing.
  const fs::path lostCut = scratch("stifflost");
  fs::copy(cut, lostCut, fs::copy_options::recursive);
  fs::remove_all(lostCut / "angle_22.00_stiff-running");
  fs::remove(lostCut / "stiff_source.chk");

  const Result r = runChute("resume --quiet --no-plots " + cut.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(tableRows(cut / "sweep.csv"), tableRows(whole / "sweep.csv"));
  EXPECT_EQ(slurp(cut / "angle_22.00_stiff" / "row.json"),
            slurp(whole / "angle_22.00_stiff" / "row.json"));
  EXPECT_FALSE(fs::exists(stiff));

  const Result again = runChute("resume --quiet --no-plots " + renameCut.string());
  ASSERT_EQ(again.exitCode, 0) << again.err;
  EXPECT_EQ(tableRows(renameCut / "sweep.csv"), tableRows(whole / "sweep.csv"));
  EXPECT_TRUE(fs::exists(renameCut / "angle_22.00_stiff" / "row.json"));
  EXPECT_FALSE(fs::exists(renameCut / "angle_22.00_stiff-running"));

  const Result lost = runChute("resume --quiet --no-plots " + lostCut.string());
  ASSERT_EQ(lost.exitCode, 0) << lost.err;
  EXPECT_NE(lost.err.find("stiff_source.chk is missing, though 22 deg flowed steadily"),
            std::string::npos)
      << lost.err;
  EXPECT_FALSE(fs::exists(lostCut / "angle_22.00_stiff"));
  EXPECT_EQ(slurp(lostCut / "sweep.csv").find(",5000000"), std::string::npos);
}

// A last listed angle that does not flow steadily (1 degree: it stops) has no steady flow to
// stiffen: the stiff point goes to the lowest listed angle that did, 22 degrees, from the state
// that ended it. Serially that is the state of a sweep whose list ends at 22 (the same run up to
// there), and the stiff point is that sweep's, row for row; in a branch sweep it is the 22
// degree branch's end state, and the stiff point that of a branch sweep whose list ends at 22
// (its 22 degree branch starts from the same source state). With no steady angle at all there
// is no stiff point.
TEST(BranchSweep, TheStiffPointGoesToTheLowestListedAngleThatFlowedSteadily) {
  // (Three blocks in the trend: time enough for the 1 degree flow to stop.)
  const std::string fast = " --set steady_ke_drift=100 --set steady_phi_drift=1 "
                           "--set steady_blocks=3 --set stiff_kn=5e6";
  const fs::path to22 = scratch("lowest22"), to1 = scratch("lowest1"), par = scratch("lowestpar");
  const fs::path par22 = scratch("lowestpar22");
  ASSERT_TRUE(succeeded(runChute(kTiny + fast + " --out " + to22.string())));
  const std::string listed1 =
      kTiny + fast + " --set sweep_angles=24,23,22,1 --set sweep_min_angle=1";
  const Result serial = runChute(listed1 + " --out " + to1.string());
  ASSERT_EQ(serial.exitCode, 0) << serial.err;
  const std::string rows = tableRows(to1 / "sweep.csv");
  std::printf("[ last listed angle 1 ]\n%s", rows.c_str());
  ASSERT_NE(rows.find("\n1,stopped,"), std::string::npos);
  ASSERT_NE(rows.find("\n22,flowing,"), std::string::npos);
  EXPECT_FALSE(fs::exists(to1 / "angle_01.00_stiff"));
  ASSERT_TRUE(fs::exists(to1 / "angle_22.00_stiff" / "row.json"));
  expectSameState(readCheckpoint((to1 / "stiff_source.chk").string()).state,
                  readCheckpoint((to22 / "stiff_source.chk").string()).state);
  EXPECT_EQ(slurp(to1 / "angle_22.00_stiff" / "row.json"),
            slurp(to22 / "angle_22.00_stiff" / "row.json"));
  const std::string last = rows.substr(rows.rfind('\n', rows.size() - 2) + 1);
  EXPECT_EQ(last.rfind("22,", 0), 0u) << last;
  EXPECT_NE(last.find(",5000000,"), std::string::npos) << last;

  const Result branches = runChute(listed1 + " --branches --jobs 2 --out " + par.string());
  ASSERT_EQ(branches.exitCode, 0) << branches.err;
  ASSERT_TRUE(fs::exists(par / "angle_22.00_flowing" / "final.chk"));
  ASSERT_TRUE(fs::exists(par / "angle_01.00_stopped" / "row.json"));
  EXPECT_FALSE(fs::exists(par / "angle_01.00_stiff"));
  ASSERT_TRUE(fs::exists(par / "angle_22.00_stiff" / "row.json"));
  expectSameState(readCheckpoint((par / "stiff_source.chk").string()).state,
                  finalState(par / "angle_22.00_flowing"));
  ASSERT_TRUE(succeeded(runChute(kTiny + fast + " --branches --jobs 2 --out " + par22.string())));
  EXPECT_EQ(slurp(par / "angle_22.00_stiff" / "row.json"),
            slurp(par22 / "angle_22.00_stiff" / "row.json"));
  EXPECT_NE(slurp(par / "sweep.csv").find("\n22,flowing,"), std::string::npos);
  EXPECT_NE(slurp(par / "sweep.csv").find(",5000000,"), std::string::npos);

  const fs::path none = scratch("lowestnone");
  const Result unsteady = runChute(kTiny + " --set steady_ke_drift=1e-9 --out " + none.string());
  ASSERT_EQ(unsteady.exitCode, 0) << unsteady.err;
  EXPECT_EQ(slurp(none / "sweep.csv").find(",flowing,"), std::string::npos);
  EXPECT_NE(unsteady.err.find("no stiff point: no angle of sweep_angles flowed steadily"),
            std::string::npos)
      << unsteady.err;
  EXPECT_FALSE(fs::exists(none / "stiff_source.chk"));
  for (const auto& e : fs::directory_iterator(none))
    EXPECT_EQ(e.path().filename().string().find("_stiff"), std::string::npos) << e.path();
}

// A stiff_source.chk written before the file recorded its angle (the state of the last listed
// angle, the only one kept then) still starts the stiff point there; one naming no listed angle
// is refused with a one-line error naming the file.
TEST(BranchSweep, AStiffSourceWithoutItsAngleIsTheLastListedAngles) {
  const fs::path run = scratch("oldsource");
  const std::string fast = " --set steady_ke_drift=100 --set steady_phi_drift=1 "
                           "--set stiff_kn=5e6";
  ASSERT_TRUE(succeeded(runChute(kTiny + fast + " --branches --prepare --out " + run.string())));
  ASSERT_TRUE(succeeded(runChute("branch --quiet --no-plots " + run.string() + " --angle 22")));
  Checkpoint src = readCheckpoint((run / "angle_22.00_flowing" / "final.chk").string());
  src.protocolState = "stiff-source 3"; // sweep_angles 24, 23, 22: no index 3
  writeCheckpoint((run / "stiff_source.chk").string(), src);
  expectOneLineError(runChute("branch " + run.string() + " --stiff"), "stiff_source.chk");
  EXPECT_FALSE(fs::exists(run / "angle_22.00_stiff-running"));
  src.protocolState = "state-after-angle"; // what chute wrote before
  writeCheckpoint((run / "stiff_source.chk").string(), src);
  const Result r = runChute("branch --quiet --no-plots " + run.string() + " --stiff");
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(json(run / "angle_22.00_stiff" / "row.json")["kind"], "stiff");
}

TEST(BranchSweep, BranchProcessesRunTheStiffPointAndReportAFailedBranch) {
  const fs::path run = scratch("pool");
  const std::string fast = " --set steady_ke_drift=100 --set steady_phi_drift=1";
  ASSERT_EQ(
      runChute(kTiny + fast + " --branches --prepare --jobs 2 --out " + run.string()).exitCode, 0);
  // Something in the way of the 23 degree branch: its process fails, the others go on.
  fs::create_directories(run / "angle_23.00_flowing");
  const Result r = runChute("resume --quiet --no-plots " + run.string());
  expectOneLineError(r, "23 deg (exit code 1");
  EXPECT_TRUE(fs::exists(run / "angle_22.00_flowing" / "row.json"));
  EXPECT_TRUE(fs::exists(run / "angle_22.00_stiff" / "row.json")) << "queued after 22 degrees";
  const auto stiff = json(run / "angle_22.00_stiff" / "summary.json");
  EXPECT_DOUBLE_EQ(stiff["dt"].get<double>(), 4e-5);
  EXPECT_FALSE(fs::exists(run / "summary.json")) << "not collected";
  // Collecting now names the branch that is missing.
  expectOneLineError(runChute("sweep --collect " + run.string()), "23 deg (not started)");
  fs::remove(run / "angle_23.00_flowing");
  ASSERT_TRUE(succeeded(runChute("resume --quiet --no-plots " + run.string())));
  EXPECT_NE(slurp(run / "sweep.csv").find(",20000000,"), std::string::npos);
}

TEST(BranchSweep, AKilledBranchResumesIntoTheSameStateBitForBit) {
  const fs::path whole = scratch("whole");
  // Long enough (some 4 s on a fast machine) that the kill below lands inside the branch.
  const std::string longer =
      " --set average_time=40 --set steady_ke_drift=100 --set steady_phi_drift=1";
  ASSERT_EQ(runChute(kTiny + kNoStiff + longer + " --branches --prepare --out " + whole.string())
                .exitCode,
            0);
  // A second run folder with the same source state.
  const fs::path cut = scratch("cut");
  fs::create_directories(cut);
  fs::copy_file(whole / "branch_source.chk", cut / "branch_source.chk");
  ASSERT_TRUE(succeeded(runChute("branch --quiet --no-plots " + whole.string() + " --angle 23")));

  const fs::path pidFile = scratch("pid");
  ASSERT_EQ(std::system((std::string("OMP_NUM_THREADS=2 ") + CHUTE_BINARY +
                         " branch --quiet --no-plots " + cut.string() +
                         " --angle 23 > /dev/null 2>&1 & echo $! > " + pidFile.string())
                            .c_str()),
            0);
  const fs::path running = cut / "angle_23.00_running";
  for (int k = 0; k < 600 && !fs::exists(running / "checkpoint.chk"); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::mt19937 rng = chute::test::killMoments();
  std::this_thread::sleep_for(
      std::chrono::milliseconds(std::uniform_int_distribution<>(300, 900)(rng)));
  ASSERT_EQ(::kill(static_cast<pid_t>(std::stol(slurp(pidFile))), SIGKILL), 0)
      << "the branch ended before it could be killed";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_TRUE(fs::exists(running / "checkpoint.chk"));
  // The folder is taken: chute branch refuses it and points to chute resume.
  expectOneLineError(runChute("branch " + cut.string() + " --angle 23"), "chute resume");
  ASSERT_TRUE(succeeded(runChute("resume --quiet --no-plots " + running.string())));
  const fs::path a = whole / "angle_23.00_flowing", b = cut / "angle_23.00_flowing";
  expectSameState(finalState(a), finalState(b));
  EXPECT_EQ(slurp(a / "row.json"), slurp(b / "row.json"));
  EXPECT_EQ(slurp(a / "analysis.json"), slurp(b / "analysis.json"));
  EXPECT_EQ(slurp(a / "dump.lammpstrj"), slurp(b / "dump.lammpstrj"));
}

TEST(BranchSweep, ASweepKilledWhileItsBranchesRunResumesToTheSameTable) {
  // Branches long enough (some 3 s on a fast machine) that the kill below lands inside them.
  const std::string args = kTiny + kNoStiff +
                           " --set average_time=15 --set steady_ke_drift=100 "
                           "--set steady_phi_drift=1 --branches --jobs 2 --out ";
  const fs::path whole = scratch("sweepwhole");
  ASSERT_TRUE(succeeded(runChute(args + whole.string())));
  const fs::path cut = scratch("sweepcut"), pidFile = scratch("sweeppid");
  ASSERT_EQ(std::system((std::string("OMP_NUM_THREADS=2 ") + CHUTE_BINARY + " " + args +
                         cut.string() + " > /dev/null 2>&1 & echo $! > " + pidFile.string())
                            .c_str()),
            0);
  for (int k = 0; k < 1500 && !fs::exists(cut / "branch_source.chk"); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::mt19937 rng = chute::test::killMoments();
  std::this_thread::sleep_for(
      std::chrono::milliseconds(std::uniform_int_distribution<>(300, 1000)(rng)));
  // The parent only: its branch processes follow it (they die with their parent).
  ASSERT_EQ(::kill(static_cast<pid_t>(std::stol(slurp(pidFile))), SIGKILL), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_FALSE(fs::exists(cut / "summary.json")) << "killed before the end";
  ASSERT_TRUE(succeeded(runChute("resume --quiet --no-plots " + cut.string())));
  EXPECT_EQ(tableRows(cut / "sweep.csv"), tableRows(whole / "sweep.csv"));
  EXPECT_EQ(slurp(cut / "final.data"), slurp(whole / "final.data"));
}

TEST(BranchSweep, BadInputGivesOneLineErrors) {
  const fs::path empty = scratch("empty");
  fs::create_directories(empty);
  expectOneLineError(runChute("branch " + empty.string() + " --angle 23"), "branch_source.chk");
  expectOneLineError(runChute("sweep --collect " + empty.string()), "branch_source.chk");

  const fs::path run = scratch("bad");
  ASSERT_EQ(runChute(kTiny + " --set steady_max_wait=2 --branches --prepare --out " + run.string())
                .exitCode,
            0);
  expectOneLineError(runChute("branch " + run.string() + " --angle 30"), "--angle '30'");
  expectOneLineError(runChute("branch " + run.string() + " --angle 24"), "23, 22");
  expectOneLineError(runChute("branch " + run.string() + " --angle abc"), "--angle 'abc'");
  expectOneLineError(runChute("branch " + run.string()), "--angle");
  expectOneLineError(runChute("branch " + run.string() + " --stiff"), "stiff_source.chk");
  expectOneLineError(runChute("sweep --collect " + run.string()), "23 deg (not started)");

  // A folder another process holds (here flock(1) around the command) is left alone.
  if (std::system("command -v flock > /dev/null 2>&1") == 0) {
    const fs::path err = scratch("lock.txt");
    const int status = std::system(("flock " + (run / ".chute.lock").string() + " " + CHUTE_BINARY +
                                    " sweep --collect " + run.string() + " 2> " + err.string())
                                       .c_str());
    EXPECT_NE(WEXITSTATUS(status), 0);
    EXPECT_NE(slurp(err).find("in use by another chute process"), std::string::npos) << slurp(err);
  }

  const fs::path out = scratch("never");
  expectOneLineError(runChute("sweep --branches --jobs 0 --out " + out.string()), "--jobs");
  expectOneLineError(runChute("sweep --branches --jobs two --out " + out.string()), "--jobs");
  expectOneLineError(runChute("sweep --jobs 2 --out " + out.string()), "--branches");
  expectOneLineError(runChute("sweep --branches --set sweep_angles=24 --out " + out.string()),
                     "'sweep_angles'");
  expectOneLineError(runChute("sweep --set stiff_point=maybe --out " + out.string()),
                     "'stiff_point'");
  expectOneLineError(runChute("sweep --set stiff_kn=0 --out " + out.string()), "'stiff_kn'");
  expectOneLineError(runChute("sweep --set stiff_kn=1e-3 --out " + out.string()), "'stiff_kn'");
  expectOneLineError(runChute("sweep --collect " + run.string() + " --set n=10"), "--collect");
  EXPECT_FALSE(fs::exists(out)) << "nothing is written for rejected input";

  const fs::path toml = scratch("stiff.toml");
  std::ofstream(toml) << "stiff_point = false\nstiff_kn = 3e7\n";
  Settings s;
  s.loadToml(toml.string());
  EXPECT_EQ(s.text("stiff_point"), "false") << "a TOML boolean";
  const Result help = runChute("--help");
  for (const char* key : {"stiff_point", "stiff_kn", "stiff_kt"})
    EXPECT_NE(help.out.find(std::string("  ") + key + " "), std::string::npos) << key;
  EXPECT_NE(help.out.find("sqrt(kn/stiff_kn)"), std::string::npos);
}
