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
      "n = 300\ncell_order = \"rows\"\nbed_damping_mass = \"half\"\nsteady_max_blocks = 40\n";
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

  c.configToml =
      "n = 300\ncell_order = \"rows\"\nbed_damping_mass = \"half\"\nsteady_max_blocks = 40\n";
  writeCheckpoint(file.string(), c);
  EXPECT_EQ(readCheckpoint(file.string()).configToml, c.configToml);
  Settings fresh;
  EXPECT_EQ(fresh.text("cell_order"), "rows") << "row order is the default of a new run";
  EXPECT_EQ(fresh.text("bed_damping_mass"), "half") << "the paper's m/2 is the default";
  EXPECT_EQ(fresh.integer("steady_max_blocks"), 0) << "widening is opt-in";
  EXPECT_EQ(RunConfig::from(fresh).sim.contact.bedInvMass, 1.0 / kMass);
}

// Checkpoints written before the analysis state existed (format version 1: the same payload
// without its last record) still load, with no analysis state. The version-1 file is made here
// from a current one by hand: drop the empty last record, set the version byte, recompute
// the FNV-1a checksum.
TEST(Checkpoint, AVersionOneFileStillLoads) {
  Checkpoint c;
  c.configToml = "n = 300\n";
  c.protocolState = "stage 1";
  c.state = test::densePile().exportState();
  const fs::path current = scratch("current.chk");
  writeCheckpoint(current.string(), c);
  std::ifstream in(current, std::ios::binary);
  std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_EQ(file.substr(0, 8), "CHUTECK3");
  // Version 2 differs only in the protocol state's text, which the protocol reads either way.
  std::string v2 = file;
  v2[7] = '2';
  std::ofstream(scratch("v2.chk"), std::ios::binary) << v2;
  EXPECT_EQ(readCheckpoint(scratch("v2.chk").string()).protocolState, "stage 1");
  std::uint64_t n = 0;
  std::memcpy(&n, file.data() + 8, 8);
  ASSERT_EQ(file.size(), 24 + n);
  std::string payload = file.substr(16, n);
  ASSERT_EQ(payload.substr(n - 8), std::string(8, '\0')) << "the last record: an empty text";
  payload.resize(n - 8);
  std::uint64_t hash = 1469598103934665603ULL;
  for (unsigned char ch : payload)
    hash = (hash ^ ch) * 1099511628211ULL;
  const std::uint64_t m = payload.size();
  std::string v1 = "CHUTECK1";
  v1.append(reinterpret_cast<const char*>(&m), 8);
  v1 += payload;
  v1.append(reinterpret_cast<const char*>(&hash), 8);
  const fs::path old = scratch("v1.chk");
  std::ofstream(old, std::ios::binary) << v1;

  const Checkpoint back = readCheckpoint(old.string());
  EXPECT_EQ(back.protocolState, "stage 1");
  EXPECT_TRUE(back.analysisState.empty());
  Simulation a(test::densePile().params(), back.state);
  Simulation b(test::densePile().params(), c.state);
  a.run(200);
  b.run(200);
  expectIdentical(a, b);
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
