// `chute stationarity`: block means formed from a thermo table as the protocol forms them (a
// sample every sample_every from the tilt on, non-sample rows left out), each angle judged block
// by block, bad tables refused naming the file and line.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "ScratchFiles.hpp"
#include "app/StationarityReplay.hpp"

namespace fs = std::filesystem;

namespace {
using chute::test::runChute;

fs::path scratch(const std::string& name) {
  return chute::test::freshPath("chute_replay_", name);
}

// 1 tau blocks of 5 samples, a 20-block horizon, at most 60 blocks a wait.
const char* kConfig = "steady_block = 1\nsample_every = 0.2\naverage_time = 20\n"
                      "steady_max_wait = 60\n";

chute::TiltProtocolParams params() {
  chute::TiltProtocolParams p;
  p.block = 1;
  p.sampleEvery = 0.2;
  p.average = 20;
  p.maxWait = 60;
  return p;
}

// A table with rows every 0.1 tau: at 24 deg for 50 tau KE = t since the tilt (a ramp), at 22
// deg for 55 tau KE = 0.5 +- 0.005 alternating by sample (no trend), then 5 tau at 0 deg. The
// rows between samples hold 1000, which the block means must leave out.
fs::path writeTable(const fs::path& dir) {
  fs::create_directories(dir);
  std::ofstream out(dir / "thermo.csv");
  out << "step,t,theta,ke_trans,ke_rot,phi_bulk,steps_per_s\n";
  long step = 0;
  const auto row = [&](double t, double theta, double ke, double phi) {
    out << fmt::format("{},{:.6f},{:.4f},{:.10g},0,{:.6f},1.0\n", step, t, theta, ke, phi);
    step += 100;
  };
  row(0, 24, 0, 0.5);
  for (int k = 1; k <= 500; ++k) // 24 deg, tilted at t = 0
    row(0.1 * k, 24, k % 2 ? 1000.0 : 0.1 * k, 0.58);
  for (int k = 1; k <= 550; ++k) // 22 deg, tilted at t = 50
    row(50 + 0.1 * k, 22, k % 2 ? 1000.0 : 0.5 + ((k / 2) % 2 ? 0.005 : -0.005), 0.59);
  for (int k = 1; k <= 50; ++k)
    row(105 + 0.1 * k, 0, 0, 0.6);
  std::ofstream(dir / "config.toml") << kConfig;
  return dir / "thermo.csv";
}
} // namespace

TEST(StationarityReplay, FormsTheProtocolsBlockMeansAndJudgesEachAngle) {
  const auto angles = chute::replayStationarity(writeTable(scratch("table")).string(), params());
  ASSERT_EQ(angles.size(), 2u) << "the angles above 0 deg, in the table's order";
  EXPECT_EQ(angles[0].thetaDeg, 24);
  EXPECT_EQ(angles[1].thetaDeg, 22);
  // 24 deg: samples at t = 0.2, 0.4, ..., block b holds t = 0.2 (5b - 4) ... 0.2 (5b): mean b -
  // 0.4.
  ASSERT_EQ(angles[0].keMeans.size(), 50u);
  for (std::size_t b = 1; b <= 50; ++b)
    EXPECT_NEAR(angles[0].keMeans[b - 1], static_cast<double>(b) - 0.4, 1e-9) << "block " << b;
  EXPECT_EQ(angles[0].trendPass, 0u) << "a ramp never passes";
  EXPECT_EQ(angles[0].steadyPass, 0u);
  EXPECT_NE(angles[0].why.find("KE trend +"), std::string::npos) << angles[0].why;
  // 22 deg: 55 blocks of mean 0.5 (+-0.005 alternating by sample, 5 samples a block).
  ASSERT_EQ(angles[1].keMeans.size(), 55u);
  for (double m : angles[1].keMeans)
    EXPECT_NEAR(m, 0.5, 0.0011);
  EXPECT_GE(angles[1].steadyPass, 40u) << "at least 40 blocks after the transient";
  EXPECT_LE(angles[1].steadyPass, 55u) << "a flow without trend passes";
  EXPECT_GT(angles[1].trendPass, 0u);
}

TEST(StationarityReplay, TheCommandPrintsALineAnAngleAndRefusesBadTables) {
  const fs::path dir = scratch("cmd");
  writeTable(dir);
  const auto r = runChute("stationarity " + dir.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 2) << r.out;
  EXPECT_EQ(r.out.rfind("24 deg: 50 blocks of 1 tau; the trend test passes: never; the "
                        "correlated test passes: never; ",
                        0),
            0u)
      << r.out;
  EXPECT_NE(r.out.find("\n22 deg: 55 blocks of 1 tau;"), std::string::npos) << r.out;

  std::ofstream(dir / "thermo.csv", std::ios::app) << "1,110.1,0,zero,0,0.6,1\n";
  chute::test::expectOneLineError(runChute("stationarity " + dir.string()),
                                  (dir / "thermo.csv").string() +
                                      ":1103: 'zero' in column ke_trans");
  std::ofstream(dir / "thermo.csv") << "step,t,theta\n0,0,24\n";
  chute::test::expectOneLineError(runChute("stationarity " + dir.string()), "no column 'ke_trans'");
  chute::test::expectOneLineError(runChute("stationarity " + scratch("none").string()),
                                  "no config.toml, expected a run folder");
}
