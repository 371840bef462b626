// Exact checkpoints: a restored simulation continues bit for bit, and damaged files are refused
// with a message naming the file.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <iterator>

#include <fstream>
#include <unistd.h>

#include "TestSystems.hpp"
#include "config/RunConfig.hpp"
#include "config/Settings.hpp"
#include "io/Checkpoint.hpp"

using namespace chute;
namespace fs = std::filesystem;

namespace {
fs::path scratch(const std::string& name) {
  // This process's id keeps tests that ctest runs in parallel out of each other's files.
  return fs::path(::testing::TempDir()) / ("chute_ckpt_" + std::to_string(::getpid()) + "_" + name);
}

void expectIdentical(const Simulation& a, const Simulation& b) {
  const auto& p = a.particles();
  const auto& q = b.particles();
  ASSERT_EQ(p.size(), q.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    ASSERT_EQ(p.id[k], q.id[k]);
    ASSERT_EQ(p.x[k], q.x[k]);
    ASSERT_EQ(p.z[k], q.z[k]);
    ASSERT_EQ(p.vx[k], q.vx[k]);
    ASSERT_EQ(p.wy[k], q.wy[k]);
    ASSERT_EQ(p.fz[k], q.fz[k]);
  }
  ASSERT_EQ(a.history().sx, b.history().sx);
  ASSERT_EQ(a.history().plastic, b.history().plastic);
  ASSERT_EQ(a.stepCount(), b.stepCount());
}
} // namespace

TEST(Checkpoint, RestoredRunContinuesBitForBit) {
  Simulation reference(test::densePile().params(), test::densePile().particles());
  reference.run(300);
  Checkpoint c;
  c.configToml =
      "n = 300\ncell_order = \"rows\"\nbed_damping_mass = \"half\"\nsteady_max_blocks = 40\n"
      "steady_test = \"correlated\"\n";
  c.protocolState = "stage=2";
  c.thermoBytes = 1234;
  c.analysisState = std::string("accumulated\0sums", 16);
  c.state = reference.exportState();
  const fs::path file = scratch("ok.chk");
  writeCheckpoint(file.string(), c);
  reference.run(1500);

  const Checkpoint back = readCheckpoint(file.string());
  EXPECT_EQ(back.configToml, c.configToml);
  EXPECT_EQ(back.protocolState, "stage=2");
  EXPECT_EQ(back.thermoBytes, 1234u);
  EXPECT_EQ(back.analysisState, c.analysisState);
  Simulation resumed(test::densePile().params(), back.state);
  resumed.run(1500);
  EXPECT_GT(resumed.rebuildCount(), back.state.rebuilds) << "the continuation must cross rebuilds";
  expectIdentical(reference, resumed);
}

// Checkpoints written before the cell_order, bed_damping_mass and steady_max_blocks settings
// existed ran with the Morton order, m_eff = m against the bed and an unwidened stationarity fit:
// loaded, their settings say so, while a newer checkpoint's own choices are kept as they were.
TEST(Checkpoint, AnOlderCheckpointKeepsTheCellOrderBedDampingAndStationarityFitItRanWith) {
  Checkpoint c;
  c.configToml = "# Effective configuration of this run\nn = 300  # spheres\nskin = 0.1  # d\n";
  c.state = test::densePile().exportState();
  const fs::path file = scratch("old-order.chk");
  writeCheckpoint(file.string(), c);
  Settings old;
  old.loadTomlText(readCheckpoint(file.string()).configToml, file.string());
  EXPECT_EQ(old.text("cell_order"), "morton");
  EXPECT_EQ(old.text("bed_damping_mass"), "mobile");
  EXPECT_EQ(old.integer("n"), 300);
  const RunConfig oldRun = RunConfig::from(old);
  EXPECT_EQ(oldRun.sim.cellOrder, CellOrder::Morton);
  EXPECT_EQ(oldRun.sim.contact.bedInvMass, 0.0);
  EXPECT_EQ(oldRun.protocol.stationarity.maxBlocks, 0u) << "no widening of the stationarity fit";
  EXPECT_EQ(oldRun.protocol.steadyTest, SteadyTest::Trend) << "the trend test";

  c.configToml =
      "n = 300\ncell_order = \"rows\"\nbed_damping_mass = \"half\"\nsteady_max_blocks = 40\n"
      "steady_test = \"correlated\"\n";
  writeCheckpoint(file.string(), c);
  EXPECT_EQ(readCheckpoint(file.string()).configToml, c.configToml);
  Settings fresh;
  EXPECT_EQ(fresh.text("cell_order"), "rows") << "row order is the default of a new run";
  EXPECT_EQ(fresh.text("bed_damping_mass"), "half") << "the paper's m/2 is the default";
  EXPECT_EQ(fresh.integer("steady_max_blocks"), 0) << "widening is opt-in";
  EXPECT_EQ(fresh.text("steady_test"), "correlated") << "the correlated test is the default";
  EXPECT_EQ(RunConfig::from(fresh).sim.contact.bedInvMass, 1.0 / kMass);
}

