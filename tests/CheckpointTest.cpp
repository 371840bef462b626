// Exact checkpoints: a restored simulation continues bit for bit, and damaged files are refused
// with a message naming the file.
#include <gtest/gtest.h>

#include <filesystem>

#include <unistd.h>
#include <fstream>

#include "TestSystems.hpp"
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
  c.configToml = "n = 300\n";
  c.protocolState = "stage=2";
  c.thermoBytes = 1234;
  c.state = reference.exportState();
  const fs::path file = scratch("ok.chk");
  writeCheckpoint(file.string(), c);
  reference.run(1500);

  const Checkpoint back = readCheckpoint(file.string());
  EXPECT_EQ(back.configToml, c.configToml);
  EXPECT_EQ(back.protocolState, "stage=2");
  EXPECT_EQ(back.thermoBytes, 1234u);
  Simulation resumed(test::densePile().params(), back.state);
  resumed.run(1500);
  EXPECT_GT(resumed.rebuildCount(), back.state.rebuilds) << "the continuation must cross rebuilds";
  expectIdentical(reference, resumed);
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
