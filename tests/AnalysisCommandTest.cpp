// The analysis as a user runs it: sampling during `chute run` (which must not change the run)
// and `chute analyze RUN_DIR` afterwards, with one-line errors for bad run folders.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

#include <nlohmann/json.hpp>

#include "ScratchFiles.hpp"
#include "io/LammpsData.hpp"

namespace fs = std::filesystem;

namespace {
using chute::test::slurp;
fs::path scratch(const std::string& name) {
  return chute::test::freshPath("chute_analyze_", name);
}

using Result = chute::test::ChuteResult;
Result runChute(const std::string& args) {
  return chute::test::runChute(args, 1);
}

const char* kSmall =
    "--quiet --no-plots --set analyze_from=0 --set n=200 --set lx=5 --set ly=5 --set time=0.4 "
    "--set dump_every=0.2";

using chute::test::expectOneLineError;

// A run folder sampled every 0.1 tau, made once for the tests below.
const fs::path& sampledRun() {
  static const fs::path dir = [] {
    const fs::path d = scratch("sampled");
    const Result r =
        runChute(std::string("run ") + kSmall + " --set analyze_every=0.1 --out " + d.string());
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return d;
  }();
  return dir;
}
} // namespace

TEST(AnalysisCommand, SamplingDuringARunDoesNotChangeTheRun) {
  const fs::path plain = scratch("plain");
  const Result r =
      runChute(std::string("run ") + kSmall + " --set analyze_every=0 --out " + plain.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_FALSE(fs::exists(plain / "dump.contacts"));
  EXPECT_FALSE(fs::exists(plain / "analysis.json"));
  const fs::path& sampled = sampledRun();
  // final.data holds every position, velocity and spin at 17 digits.
  EXPECT_EQ(slurp(plain / "final.data"), slurp(sampled / "final.data"));
  const std::string thermoA = slurp(plain / "thermo.csv"), thermoB = slurp(sampled / "thermo.csv");
  // The last column is the measured speed; everything else must agree.
  auto strip = [](const std::string& t) {
    std::string out;
    std::istringstream in(t);
    for (std::string line; std::getline(in, line);)
      out += line.substr(0, line.rfind(',')) + "\n";
    return out;
  };
  EXPECT_EQ(strip(thermoA), strip(thermoB));
}

TEST(AnalysisCommand, RunWritesAnalysisAndAnalyzeReadsTheSameFramesBack) {
  const fs::path& run = sampledRun();
  for (const char* f : {"dump.contacts", "analysis.json", "pf_linear.csv", "pf_log.csv",
                        "pzeta.csv", "gr.csv", "sq.csv", "profile_phi.csv", "profile_velocity.csv",
                        "profile_temperature.csv", "profile_stress.csv", "profile_fabric.csv"})
    EXPECT_TRUE(fs::exists(run / f)) << f;
  const auto inRun = nlohmann::json::parse(slurp(run / "analysis.json"));
  EXPECT_EQ(inRun["frames"], 4) << "t = 0.1, 0.2, 0.3, 0.4";
  const std::string summary = slurp(run / "summary.json");

  const Result r = runChute("analyze --no-plots " + run.string());
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("z_c"), std::string::npos) << r.out;
  const auto post = nlohmann::json::parse(slurp(run / "analysis.json"));
  EXPECT_EQ(post["frames"], 4);
  // The dumps keep 9-10 digits of what the run analysed in memory.
  for (const char* k : {"phi_bulk", "z_c", "z_c_all", "n_c", "s_c"})
    EXPECT_NEAR(post[k]["value"].get<double>(), inRun[k]["value"].get<double>(),
                1e-6 * std::max(1.0, std::fabs(inRun[k]["value"].get<double>())))
        << k;
  EXPECT_EQ(slurp(run / "summary.json"), summary) << "summary.json is the run's";

  const Result late = runChute("analyze --no-plots --quiet --from 0.25 " + run.string());
  ASSERT_EQ(late.exitCode, 0) << late.err;
  EXPECT_EQ(nlohmann::json::parse(slurp(run / "analysis.json"))["frames"], 2);
}

TEST(AnalysisCommand, BadRunFoldersGiveOneLineErrorsAndKeepEarlierOutputs) {
  const fs::path missing = scratch("missing");
  expectOneLineError(runChute("analyze " + missing.string()), missing.string());

  // A copy of the sampled run with its contact dump cut short.
  const fs::path cut = scratch("cut");
  fs::copy(sampledRun(), cut);
  const std::string before = slurp(cut / "analysis.json");
  const std::string gr = slurp(cut / "gr.csv");
  fs::resize_file(cut / "dump.contacts", fs::file_size(cut / "dump.contacts") - 200);
  expectOneLineError(runChute("analyze --no-plots " + cut.string()), "dump.contacts:");
  EXPECT_EQ(slurp(cut / "analysis.json"), before);
  EXPECT_EQ(slurp(cut / "gr.csv"), gr);

  // A corrupt particle dump names that file.
  const fs::path bad = scratch("bad");
  fs::copy(sampledRun(), bad);
  std::string text = slurp(bad / "dump.lammpstrj");
  const auto pos = text.rfind("ITEM: ATOMS");
  text[text.find('\n', pos) + 1] = '#';
  std::ofstream(bad / "dump.lammpstrj") << text;
  expectOneLineError(runChute("analyze --no-plots " + bad.string()), "dump.lammpstrj:");
  EXPECT_EQ(slurp(bad / "analysis.json"), before);

  // A negative block count is refused before anything is written.
  expectOneLineError(runChute("analyze --no-plots --blocks -3 " + cut.string()), "--blocks -3");
  EXPECT_EQ(slurp(cut / "analysis.json"), before);

  // A run without samples has no contact dump.
  const fs::path none = scratch("none");
  ASSERT_EQ(runChute(std::string("run ") + kSmall + " --set analyze_every=0 --out " + none.string())
                .exitCode,
            0);
  expectOneLineError(runChute("analyze --no-plots " + none.string()), "analyze_every");
}
