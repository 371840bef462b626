// The kill matrix: a sweep killed with SIGKILL (the whole run, branches included) at moments drawn
// from a seeded generator over every stage, and resumed, ends in the same bytes as the
// uninterrupted sweep. The moments are exact (io/FaultInjection.hpp): a step of a stage, or the
// instant between a whole temporary file and its rename, so a failure replays with the printed
// CHUTE_KILL_SEED.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <signal.h>

#include <nlohmann/json.hpp>

#include "KillMoments.hpp"
#include "ScratchFiles.hpp"

namespace fs = std::filesystem;

namespace {
using chute::test::runChute;
using chute::test::slurp;
using chute::test::thermoWithoutRate;

fs::path scratch(const std::string& name) {
  return chute::test::freshPath("chute_killmatrix_", name);
}

// The tiny sweep of BranchSweepTest (24 deg, then 23 and 22, then the stop search from 8 deg
// down, the static pile and the stiff point) with a checkpoint every 0.2 tau, so that every stage
// holds several.
const std::string kSweep =
    "sweep --quick --quiet --no-plots --set n=300 --set lx=5 --set ly=5 --set dt=4e-4 "
    "--set sweep_angles=24,23,22 --set sweep_below_step=14 --set sweep_min_angle=5 "
    "--set steady_block=1 --set steady_blocks=2 --set steady_ke_drift=0.15 "
    "--set steady_phi_drift=0.01 --set steady_max_wait=4 --set average_time=0.4 "
    "--set stop_ke=0.1 --set max_relax=1 --set rest_ke=1e-4 --set static_configs=1 "
    "--set static_spacing=0.4 --set checkpoint_every=0.2";

// The uninterrupted sweep as its trace shows it (io/FaultInjection.hpp), in the order things
// happened: each stage a process began (and the steps it took in it), each file it wrote.
struct Event {
  std::string pid, kind, text; // kind: "stage" (text: the stage) or "write" (text: the path)
  long first = 0, last = 0;    // a stretch's steps: first..last
};

std::vector<Event> readTrace(const fs::path& file) {
  std::vector<Event> events;
  std::istringstream in(slurp(file));
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    Event e;
    ls >> e.pid >> e.kind;
    if (e.kind == "stage") {
      long step = 0, steps = 0;
      ls >> step >> steps;
      std::getline(ls, e.text);
      e.text = e.text.substr(1);
      if (steps < 1)
        continue; // a stretch of no steps offers no moment
      e.first = step + 1;
      e.last = step + steps;
    } else {
      ls >> e.text;
    }
    events.push_back(e);
  }
  return events;
}

bool startsWith(const std::string& s, const std::string& prefix) {
  return s.rfind(prefix, 0) == 0;
}

// The kill moments each stage class offers: CHUTE_FAULT values, each a step or a write.
using Classes = std::map<std::string, std::vector<std::string>>;

