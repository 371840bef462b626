// A graceful stop: SIGTERM or SIGINT makes a run, a sweep and a branch sweep's pool write an
// exact checkpoint at their next chance and exit with 75 (kExitStopped), and `chute resume` then
// ends in the same bytes as an uninterrupted run; a second signal stops the process at once.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <sstream>
#include <thread>
#include <vector>

#include <signal.h>
#include <sys/wait.h>

#include "KillMoments.hpp"
#include "ScratchFiles.hpp"
#include "app/StopRequest.hpp"
#include "io/Checkpoint.hpp"

namespace fs = std::filesystem;

namespace {
using chute::test::runChute;
using chute::test::slurp;
using chute::test::succeeded;
using chute::test::thermoWithoutRate;

fs::path scratch(const std::string& name) {
  return chute::test::freshPath("chute_stop_", name);
}

// chute started as a child of this test (so that its exit status can be waited for), its
// output to files in the scratch folder.
struct Child {
  pid_t pid = -1;
  fs::path err;
};

Child start(const std::string& args, const fs::path& out) {
  Child c;
  c.err = out.string() + ".stderr";
  const std::string cmd = std::string("exec env OMP_NUM_THREADS=2 ") + CHUTE_BINARY + " " + args +
                          " --out " + out.string() + " > /dev/null 2> " + c.err.string();
  c.pid = ::fork();
  if (c.pid == 0) {
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return c;
}

int waitFor(const Child& c) {
  int status = 0;
  ::waitpid(c.pid, &status, 0);
  return status;
}

void waitForFile(const fs::path& f) {
  for (int k = 0; k < 3000 && !fs::exists(f); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
}

const std::string kRun = "run --quiet --no-plots --set n=400 --set lx=5 --set ly=5 --set time=8 "
                         "--set checkpoint_every=2 --set dump_every=0.5 --set analyze_every=0";
const std::string kSweep =
    "sweep --quick --quiet --no-plots --set n=300 --set lx=5 --set ly=5 --set dt=4e-4 "
    "--set sweep_angles=24,23,22 --set sweep_below_step=14 --set sweep_min_angle=5 "
    "--set steady_block=1 --set steady_blocks=2 --set steady_ke_drift=0.15 "
    "--set steady_phi_drift=0.01 --set steady_max_wait=4 --set average_time=0.4 "
    "--set stop_ke=0.1 --set max_relax=1 --set rest_ke=1e-4 --set static_configs=1 "
    "--set static_spacing=0.4 --set checkpoint_every=0.4 --set stiff_point=false";
} // namespace

TEST(GracefulStop, ARunStoppedBySigtermCheckpointsAndResumesBitForBit) {
  const fs::path whole = scratch("whole"), cut = scratch("cut");
  ASSERT_TRUE(succeeded(runChute(kRun + " --out " + whole.string())));
  std::mt19937 rng = chute::test::killMoments();
  const Child c = start(kRun, cut);
  waitForFile(cut / "thermo.csv");
  // Between the scheduled checkpoints, so that the stop's own checkpoint is the one resumed.
  std::this_thread::sleep_for(
      std::chrono::milliseconds(std::uniform_int_distribution<>(200, 800)(rng)));
  ASSERT_EQ(::kill(c.pid, SIGTERM), 0);
  const int status = waitFor(c);
  ASSERT_TRUE(WIFEXITED(status)) << "a single SIGTERM must not kill chute";
  ASSERT_EQ(WEXITSTATUS(status), chute::kExitStopped) << slurp(c.err);
  const std::string err = slurp(c.err);
  EXPECT_NE(err.find("chute: stopped by SIGTERM at t = "), std::string::npos) << err;
  EXPECT_NE(err.find("chute resume " + cut.string()), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  ASSERT_TRUE(fs::exists(cut / "checkpoint.chk"));
  EXPECT_FALSE(fs::exists(cut / "final.data"));

  ASSERT_TRUE(succeeded(runChute("resume --quiet --no-plots " + cut.string())));
  EXPECT_EQ(slurp(cut / "final.data"), slurp(whole / "final.data"));
  EXPECT_EQ(slurp(cut / "dump.lammpstrj"), slurp(whole / "dump.lammpstrj"));
  EXPECT_EQ(thermoWithoutRate(cut / "thermo.csv"), thermoWithoutRate(whole / "thermo.csv"));
}

TEST(GracefulStop, ASweepStoppedBySigintResumesToTheSameTable) {
  const fs::path whole = scratch("sweepwhole"), cut = scratch("sweepcut");
  ASSERT_TRUE(succeeded(runChute(kSweep + " --out " + whole.string())));
  std::mt19937 rng = chute::test::killMoments();
  const Child c = start(kSweep, cut);
  waitForFile(cut / "checkpoint.chk");
  std::this_thread::sleep_for(
      std::chrono::milliseconds(std::uniform_int_distribution<>(0, 1500)(rng)));
  ASSERT_EQ(::kill(c.pid, SIGINT), 0);
  const int status = waitFor(c);
  ASSERT_TRUE(WIFEXITED(status));
  if (WEXITSTATUS(status) == 0)
    GTEST_SKIP() << "the sweep finished before the signal landed (a very fast machine)";
  ASSERT_EQ(WEXITSTATUS(status), chute::kExitStopped) << slurp(c.err);
  EXPECT_NE(slurp(c.err).find("stopped by SIGINT"), std::string::npos) << slurp(c.err);
  ASSERT_TRUE(succeeded(runChute("resume --quiet --no-plots " + cut.string())));
  EXPECT_EQ(slurp(cut / "sweep.csv"), slurp(whole / "sweep.csv"));
  EXPECT_EQ(slurp(cut / "final.data"), slurp(whole / "final.data"));
}

namespace {
// The time of the last row of a thermo table (its second column), or -1.
double lastThermoTime(const fs::path& csv) {
  std::istringstream in(slurp(csv));
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#' && line.find_first_of("0123456789") == 0)
      last = line;
  if (last.empty())
    return -1;
  const auto comma = last.find(',');
  return std::stod(last.substr(comma + 1));
}
} // namespace

// A sweep serves a stop at the next step, not at the protocol's next resume point: it writes the
// last resume point (here the end of the first 30 tau block, which no scheduled checkpoint
// holds) and stops; the resumed sweep steps from there again, to the same table.
TEST(GracefulStop, ASweepStopsAtTheNextStepAndResumesFromItsLastResumePoint) {
  const std::string args =
      "sweep --quick --quiet --no-plots --set n=300 --set lx=5 --set ly=5 "
      "--set dt=4e-4 --set sweep_angles=24 --set sweep_min_angle=24 "
      "--set steady_block=30 --set steady_blocks=2 --set steady_ke_drift=100 "
      "--set steady_phi_drift=1 --set average_time=1 --set max_relax=1 "
      "--set static_configs=1 --set steady_max_wait=300 --set checkpoint_every=1000 "
      "--set stiff_point=false";
  const fs::path whole = scratch("nextwhole"), cut = scratch("nextcut");
  ASSERT_TRUE(succeeded(runChute(args + " --out " + whole.string())));
  const Child c = start(args, cut);
  // Inside the second block: past the first resume point (t = 30), far from the next (t = 60).
  for (int k = 0; k < 6000 && lastThermoTime(cut / "thermo.csv") < 31; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_FALSE(fs::exists(cut / "checkpoint.chk")) << "no scheduled checkpoint before t = 1000";
  ASSERT_EQ(::kill(c.pid, SIGTERM), 0);
  const int status = waitFor(c);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), chute::kExitStopped) << slurp(c.err);
  const std::string err = slurp(c.err);
  EXPECT_NE(err.find("the checkpoint of t = 30 tau (the last resume point) is written"),
            std::string::npos)
      << err;
  EXPECT_LT(lastThermoTime(cut / "thermo.csv"), 60) << "stopped before the block's end";
  ASSERT_EQ(chute::readCheckpoint((cut / "checkpoint.chk").string()).state.step, 75000);
  ASSERT_TRUE(succeeded(runChute("resume --quiet --no-plots " + cut.string())));
  EXPECT_EQ(slurp(cut / "sweep.csv"), slurp(whole / "sweep.csv"));
  EXPECT_EQ(slurp(cut / "final.data"), slurp(whole / "final.data"));
  EXPECT_EQ(thermoWithoutRate(cut / "thermo.csv"), thermoWithoutRate(whole / "thermo.csv"));
}

TEST(GracefulStop, TheBranchPoolPassesTheStopOnAndResumesToTheSameTable) {
  const std::string args = kSweep + " --set average_time=15 --set steady_ke_drift=100 "
                                    "--set steady_phi_drift=1 --branches --jobs 2";
  const fs::path whole = scratch("poolwhole"), cut = scratch("poolcut");
  ASSERT_TRUE(succeeded(runChute(args + " --out " + whole.string())));
  const Child c = start(args, cut);
  // Once both branches run.
  waitForFile(cut / "angle_22.00_running" / "checkpoint.chk");
  waitForFile(cut / "angle_23.00_running" / "checkpoint.chk");
  ASSERT_EQ(::kill(c.pid, SIGTERM), 0);
  const int status = waitFor(c);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), chute::kExitStopped) << slurp(c.err);
  EXPECT_NE(slurp(c.err).find("the branches wrote their checkpoints"), std::string::npos)
      << slurp(c.err);
  EXPECT_FALSE(fs::exists(cut / "summary.json"));
  ASSERT_TRUE(succeeded(runChute("resume --quiet --no-plots " + cut.string())));
  EXPECT_EQ(slurp(cut / "sweep.csv"), slurp(whole / "sweep.csv"));
  EXPECT_EQ(slurp(cut / "final.data"), slurp(whole / "final.data"));
}

