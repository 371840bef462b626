// `chute resume`: a run killed with SIGKILL at an arbitrary moment and resumed from its last
// checkpoint ends in the same state, bit for bit, with the same time series, as an uninterrupted
// run; a kill during a checkpoint write leaves the one before it whole to resume from; one resumed
// with nothing left to step reports no stepping rate.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include <signal.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "KillMoments.hpp"
#include "ScratchFiles.hpp"
#include "app/RunCheckpoints.hpp"
#include "config/Settings.hpp"
#include "io/Checkpoint.hpp"
#include "protocol/TiltProtocolState.hpp"

namespace fs = std::filesystem;

namespace {
using chute::test::slurp;
using chute::test::thermoWithoutRate;
fs::path scratch(const std::string& name) {
  return chute::test::freshPath("chute_resume_", name);
}

// Long enough (about 2 s on a fast machine) that the random kill below lands inside the run.
const std::string kArgs = "--quiet --no-plots --set n=400 --set lx=5 --set ly=5 --set time=20 "
                          "--set checkpoint_every=0.2 --set dump_every=0.5 --set analyze_every=0";

int run(const std::string& args) {
  const std::string cmd =
      std::string("OMP_NUM_THREADS=2 ") + CHUTE_BINARY + " " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Starts chute with args writing into out, in the background; its process id goes to pidFile.
int startInBackground(const std::string& args, const fs::path& out, const fs::path& pidFile) {
  return std::system((std::string("OMP_NUM_THREADS=2 ") + CHUTE_BINARY + " " + args + " --out " +
                      out.string() + " > /dev/null 2>&1 & echo $! > " + pidFile.string())
                         .c_str());
}
} // namespace

TEST(Resume, AKilledRunResumesIntoTheSameStateBitForBit) {
  const fs::path whole = scratch("whole");
  ASSERT_EQ(run("run " + kArgs + " --out " + whole.string()), 0);
  EXPECT_FALSE(fs::exists(whole / "checkpoint.chk")) << "a finished run leaves no checkpoint";

  std::mt19937 rng = chute::test::killMoments();
  for (int attempt = 0; attempt < 2; ++attempt) {
    const fs::path cut = scratch("cut" + std::to_string(attempt));
    const fs::path pidFile = scratch("pid");
    const std::string cmd = std::string("OMP_NUM_THREADS=2 ") + CHUTE_BINARY + " run " + kArgs +
                            " --out " + cut.string() + " > /dev/null 2>&1 & echo $! > " +
                            pidFile.string();
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    // Kill at a random moment after the first checkpoint exists.
    for (int k = 0; k < 600 && !fs::exists(cut / "checkpoint.chk"); ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ASSERT_TRUE(fs::exists(cut / "checkpoint.chk"));
    std::this_thread::sleep_for(
        std::chrono::milliseconds(std::uniform_int_distribution<>(0, 400)(rng)));
    const pid_t pid = static_cast<pid_t>(std::stol(slurp(pidFile)));
    ASSERT_EQ(::kill(pid, SIGKILL), 0) << "the run ended before it could be killed";
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ASSERT_FALSE(fs::exists(cut / "final.data")) << "killed before the end";
    if (attempt == 1) // as if killed while writing the next checkpoint
      std::ofstream(cut / "checkpoint.chk.tmp", std::ios::binary) << "CHUTECK1 half-written";

    ASSERT_EQ(run("resume --quiet --no-plots " + cut.string()), 0);
    EXPECT_EQ(slurp(cut / "final.data"), slurp(whole / "final.data")) << "attempt " << attempt;
    EXPECT_EQ(slurp(cut / "dump.lammpstrj"), slurp(whole / "dump.lammpstrj"));
    EXPECT_EQ(thermoWithoutRate(cut / "thermo.csv"), thermoWithoutRate(whole / "thermo.csv"));
  }
}

// A SIGKILL that lands while a checkpoint is being written (its temporary file exists and has not
// been renamed yet): the checkpoint before it stays whole, and the run resumes from it into the
// uninterrupted run's state.
TEST(Resume, AKillDuringACheckpointWriteResumesFromTheLastWholeOne) {
  const fs::path whole = scratch("wholew");
  ASSERT_EQ(run("run " + kArgs + " --out " + whole.string()), 0);
  bool caught = false;
  for (int attempt = 0; attempt < 10 && !caught; ++attempt) {
    const fs::path cut = scratch("cutw" + std::to_string(attempt)), pidFile = scratch("pidw");
    ASSERT_EQ(startInBackground("run " + kArgs, cut, pidFile), 0);
    const fs::path tmp = cut / "checkpoint.chk.tmp";
    for (int k = 0; k < 600 && !fs::exists(cut / "checkpoint.chk"); ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    ASSERT_TRUE(fs::exists(cut / "checkpoint.chk")) << "no first checkpoint within 30 s";
    // Watch for the next write and kill the run the moment its temporary file appears.
    const auto giveUp = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (!fs::exists(tmp) && !fs::exists(cut / "final.data") &&
           std::chrono::steady_clock::now() < giveUp)
      std::this_thread::sleep_for(std::chrono::microseconds(5));
    if (!fs::exists(tmp) || ::kill(static_cast<pid_t>(std::stol(slurp(pidFile))), SIGKILL) != 0)
      continue; // the run ended first: try again
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    caught = fs::exists(tmp); // else the rename happened before the kill: try again
    if (!caught)
      continue;
    ASSERT_FALSE(fs::exists(cut / "final.data"));
    EXPECT_NO_THROW(chute::readCheckpoint((cut / "checkpoint.chk").string()));
    ASSERT_EQ(run("resume --quiet --no-plots " + cut.string()), 0);
    EXPECT_EQ(slurp(cut / "final.data"), slurp(whole / "final.data"));
    EXPECT_EQ(thermoWithoutRate(cut / "thermo.csv"), thermoWithoutRate(whole / "thermo.csv"));
    EXPECT_FALSE(fs::exists(tmp)) << "the next write replaces the temporary file";
  }
  EXPECT_TRUE(caught) << "no kill landed inside a checkpoint write in 10 runs";
}

// A run killed after the checkpoint at its last step and before it ended has nothing left to
// step when resumed: it ends at the checkpoint's state and reports no stepping rate (null), not
// a rate of 0 steps per second.
TEST(Resume, ARunResumedWithNothingLeftToStepReportsNoRate) {
  const fs::path cut = scratch("atend"), pidFile = scratch("pide");
  ASSERT_EQ(startInBackground("run " + kArgs, cut, pidFile), 0);
  const fs::path file = cut / "checkpoint.chk";
  for (int k = 0; k < 600 && !fs::exists(file); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(fs::exists(file)) << "no first checkpoint within 30 s";
  ASSERT_EQ(::kill(static_cast<pid_t>(std::stol(slurp(pidFile))), SIGKILL), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  // The run's length cut to the checkpoint's time, as if that were its last step.
  chute::Checkpoint c = chute::readCheckpoint(file.string());
  chute::Settings s;
  s.loadTomlText(c.configToml, file.string());
  s.set("time", fmt::format("{:.17g}", static_cast<double>(c.state.step) * s.real("dt")));
  c.configToml = s.toToml();
  chute::writeCheckpoint(file.string(), c);

  const auto r = chute::test::runChute("resume --quiet --no-plots " + cut.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("steps (none since the resume)"), std::string::npos) << r.out;
  const auto summary = nlohmann::json::parse(slurp(cut / "summary.json"));
  EXPECT_EQ(summary["steps"], c.state.step);
  EXPECT_EQ(summary["steps_this_process"], 0);
  EXPECT_TRUE(summary["steps_per_second"].is_null()) << summary["steps_per_second"];
  EXPECT_TRUE(summary["particle_steps_per_second"].is_null());
  EXPECT_FALSE(fs::exists(file)) << "a finished run leaves no checkpoint";
}

TEST(Resume, RefusesAFolderWithoutACheckpointOrWithADamagedOne) {
  const fs::path empty = scratch("nothing");
  fs::create_directories(empty);
  EXPECT_NE(run("resume " + empty.string()), 0);
  std::ofstream(empty / "checkpoint.chk") << "garbage";
  EXPECT_NE(run("resume " + empty.string()), 0);
}

TEST(Resume, QuickSweepRunsEveryStageAndResumesAfterAKill) {
  const fs::path whole = scratch("sweep");
  const std::string quick = "sweep --quick --quiet --no-plots --set n=500 --set lx=6 --set ly=6 "
                            "--set checkpoint_every=1 --set average_time=1 "
                            "--set stiff_point=false"; // BranchSweepTest covers the stiff point
  ASSERT_EQ(run(quick + " --out " + whole.string()), 0);
  const std::string table = slurp(whole / "sweep.csv");
  EXPECT_NE(table.find("\n24,"), std::string::npos) << table;
  EXPECT_NE(table.find(",stopped,"), std::string::npos) << table;
  EXPECT_NE(table.find("\n0,static,"), std::string::npos) << table;

  const fs::path cut = scratch("sweepcut");
  const fs::path pidFile = scratch("sweeppid");
  ASSERT_EQ(startInBackground(quick, cut, pidFile), 0);
  for (int k = 0; k < 1200 && !fs::exists(cut / "checkpoint.chk"); ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ASSERT_EQ(::kill(static_cast<pid_t>(std::stol(slurp(pidFile))), SIGKILL), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_EQ(run("resume --quiet --no-plots " + cut.string()), 0);
  EXPECT_EQ(slurp(cut / "final.data"), slurp(whole / "final.data"));
  EXPECT_EQ(slurp(cut / "sweep.csv"), table);
}

namespace {
// The samples of the average under way in a checkpoint's protocol state, or
// -1 when the file cannot be read (not written yet, or being replaced).
long samplesInAverage(const fs::path& file) {
  try {
    const std::string st = chute::readCheckpoint(file.string()).protocolState;
    const std::string state = chute::splitCheckpointTag(st).second;
    return static_cast<long>(chute::decodeTiltProtocolState(state).averageKe.size());
  } catch (const std::exception&) {
    return -1;
  }
}

// One angle (24 deg, steady at once) with a 6 tau average and checkpoints every 0.5 tau, so that
// some checkpoints fall inside the average.
const std::string kAverageSweep =
    "sweep --quick --quiet --no-plots --set n=500 --set lx=6 --set ly=6 "
    "--set sweep_angles=24 --set sweep_min_angle=24 --set checkpoint_every=0.5 "
    "--set average_time=6 --set steady_ke_drift=100 --set steady_phi_drift=1 "
    "--set stiff_point=false";

// Starts kAverageSweep into `out` and waits for its first checkpoint inside the average; returns
// the number of samples that checkpoint holds (0 if none came).
long startAndWaitForAnAverageCheckpoint(const fs::path& out, const fs::path& pidFile) {
  if (startInBackground(kAverageSweep, out, pidFile) != 0)
    return 0;
  long samples = 0;
  for (int k = 0; k < 6000 && samples <= 0; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    samples = samplesInAverage(out / "checkpoint.chk");
  }
  return samples;
}

// The table, final state and every analysis file of the angle, against the uninterrupted sweep's.
void expectSameSweepAs(const fs::path& got, const fs::path& whole) {
  EXPECT_EQ(slurp(got / "sweep.csv"), slurp(whole / "sweep.csv"));
  EXPECT_EQ(slurp(got / "final.data"), slurp(whole / "final.data"));
  const fs::path angle = "angle_24.00_flowing";
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(whole / angle)) {
    EXPECT_TRUE(slurp(got / angle / e.path().filename()) == slurp(e.path()))
        << e.path().filename() << " differs from the uninterrupted sweep's";
    ++files;
  }
  EXPECT_GE(files, 10u);
}

} // namespace

// A kill in the middle of an average: the checkpoint taken there carries the samples so far and
// the accumulated analysis, and the resumed sweep finishes the same average, so that the table,
// every analysis file of the angle and the final state equal those of an uninterrupted sweep.
TEST(Resume, ASweepKilledInTheMiddleOfAnAverageContinuesItBitForBit) {
  const fs::path whole = scratch("avg");
  ASSERT_EQ(run(kAverageSweep + " --out " + whole.string()), 0);

  const fs::path cut = scratch("avgcut");
  const fs::path pidFile = scratch("avgpid");
  const long samples = startAndWaitForAnAverageCheckpoint(cut, pidFile);
  ASSERT_EQ(::kill(static_cast<pid_t>(std::stol(slurp(pidFile))), SIGKILL), 0)
      << "the sweep ended before it could be killed";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_GT(samples, 0) << "no checkpoint was taken inside the average";
  ASSERT_LT(samples, 30) << "the checkpoint must be taken before the average is complete";
  ASSERT_FALSE(fs::exists(cut / "sweep.csv") &&
               slurp(cut / "sweep.csv").find("\n24,") != std::string::npos)
      << "killed after the average was done";
  const auto after = samplesInAverage(cut / "checkpoint.chk"); // the one the resume starts from
  ASSERT_GT(after, 0);
  ASSERT_LT(after, 30);

  ASSERT_EQ(run("resume --quiet --no-plots " + cut.string()), 0);
  expectSameSweepAs(cut, whole);
}

// tools/carry-run.sh, which moves a sweep to another session as one compact folder (its whole
// checkpoint, without dumps or thermo table): stopped at a checkpoint inside an average, saved,
// restored into a new folder and resumed, it ends with the uninterrupted sweep's table, analysis
// files and final state, and a thermo table that starts afresh with its header at the checkpoint.
TEST(Resume, ASweepCarriedWithoutItsDumpsContinuesBitForBit) {
  const fs::path whole = scratch("carrywhole");
  ASSERT_EQ(run(kAverageSweep + " --out " + whole.string()), 0);

  const fs::path cut = scratch("carrycut"), carry = scratch("carried"),
                 restored = scratch("carryrestored");
  ASSERT_GT(startAndWaitForAnAverageCheckpoint(cut, scratch("carrypid")), 0)
      << "no checkpoint was taken inside the average";
  const std::string tool = std::string("bash ") + CHUTE_SOURCE_DIR + "/tools/carry-run.sh ";
  const fs::path log = scratch("carrylog");
  const auto sh = [&](const std::string& cmd) {
    const int status = std::system((cmd + " > " + log.string() + " 2>&1").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  EXPECT_NE(sh(tool + "save " + cut.string() + " " + carry.string()), 0)
      << "a running sweep is saved only with --stop";
  std::int64_t stepBefore = -1;
  for (int k = 0; k < 100 && stepBefore < 0; ++k) {
    try {
      stepBefore = chute::readCheckpoint((cut / "checkpoint.chk").string()).state.step;
    } catch (const std::exception&) { // being replaced just now
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  ASSERT_EQ(sh(tool + "save --stop " + cut.string() + " " + carry.string()), 0) << slurp(log);
  EXPECT_EQ(sh("flock -n " + (cut / ".chute.lock").string() + " true"), 0)
      << "the sweep must be stopped";
  ASSERT_TRUE(fs::exists(carry / "checkpoint.chk")) << "the checkpoint is carried whole";
  EXPECT_TRUE(slurp(carry / "checkpoint.chk") == slurp(cut / "checkpoint.chk"));
  const auto carried = samplesInAverage(carry / "checkpoint.chk");
  ASSERT_GT(carried, 0);
  ASSERT_LT(carried, 30) << "stopped after the average was done";
  const std::int64_t carriedStep =
      chute::readCheckpoint((carry / "checkpoint.chk").string()).state.step;
  EXPECT_GT(carriedStep, stepBefore) << "--stop waits for the next checkpoint";
  for (const char* left : {"thermo.csv", "dump.lammpstrj", "dump.contacts", ".chute.lock"})
    EXPECT_FALSE(fs::exists(carry / left)) << left << " is not carried";
  for (const auto& e : fs::recursive_directory_iterator(carry))
    EXPECT_EQ(e.path().string().find(".gz"), std::string::npos) << "nothing is compressed";
  // The stepping time of the thermo table left behind goes to STAGES: each row's steps since the
  // one before over its rate, summed here from the table itself.
  {
    double seconds = 0;
    std::istringstream rows(slurp(cut / "thermo.csv"));
    std::string line;
    std::getline(rows, line); // header: step first, steps_per_s last
    long long previous = -1;
    while (std::getline(rows, line)) {
      const long long step = std::stoll(line.substr(0, line.find(',')));
      const double rate = std::stod(line.substr(line.rfind(',') + 1));
      if (previous >= 0 && rate > 0 && step > previous)
        seconds += static_cast<double>(step - previous) / rate;
      previous = step;
    }
    ASSERT_GT(seconds, 0.0);
    const std::string stages = slurp(carry / "STAGES");
    ASSERT_EQ(stages.rfind("stepping_seconds: ", 0), 0u) << stages;
    EXPECT_NEAR(std::stod(stages.substr(18)), seconds, 0.05 + 1e-3 * seconds) << stages;
    EXPECT_EQ(std::count(stages.begin(), stages.end(), '\n'), 1) << "one stage: " << stages;
  }

  // Saved again with the same contents but new time stamps (as after a restore in another
  // session), every file carries to the same bytes, so git stores nothing new for what did not
  // change.
  const fs::path retouched = scratch("carryretouched"), again = scratch("carryagain");
  fs::copy(cut, retouched, fs::copy_options::recursive);
  ASSERT_EQ(sh("find " + retouched.string() + " -type f -exec touch -d 2001-02-03 {} +"), 0);
  ASSERT_EQ(sh(tool + "save " + retouched.string() + " " + again.string()), 0) << slurp(log);
  std::size_t compared = 0;
  for (const auto& e : fs::recursive_directory_iterator(carry)) {
    const auto rel = fs::relative(e.path(), carry);
    if (!e.is_regular_file() || rel == "CARRIED" || rel == "STAGES") {
      continue; // STAGES says when it was written
    }
    ASSERT_TRUE(fs::exists(again / rel)) << rel;
    EXPECT_EQ(slurp(again / rel), slurp(e.path())) << rel << " differs when carried again";
    ++compared;
  }
  EXPECT_GE(compared, 2u) << "checkpoint and config at least";
  std::size_t againFiles = 0;
  for (const auto& e : fs::recursive_directory_iterator(again)) {
    againFiles += e.is_regular_file() ? 1 : 0;
  }
  EXPECT_EQ(againFiles, compared + 2) << "the same files, and CARRIED and STAGES";

  // A damaged carry (a byte changed, a file gone, a file added): the restore fails, names the
  // file and leaves no half-restored folder.
  const auto expectRefused = [&](const std::string& name, const auto& damage,
                                 const std::string& says) {
    const fs::path damaged = scratch("carry" + name);
    fs::copy(carry, damaged, fs::copy_options::recursive);
    damage(damaged);
    EXPECT_NE(sh(tool + "restore " + damaged.string() + " " + restored.string()), 0) << name;
    EXPECT_NE(slurp(log).find(says), std::string::npos) << name << ": " << slurp(log);
    EXPECT_FALSE(fs::exists(restored)) << name << ": a failed restore leaves nothing behind";
  };
  expectRefused(
      "altered",
      [](const fs::path& d) {
        std::fstream f(d / "checkpoint.chk", std::ios::in | std::ios::out | std::ios::binary);
        f.seekg(100);
        const char byte = static_cast<char>(f.get());
        f.seekp(100);
        f.put(static_cast<char>(byte ^ 0x5a)); // another byte, whatever this one was
      },
      "checkpoint.chk: damaged");
  expectRefused(
      "missing", [](const fs::path& d) { fs::remove(d / "config.toml"); }, "config.toml: missing");
  expectRefused(
      "extra", [](const fs::path& d) { std::ofstream(d / "stray.txt") << "x"; }, "CARRIED lists");

  fs::create_directories(restored);
  EXPECT_NE(sh(tool + "restore " + carry.string() + " " + restored.string()), 0)
      << "restore must not write into an existing folder";
  fs::remove_all(restored);
  ASSERT_EQ(sh(tool + "restore " + carry.string() + " " + restored.string()), 0) << slurp(log);
  // Killed a few steps into its resume, before a checkpoint of its own, it still resumes: the
  // carried checkpoint named the old machine's thermo table, and is rewritten for the new one.
  const std::string killed = fmt::format("CHUTE_FAULT=step:{} OMP_NUM_THREADS=2 {} resume --quiet "
                                         "--no-plots {} > /dev/null 2>&1",
                                         carriedStep + 3, CHUTE_BINARY, restored.string());
  EXPECT_NE(std::system(killed.c_str()), 0) << "the fault must kill the resume";
  ASSERT_TRUE(fs::exists(restored / "thermo.csv"));
  ASSERT_EQ(run("resume --quiet --no-plots " + restored.string()), 0);
  expectSameSweepAs(restored, whole);
  EXPECT_EQ(slurp(restored / "STAGES"), slurp(carry / "STAGES")) << "kept for the next save";
  // Saved again, STAGES keeps the first stage's line and adds one.
  const fs::path second = scratch("carrysecond");
  ASSERT_EQ(sh(tool + "save " + restored.string() + " " + second.string()), 0) << slurp(log);
  const std::string stages = slurp(second / "STAGES"), first = slurp(carry / "STAGES");
  EXPECT_EQ(stages.substr(0, first.size()), first);
  EXPECT_EQ(std::count(stages.begin(), stages.end(), '\n'), 2) << stages;
  // The new thermo table: the header, then the uninterrupted sweep's rows after the checkpoint.
  const std::string wholeRows = thermoWithoutRate(whole / "thermo.csv");
  const std::string got = thermoWithoutRate(restored / "thermo.csv");
  const std::string header = wholeRows.substr(0, wholeRows.find('\n') + 1);
  ASSERT_EQ(got.substr(0, header.size()), header) << "the new table starts with its header";
  const std::string rows = got.substr(header.size());
  ASSERT_FALSE(rows.empty());
  ASSERT_GT(wholeRows.size(), rows.size());
  EXPECT_EQ(wholeRows.substr(wholeRows.size() - rows.size()), rows);
  // It starts at the first row after the checkpoint: the row before it in the uninterrupted
  // table is at or before the checkpoint's step.
  const std::string before = wholeRows.substr(0, wholeRows.size() - rows.size() - 1);
  EXPECT_GT(std::stoll(rows.substr(0, rows.find(','))), carriedStep);
  EXPECT_LE(std::stoll(before.substr(before.rfind('\n') + 1)), carriedStep);

  const fs::path foreign = scratch("carryforeign");
  fs::create_directories(foreign);
  std::ofstream(foreign / "notes.txt") << "keep me";
  EXPECT_NE(sh(tool + "save " + whole.string() + " " + foreign.string()), 0);
  EXPECT_EQ(slurp(foreign / "notes.txt"), "keep me") << "a folder not made by the tool is kept";
}