// Files of older formats still load: version 3 and 2 (no pair forces of the last step; their
// protocol state's text is read by the protocol either way) and version 1 (also no analysis
// state). They are made here from a current file without pair forces by hand: drop the
// pair-force flag (and for version 1 the empty last record), set the version byte, recompute the
// FNV-1a checksum.
TEST(Checkpoint, AVersionOneFileStillLoads) {
  Checkpoint c;
  c.configToml = "n = 300\n";
  c.protocolState = "stage 1";
  c.state = test::densePile().exportState();
  ASSERT_EQ(c.state.pairFx.size(), c.state.list.i.size()) << "a stepped state has pair forces";
  for (auto* f : {&c.state.pairFx, &c.state.pairFy, &c.state.pairFz, &c.state.pairTx,
                  &c.state.pairTy, &c.state.pairTz})
    f->clear();
  const fs::path current = scratch("current.chk");
  writeCheckpoint(current.string(), c);
  std::ifstream in(current, std::ios::binary);
  std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(file.substr(0, 8), "CHUTECK4");
  std::uint64_t n = 0;
  std::memcpy(&n, file.data() + 8, 8);
  ASSERT_EQ(file.size(), 24 + n);
  std::string payload = file.substr(16, n);
  ASSERT_EQ(payload.substr(n - 9), std::string(9, '\0'))
      << "the last records: no pair forces, an empty text";
  const auto older = [&](char version, const std::string& p) {
    std::uint64_t hash = 1469598103934665603ULL;
    for (unsigned char ch : p)
      hash = (hash ^ ch) * 1099511628211ULL;
    const std::uint64_t m = p.size();
    std::string f = std::string("CHUTECK") + version;
    f.append(reinterpret_cast<const char*>(&m), 8);
    f += p;
    f.append(reinterpret_cast<const char*>(&hash), 8);
    const fs::path path = scratch(std::string("v") + version + ".chk");
    std::ofstream(path, std::ios::binary) << f;
    return path;
  };
  payload.erase(n - 9, 1); // the pair-force flag
  for (const char v : {'2', '3'})
    EXPECT_EQ(readCheckpoint(older(v, payload).string()).protocolState, "stage 1") << v;
  payload.resize(payload.size() - 8);
  const fs::path old = older('1', payload);

  // A newer chute's file is refused by its version.
  std::string newer = file;
  newer[7] = '5';
  std::ofstream(scratch("v5.chk"), std::ios::binary) << newer;
  try {
    readCheckpoint(scratch("v5.chk").string());
    ADD_FAILURE() << "a version-5 file was read";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("this chute reads versions 1 to 4"), std::string::npos)
        << e.what();
  }

  const Checkpoint back = readCheckpoint(old.string());
  EXPECT_EQ(back.protocolState, "stage 1");
  EXPECT_TRUE(back.analysisState.empty());
  Simulation a(test::densePile().params(), back.state);
  Simulation b(test::densePile().params(), c.state);
  a.run(200);
  b.run(200);
  expectIdentical(a, b);
}

// A restored state carries each pair's force of its last step: the contacts an analysis sees
// before the state steps (the static pile measured at once after a resume) are the exporting
// run's, bit for bit.
TEST(Checkpoint, ARestoredStateHasThePairForcesOfItsLastStep) {
  const Simulation& pile = test::densePile();
  Checkpoint c;
  c.state = pile.exportState();
  const fs::path file = scratch("forces.chk");
  writeCheckpoint(file.string(), c);
  const Simulation restored(pile.params(), readCheckpoint(file.string()).state);
  const PairForceArrays& a = pile.pairForces();
  const PairForceArrays& b = restored.pairForces();
  EXPECT_EQ(b.touchingPairs, a.touchingPairs);
  ASSERT_GT(a.touchingPairs, 300u);
  std::size_t compared = 0;
  for (std::size_t k = 0; k < pile.pairs().size(); ++k) {
    if (pile.history().touching[k] == 0.0)
      continue;
    ++compared;
    for (auto m : {&PairForceArrays::fx, &PairForceArrays::fy, &PairForceArrays::fz,
                   &PairForceArrays::tx, &PairForceArrays::ty, &PairForceArrays::tz})
      ASSERT_EQ((a.*m)[a.position[k]], (b.*m)[b.position[k]]) << "pair " << k;
  }
  EXPECT_EQ(compared, a.touchingPairs);
}

TEST(Checkpoint, DamagedFilesAreRefusedNamingTheFile) {
  Simulation sim(test::densePile().params(), test::densePile().particles());
  Checkpoint c;
  c.state = sim.exportState();
  const fs::path good = scratch("good.chk");
  writeCheckpoint(good.string(), c);
  std::string bytes;
  {
    std::ifstream in(good, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto expectRefused = [&](const std::string& name, const std::string& content,
                           const std::string& why) {
    const fs::path f = scratch(name);
    std::ofstream(f, std::ios::binary) << content;
    try {
      readCheckpoint(f.string());
      ADD_FAILURE() << name << " was accepted";
    } catch (const std::runtime_error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(f.string()), std::string::npos) << msg;
      EXPECT_NE(msg.find(why), std::string::npos) << msg;
    }
  };
  expectRefused("truncated.chk", bytes.substr(0, bytes.size() / 2), "truncated");
  std::string flipped = bytes;
  flipped[bytes.size() / 3] ^= 0x10;
  expectRefused("flipped.chk", flipped, "checksum");
  expectRefused("text.chk", "hello, I am not a checkpoint at all", "not a chute checkpoint");
  std::string future = bytes;
  future[7] = '9';
  expectRefused("future.chk", future, "version");
  EXPECT_THROW(readCheckpoint(scratch("absent.chk").string()), std::runtime_error);
}

TEST(Checkpoint, AnInterruptedWriteLeavesThePreviousCheckpointIntact) {
  Simulation sim(test::densePile().params(), test::densePile().particles());
  Checkpoint c;
  c.state = sim.exportState();
  const fs::path file = scratch("atomic.chk");
  writeCheckpoint(file.string(), c);
  // A kill during the next write leaves at most a partial temporary file beside it.
  std::ofstream(file.string() + ".tmp", std::ios::binary) << "CHUTECK1 partial";
  const Checkpoint back = readCheckpoint(file.string());
  EXPECT_EQ(back.state.particles.size(), sim.particles().size());
  EXPECT_EQ(back.state.step, sim.stepCount());
}
