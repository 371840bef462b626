// Plotting as the app layer starts it: from a checkout moved to another path the figures are
// still drawn, and without matplotlib a run still finishes and says so in one line.
#include <gtest/gtest.h>

#include <filesystem>

#include "ScratchFiles.hpp"

namespace fs = std::filesystem;

namespace {
using chute::test::runChute;

const std::string kRun = "run --quiet --set n=200 --set lx=5 --set ly=5 --set time=0.3 "
                         "--set dump_every=0 --set analyze_every=0";

// A Python that cannot import matplotlib: Debian's, without its site packages (-S).
fs::path pythonWithoutMatplotlib(const fs::path& dir) {
  const fs::path p = dir / "python-without-site";
  fs::create_directories(dir);
  chute::test::writeText(p, "#!/bin/sh\nexec /usr/bin/python3 -S \"$@\"\n");
  fs::permissions(p, fs::perms::owner_all);
  return p;
}
} // namespace

TEST(Plotting, WithoutMatplotlibARunFinishesAndSaysSoInOneLine) {
  const fs::path dir = chute::test::freshPath("chute_plot_", "nompl");
  const fs::path python = pythonWithoutMatplotlib(dir);
  const auto r = runChute(kRun + " --out " + (dir / "run").string(), 2,
                          "CHUTE_PYTHON=" + python.string() + " ");
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "run" / "final.data")) << "the run's results are unaffected";
  EXPECT_FALSE(fs::exists(dir / "run" / "thermo.png"));
  EXPECT_NE(r.err.find("matplotlib not found"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

TEST(Plotting, AMovedCheckoutStillPlots) {
  // The binary and the tools, laid out as a checkout with its build folder, somewhere else.
  const fs::path moved = chute::test::freshPath("chute_plot_", "moved");
  fs::create_directories(moved / "build");
  fs::copy_file(CHUTE_BINARY, moved / "build" / "chute");
  fs::copy(fs::path(CHUTE_SOURCE_DIR) / "tools", moved / "tools", fs::copy_options::recursive);
  const std::string cmd = "cd " + moved.string() + " && CHUTE_PYTHON=/usr/bin/python3 " +
                          "OMP_NUM_THREADS=2 build/chute " + kRun + " --out run > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(fs::exists(moved / "run" / "thermo.png"));
}