Classes classify(const std::vector<Event>& events, const std::string& listedAngles) {
  Classes c;
  const std::string root = events.front().pid;
  std::map<std::string, std::string> role; // a process other than the first: branch or stiff
  for (const Event& e : events)
    if (e.pid != root && e.kind == "write")
      role[e.pid] = e.text.find("stiff-running") != std::string::npos ? "stiff point" : "branch";
  const auto steps = [&](const std::string& cls, const Event& e) {
    for (long s = e.first; s <= e.last; s += std::max(1L, (e.last - e.first) / 8))
      c[cls].push_back("step:" + std::to_string(s));
  };
  std::map<std::string, int> writes; // a process's writes of one file name so far
  bool childrenStarted = false, sawStaticPile = false, firstCheckpointSeen = false;
  std::map<std::string, std::string> lastAngle;
  for (const Event& e : events) {
    if (e.pid != root)
      childrenStarted = true;
    if (e.kind == "write") {
      const std::string name = fs::path(e.text).filename().string();
      const int n = ++writes[e.pid + " " + name];
      if (e.pid != root)
        continue;
      if (name == "checkpoint.chk")
        c["checkpoint write"].push_back("write:" + std::to_string(n) + ":checkpoint.chk");
      if (!childrenStarted && (name == "config.toml" || name == "in.lammps"))
        c["start-up"].push_back("write:" + std::to_string(n) + ":" + name);
      if (name == "checkpoint.chk")
        firstCheckpointSeen = true;
      if (childrenStarted && (name == "sweep.csv" || name == "summary.json"))
        c["collector"].push_back("write:" + std::to_string(n) + ":" + name);
      if (!childrenStarted && name == "sweep.csv") // a serial sweep writes each row at once
        c["table write"].push_back("write:" + std::to_string(n) + ":" + name);
      continue;
    }
    const bool child = e.pid != root;
    if (!child && !firstCheckpointSeen)
      c["start-up"].push_back("step:" + std::to_string(e.first)); // before any checkpoint
    const bool staticPile =
        startsWith(e.text, "relaxing") && e.text.find(" at 0 deg") != std::string::npos;
    if (child) {
      steps(role[e.pid], e);
    } else if (sawStaticPile && !staticPile) {
      steps("stiff point", e); // a sweep without branches runs its stiff point last
      continue;
    }
    sawStaticPile = sawStaticPile || (staticPile && !child);
    // The stage's angle, "... at 23 deg ...": a new angle is reached by a tilt.
    const std::size_t at = e.text.find(" at ");
    const std::string angle = e.text.substr(at + 4, e.text.find(" deg", at) - at - 4);
    if (lastAngle[e.pid] != angle)
      c["tilt"].push_back("step:" + std::to_string(e.first));
    lastAngle[e.pid] = angle;
    if (child && role[e.pid] == "stiff point")
      continue;
    const bool listed = ("," + listedAngles + ",").find("," + angle + ",") != std::string::npos;
    if (startsWith(e.text, "waiting for steady flow"))
      steps(listed ? "wait for steady flow" : "stop search", e);
    else if (startsWith(e.text, "averaging"))
      steps("average", e);
    else if (staticPile)
      steps("static pile", e);
    else if (startsWith(e.text, "relaxing"))
      steps("relaxation", e);
  }
  return c;
}

// A summary without what no rerun repeats: wall times, rates, whether it was resumed.
std::string withoutTimes(const fs::path& p) {
  nlohmann::json j = nlohmann::json::parse(slurp(p));
  for (const char* key : {"particle_steps_per_second", "step_wall_seconds", "steps_per_second",
                          "steps_this_process", "resumed", "threads"})
    j.erase(key);
  return j.dump();
}

// What a resumed sweep must equal: the table, the final state, every angle's files.
void expectSameSweep(const fs::path& got, const fs::path& whole, const std::string& moment) {
  SCOPED_TRACE(moment);
  const auto rows = [](const fs::path& csv) {
    const std::string t = slurp(csv);
    return t.substr(t.find('\n') + 1);
  };
  EXPECT_EQ(rows(got / "sweep.csv"), rows(whole / "sweep.csv"));
  EXPECT_TRUE(slurp(got / "final.data") == slurp(whole / "final.data")) << "final.data differs";
  EXPECT_EQ(withoutTimes(got / "summary.json"), withoutTimes(whole / "summary.json"));
  std::size_t files = 0;
  for (const auto& folder : fs::directory_iterator(whole)) {
    if (!folder.is_directory() || !startsWith(folder.path().filename().string(), "angle_"))
      continue;
    for (const auto& e : fs::directory_iterator(folder.path())) {
      const fs::path mine = got / folder.path().filename() / e.path().filename();
      const std::string name = e.path().filename().string();
      if (name == "thermo.csv") {
        EXPECT_TRUE(thermoWithoutRate(mine) == thermoWithoutRate(e.path())) << mine << " differs";
      } else if (name == "summary.json") {
        EXPECT_EQ(withoutTimes(mine), withoutTimes(e.path())) << mine;
      } else if (e.path().extension() == ".csv" || e.path().extension() == ".json") {
        EXPECT_TRUE(slurp(mine) == slurp(e.path())) << mine << " differs";
      } else {
        continue;
      }
      ++files;
    }
  }
  EXPECT_GE(files, 20u);
}

