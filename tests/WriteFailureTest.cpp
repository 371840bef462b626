// Faults while writing: a full disk (here a file-size limit, which fails writes as a full disk
// does) stops a run with one line naming the file, leaves the last whole checkpoint, and
// `chute resume` then continues bit for bit; a folder that cannot be written is refused before
// any stepping; an atomic write that fails leaves the old file and no temporary behind.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <sstream>

#include <sys/resource.h>

#include "ScratchFiles.hpp"
#include "io/AtomicFile.hpp"
#include "io/Checkpoint.hpp"

namespace fs = std::filesystem;

namespace {
using chute::test::runChute;
using chute::test::slurp;
using chute::test::succeeded;
using chute::test::thermoWithoutRate;

fs::path scratch(const std::string& name) {
  return chute::test::freshPath("chute_writefail_", name);
}

// A run whose dump outgrows a 300 kB file limit about halfway (some 45 kB a frame), while its
// checkpoints (about 110 kB) still fit.
const std::string kArgs = "--quiet --no-plots --set n=400 --set lx=5 --set ly=5 --set time=6 "
                          "--set checkpoint_every=0.5 --set dump_every=0.5 --set analyze_every=0";
// SIGXFSZ ignored, so that a write past the limit fails with EFBIG instead of killing chute:
// what the program then sees is what it sees of a full disk (ENOSPC), a failed write.
std::string fileLimit(int kilobytes) {
  return "trap '' XFSZ; ulimit -f " + std::to_string(kilobytes) + "; ";
}

} // namespace

TEST(WriteFailure, AFullDiskStopsARunInOneLineAndResumeContinuesBitForBit) {
  const fs::path whole = scratch("whole"), cut = scratch("cut");
  ASSERT_TRUE(succeeded(runChute("run " + kArgs + " --out " + whole.string())));

  const auto failed = runChute("run " + kArgs + " --out " + cut.string(), 2, fileLimit(300));
  chute::test::expectOneLineError(failed, (cut / "dump.lammpstrj").string());
  EXPECT_NE(failed.err.find("write failed (File too large)"), std::string::npos) << failed.err;
  ASSERT_TRUE(fs::exists(cut / "checkpoint.chk"));
  EXPECT_NO_THROW(chute::readCheckpoint((cut / "checkpoint.chk").string()))
      << "the last checkpoint must be whole";
  EXPECT_FALSE(fs::exists(cut / "final.data")) << "the run stopped before its end";

  // Space is back: the run goes on from its last checkpoint to the uninterrupted run's bytes.
  ASSERT_TRUE(succeeded(runChute("resume --quiet --no-plots " + cut.string())));
  EXPECT_EQ(slurp(cut / "final.data"), slurp(whole / "final.data"));
  EXPECT_EQ(slurp(cut / "dump.lammpstrj"), slurp(whole / "dump.lammpstrj"));
  EXPECT_EQ(thermoWithoutRate(cut / "thermo.csv"), thermoWithoutRate(whole / "thermo.csv"));
}

TEST(WriteFailure, AFolderThatCannotBeWrittenIsRefusedBeforeAnyStepping) {
  const fs::path out = scratch("full");
  // 2 kB: less than the run's config.toml (4.4 kB), its first file, and more than the OpenMP
  // runtime's own registration file in /dev/shm, which it cannot start without.
  const auto r = runChute("run " + kArgs + " --out " + out.string(), 2, fileLimit(2));
  chute::test::expectOneLineError(r, (out / "config.toml").string());
  EXPECT_FALSE(fs::exists(out / "thermo.csv")) << "nothing may be stepped";
  EXPECT_FALSE(fs::exists(out / "config.toml.tmp")) << "no half-written temporary is left";
}

TEST(WriteFailure, AFailedAtomicWriteLeavesTheOldFileAndNoTemporary) {
  const fs::path file = scratch("atomic") / "state.txt";
  fs::create_directories(file.parent_path());
  chute::writeFileAtomically(file.string(), [](std::ostream& o) { o << "the old state\n"; });

  // The limit and the ignored signal for this process only while the write runs.
  rlimit before{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &before), 0);
  auto* const oldHandler = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = before;
  small.rlim_cur = 4096;
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string message;
  try {
    chute::writeFileAtomically(file.string(),
                               [](std::ostream& o) { o << std::string(1 << 20, 'x'); });
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  setrlimit(RLIMIT_FSIZE, &before);
  std::signal(SIGXFSZ, oldHandler);

  EXPECT_NE(message.find(file.string() + ": write failed"), std::string::npos) << message;
  EXPECT_EQ(slurp(file), "the old state\n");
  EXPECT_FALSE(fs::exists(file.string() + ".tmp"));
}