TEST(GracefulStop, ASecondSignalStopsAtOnce) {
  // The branch pool waits for its branches to reach their checkpoints after the first signal;
  // a second one, while it waits, ends it at once (by the signal, not with 75). The branches
  // are held (SIGSTOP) so that the pool is still waiting when the second signal comes: they
  // would otherwise stop within a step.
  const std::string args = kSweep + " --set average_time=15 --set steady_ke_drift=100 "
                                    "--set steady_phi_drift=1 --branches --jobs 2";
  const fs::path cut = scratch("twice"), children = scratch("children");
  const Child c = start(args, cut);
  waitForFile(cut / "angle_22.00_running" / "checkpoint.chk");
  ASSERT_EQ(std::system(("pgrep -P " + std::to_string(c.pid) + " > " + children.string()).c_str()),
            0);
  std::vector<pid_t> branches;
  std::istringstream in(slurp(children));
  for (long pid = 0; in >> pid;)
    branches.push_back(static_cast<pid_t>(pid));
  ASSERT_FALSE(branches.empty());
  for (const pid_t b : branches)
    ::kill(b, SIGSTOP);
  ASSERT_EQ(::kill(c.pid, SIGTERM), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_EQ(::kill(c.pid, SIGTERM), 0);
  const int status = waitFor(c);
  for (const pid_t b : branches) {
    ::kill(b, SIGKILL);
    ::kill(b, SIGCONT);
  }
  ASSERT_TRUE(WIFSIGNALED(status)) << "exit " << WEXITSTATUS(status) << ": " << slurp(c.err);
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
}
