// `chute sweep --quick` exactly as a user or CI runs it (N = 2000): every stage of the protocol,
// the paper's figures drawn, and `tools/chute-tools compare-paper` on the result.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "ScratchFiles.hpp"

namespace fs = std::filesystem;
using chute::test::freshPath;
using chute::test::slurp;

namespace {
// The data rows of sweep.csv as maps from column name to text.
std::vector<std::map<std::string, std::string>> sweepRows(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> names;
  std::vector<std::map<std::string, std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#')
      continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');)
      cells.push_back(cell);
    if (names.empty()) {
      names = cells;
      continue;
    }
    std::map<std::string, std::string> row;
    for (std::size_t k = 0; k < names.size() && k < cells.size(); ++k)
      row[names[k]] = cells[k];
    rows.push_back(row);
  }
  return rows;
}

double num(const std::map<std::string, std::string>& row, const std::string& key) {
  return std::stod(row.at(key));
}
} // namespace

TEST(QuickSweep, RunsEveryStageDrawsTheFiguresAndComparesWithThePaper) {
  const fs::path out = freshPath("chute_quick_", "sweep");
  const std::string cmd = std::string("OMP_NUM_THREADS=2 ") + CHUTE_BINARY +
                          " sweep --quick --quiet --out " + out.string() + " > " +
                          (out.string() + ".log") + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(out.string() + ".log");
  const std::string log = slurp(out.string() + ".log");
  // The warnings tolerated: an unsteady angle (another build's trajectory may not pass the quick
  // wait; see below) and a pile whose configurations creep above the quick rest_ke, 1e-6 (the
  // rows are held to 1e-5 below). A pile that did not relax, or no angle of repose, fails.
  std::istringstream lines(log);
  for (std::string line; std::getline(lines, line);)
    if (line.find("warning:") != std::string::npos)
      EXPECT_TRUE(line.find("never became steady") != std::string::npos ||
                  line.find("something in it still moves") != std::string::npos)
          << line;

  // 24 and 22 deg flow, 10 deg stops, the pile at rest at 0, then the stiff point at 22.
  const auto rows = sweepRows(out / "sweep.csv");
  ASSERT_EQ(rows.size(), 5u) << slurp(out / "sweep.csv");
  const char* states[] = {"flowing", "flowing", "stopped", "static", "flowing"};
  // The stiff point is at the lowest listed angle that flowed steadily (with both unsteady there
  // is none, and the five rows above fail).
  const double stiffAt = rows[1].at("state") == "unsteady" ? 24 : 22;
  const double angles[] = {24, 22, 10, 0, stiffAt};
  for (std::size_t k = 0; k < rows.size(); ++k) {
    SCOPED_TRACE(k);
    EXPECT_EQ(num(rows[k], "theta"), angles[k]);
    const std::string state = rows[k].at("state");
    // A flow not steady within the quick wait ends as an unsteady row (its last block, no
    // average): the stage ran.
    EXPECT_TRUE(state == states[k] || (std::string(states[k]) == "flowing" && state == "unsteady"))
        << state;
  }
  EXPECT_EQ(num(rows[4], "kn"), 2e7);
  // An unsteady row (another build's trajectory may not pass the quick wait) has no average, so
  // the checks of an average apply to the steady ones.
  const auto steady = [&](std::size_t k) { return rows[k].at("state") == "flowing"; };
  if (steady(0))
    EXPECT_EQ(num(rows[0], "configurations"), 10) << "average_time 2 tau, one every 0.2";
  EXPECT_EQ(num(rows[3], "configurations"), 2);
  // Relaxed below rest_ke (1e-6 at this scale); the row is the mean of the configurations
  // measured after that, 0.5 tau apart, whose KE may creep a little above it.
  EXPECT_LT(num(rows[2], "ke"), 1e-5);
  EXPECT_LT(num(rows[3], "ke"), 1e-5);
  EXPECT_LT(num(rows[3], "t_wait"), 30) << "relaxed before max_relax";
  // The paper's picture, which already shows at this scale: fewer than 4 contacts per sphere and
  // s_c < 6 in flow, more than 4 and s_c > 6 at rest, and almost no sliding contacts at rest.
  for (const std::size_t k : {0u, 1u}) {
    if (!steady(k))
      continue;
    EXPECT_LT(num(rows[k], "z_c"), 4.0);
    EXPECT_LT(num(rows[k], "s_c"), 6.0);
  }
  for (const std::size_t k : {2u, 3u}) {
    EXPECT_GT(num(rows[k], "z_c"), 4.0);
    EXPECT_GT(num(rows[k], "s_c"), 6.0);
    EXPECT_LT(num(rows[k], "n_c"), 0.05);
  }

  const std::string summary = slurp(out / "summary.json");
  EXPECT_NE(summary.find("\"theta_r_last_flowing_deg\": 22.0"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"theta_r_first_stopped_deg\": 10.0"), std::string::npos) << summary;

  // Figures 1-5, each a PNG image of some substance.
  for (const char* fig :
       {"fig1_phi_ke.png", "fig2_pf.png", "fig3_gr.png", "fig4_zc_nc_sc.png", "fig5_pzeta.png"}) {
    ASSERT_TRUE(fs::exists(out / fig)) << fig;
    EXPECT_GT(fs::file_size(out / fig), 10000u) << fig;
    EXPECT_EQ(slurp(out / fig).substr(1, 3), "PNG") << fig;
  }

  const fs::path table = out.string() + ".compare.md";
  ASSERT_EQ(
      std::system((std::string("/usr/bin/python3 ") + CHUTE_SOURCE_DIR +
                   "/tools/chute-tools compare-paper " + out.string() + " > " + table.string())
                      .c_str()),
      0);
  const std::string md = slurp(table);
  EXPECT_NE(md.find("| angle of repose θ_r |"), std::string::npos) << md;
  EXPECT_NE(md.find("| static φ at θ = 0 |"), std::string::npos) << md;
}