// Runs the sweep whole with a trace, then killed at `perClass` moments of each stage class (at
// least `minimum` in all) and resumed, each against the whole one.
void runMatrix(const std::string& args, const std::string& listedAngles,
               const std::vector<std::string>& expectedClasses, int perClass, std::size_t minimum) {
  const fs::path whole = scratch("whole"), trace = scratch("trace");
  ASSERT_EQ(
      runChute(args + whole.string(), 2, "CHUTE_FAULT_TRACE=" + trace.string() + " ").exitCode, 0);
  const Classes classes = classify(readTrace(trace), listedAngles);
  for (const std::string& cls : expectedClasses)
    ASSERT_TRUE(classes.count(cls) && !classes.at(cls).empty()) << "no moment in " << cls;
  std::mt19937 rng = chute::test::killMoments();
  std::size_t moments = 0;
  for (const auto& [cls, faults] : classes) {
    for (int k = 0; k < perClass; ++k, ++moments) {
      const std::string fault =
          faults[std::uniform_int_distribution<std::size_t>(0, faults.size() - 1)(rng)];
      const std::string moment = cls + " (CHUTE_FAULT=" + fault + ")";
      std::cout << "kill " << moments + 1 << ": " << moment << std::endl;
      const fs::path cut = scratch("cut");
      const auto killed = runChute(args + cut.string(), 2, "CHUTE_FAULT=" + fault + " ");
      ASSERT_TRUE(killed.exitCode == -1 || killed.exitCode == 128 + SIGKILL)
          << moment << ": the kill did not land\n"
          << killed.err;
      const bool resumable =
          fs::exists(cut / "checkpoint.chk") || fs::exists(cut / "branch_source.chk");
      auto resumed = runChute("resume --quiet --no-plots " + cut.string());
      if (!resumable) {
        // Stopped before the first checkpoint (in start-up, the first tilt, or the first
        // checkpoint's own write): nothing to resume, and the same command again reuses the
        // folder.
        chute::test::expectOneLineError(resumed, "stopped before its first checkpoint");
        resumed = runChute(args + cut.string());
      }
      ASSERT_EQ(resumed.exitCode, 0) << moment << "\n" << resumed.err;
      expectSameSweep(cut, whole, moment);
    }
  }
  EXPECT_GE(moments, minimum);
}

} // namespace

// Every stage of the branch sweep: start-up, the tilts, the wait for steady flow, the averages,
// the branches, the stiff point in its own process, the collector's stop search, relaxation and
// static pile, its table writes, the source stage's table write, and checkpoint writes: 2
// moments each, 24 in all.
TEST(KillMatrix, EveryStageOfABranchSweepResumesToTheSameBytes) {
  runMatrix(kSweep + " --branches --jobs 2 --out ", "24,23,22",
            {"start-up", "tilt", "wait for steady flow", "average", "stop search", "relaxation",
             "static pile", "stiff point", "branch", "collector", "table write",
             "checkpoint write"},
            2, 24);
}

// The serial sweep (`chute sweep`, the stiff point last in the same process): one moment of each
// stage class.
TEST(KillMatrix, EveryStageOfASerialSweepResumesToTheSameBytes) {
  runMatrix(kSweep + " --out ", "24,23,22",
            {"start-up", "tilt", "wait for steady flow", "average", "stop search", "relaxation",
             "static pile", "stiff point", "table write", "checkpoint write"},
            1, 10);
}
