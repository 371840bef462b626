// tools/compare-paper.py on a hand-made sweep folder whose verdicts and stepping time are known.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "ScratchFiles.hpp"

using namespace chute::test;
namespace fs = std::filesystem;

namespace {
// Runs the script on `run`; the exit code, and stdout followed by stderr in `output`.
int compare(const fs::path& run, std::string& output) {
  const fs::path out = freshPath("chute_compare_", "out.txt");
  const std::string cmd = std::string("/usr/bin/python3 ") + CHUTE_SOURCE_DIR +
                          "/tools/compare-paper.py " + run.string() + " > " + out.string() +
                          " 2>&1";
  const int status = std::system(cmd.c_str());
  output = slurp(out);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The line of the table that starts with `quantity`.
std::string rowOf(const std::string& output, const std::string& quantity) {
  const auto at = output.find("| " + quantity + " |");
  return at == std::string::npos ? "" : output.substr(at, output.find('\n', at) - at);
}
} // namespace

TEST(ComparePaper, SaysWhereASweepAgreesWithThePaperAndSumsItsSteppingTime) {
  const fs::path run = freshPath("chute_compare_", "run");
  // Flowing at 21 and 20 degrees with the paper's trends, stopped at 19, static at 0 with
  // phi 0.595 +- 0.001 (within 0.005 + 0.001 of 0.599), and a stiff point at 20 whose s_c is
  // not lower than the soft one's (so that row must say no).
  writeText(run / "sweep.csv",
            "# comment line\n"
            "theta,state,t_wait,ke,ke_err,phi,phi_err,configurations,z_c,z_c_err,n_c,n_c_err,s_c,"
            "s_c_err,kn\n"
            "21,flowing,300,20,1,0.57,0.001,1000,3.0,0.1,0.3,0.01,4.05,0.1,200000\n"
            "20,flowing,300,10,1,0.58,0.001,1000,3.5,0.1,0.2,0.01,4.9,0.1,200000\n"
            "19,stopped,100,1e-9,0,0.59,0.0001,5,4.6,0,0.01,0,6.9,0,200000\n"
            "0,static,50,1e-9,0,0.595,0.001,5,4.7,0,0.005,0,7.0,0,200000\n"
            "20,flowing,300,12,1,0.575,0.001,1000,3.2,0.1,0.1,0.01,5.0,0.1,20000000\n");
  writeText(run / "summary.json", R"({"kn": 200000.0, "theta_r_first_stopped_deg": 19.0,
                                  "theta_r_last_flowing_deg": 20.0, "threads": 2})");
  // 3600 s of stepping in the sweep (two rows of 1000 steps at 1000 steps/s, then 3598000 steps
  // at 1000 steps/s) and 0.5 h in the stiff folder; the first row of each file has no interval.
  writeText(run / "thermo.csv", "step,steps_per_s\n0,0\n1000,1000\n2000,1000\n3600000,1000\n");
  writeText(run / "angle_20.00_stiff" / "thermo.csv", "step,steps_per_s\n10,0\n1800010,1000\n");
  // The paper's Fig. 1 KE is bulk-averaged: each flowing angle's analysis has it.
  writeText(run / "angle_21.00_flowing" / "analysis.json",
            R"({"ke_trans_per_sphere_mgd_bulk": {"value": 19.5, "error": 0.5}})");
  writeText(run / "angle_20.00_flowing" / "analysis.json",
            R"({"ke_trans_per_sphere_mgd_bulk": {"value": 9.5, "error": 0.5}})");

  std::string out;
  ASSERT_EQ(compare(run, out), 0) << out;
  EXPECT_NE(rowOf(out, "angle of repose θ_r").find("and 20° (flowing) | yes |"), std::string::npos)
      << out;
  EXPECT_EQ(out.find("change across each average"), std::string::npos) << "no drift columns";
  EXPECT_NE(rowOf(out, "static φ at θ = 0").find("0.5950 ± 0.0010 | yes"), std::string::npos);
  EXPECT_NE(rowOf(out, "flowing φ as θ falls").find("| yes |"), std::string::npos);
  EXPECT_NE(rowOf(out, "flowing KE as θ falls").find("19.500, 9.500 (bulk) | yes |"),
            std::string::npos)
      << out;
  EXPECT_NE(rowOf(out, "flowing z_c").find("3.000, 3.500 | yes"), std::string::npos);
  EXPECT_NE(rowOf(out, "s_c at rest").find("6.900, 7.000 | yes"), std::string::npos);
  EXPECT_NE(rowOf(out, "k_n = 2e+07 at 20° (Fig. 4 *)").find("| no |"), std::string::npos)
      << "s_c 5.0 is above the soft 4.9";
  EXPECT_NE(out.find(": 1.50 h;"), std::string::npos) << out;

  // A sweep.csv with the drift columns, 20 degrees unsteady (the last angle still moving), and a
  // static pile of one configuration.
  const std::string table = slurp(run / "sweep.csv");
  writeText(
      run / "sweep.csv",
      "theta,state,t_wait,ke,ke_err,phi,phi_err,configurations,z_c,z_c_err,n_c,n_c_err,s_c,"
      "s_c_err,kn,ke_drift,phi_drift\n"
      "21,flowing,300,20,1,0.57,0.001,1000,3.0,0.1,0.3,0.01,4.05,0.1,200000,-0.034,0.0012\n"
      "20,unsteady,2000,10,0,0.58,0,0,nan,nan,nan,nan,nan,nan,200000,nan,nan\n"
      "19,stopped,100,1e-9,0,0.59,0.0001,5,4.6,0,0.01,0,6.9,0,200000,nan,nan\n"
      "0,static,50,1e-9,nan,0.595,nan,1,4.7,0,0.005,0,7.0,0,200000,nan,nan\n"
      "20,flowing,300,12,1,0.575,0.001,1000,3.2,0.1,0.1,0.01,5.0,0.1,20000000,0.021,-0.0004\n");
  ASSERT_EQ(compare(run, out), 0) << out;
  EXPECT_NE(rowOf(out, "angle of repose θ_r").find("and 20° (unsteady)"), std::string::npos) << out;
  EXPECT_NE(rowOf(out, "static φ at θ = 0").find("| yes |"), std::string::npos)
      << "one configuration: no error, judged by the paper's band alone\n"
      << out;
  EXPECT_NE(out.find("(ke_drift, phi_drift): 21° KE -3.4%, φ +0.0012; 20° (k_n 2e+07) KE +2.1%, "
                     "φ -0.0004\n"),
            std::string::npos)
      << out;

  // The stiff point never became steady: no z_c or s_c to judge, but its touching pairs over the
  // last 200 tau (1000 at t = 300, 600 at 400..600: mean 600) compare with the soft angle's last
  // 200 tau at 20 degrees (800 at 150..300; the 21-degree rows and those before t = 100 are out).
  const std::string stiffAveraged = "20,flowing,300,12,1,0.575,0.001,1000,3.2,0.1,0.1,0.01,5.0,0.1";
  std::string unsteady = slurp(run / "sweep.csv");
  unsteady.replace(unsteady.find(stiffAveraged), stiffAveraged.size(),
                   "20,unsteady,2000,12,0,0.575,0,0,nan,nan,nan,nan,nan,nan");
  writeText(run / "sweep.csv", unsteady);
  const std::string thermo = slurp(run / "thermo.csv");
  writeText(run / "thermo.csv", "step,t,theta,contacts,steps_per_s\n"
                                "0,0,21,9000,0\n1,50,20,2000,1000\n2,150,20,800,1000\n"
                                "3,300,20,800,1000\n4,310,21,5000,1000\n");
  writeText(run / "angle_20.00_stiff" / "thermo.csv",
            "step,t,theta,contacts,steps_per_s\n10,300,20,1000,0\n20,400,20,600,1000\n"
            "30,500,20,600,1000\n40,600,20,600,1000\n");
  ASSERT_EQ(compare(run, out), 0) << out;
  EXPECT_NE(rowOf(out, "k_n = 2e+07 at 20° (Fig. 4 *)")
                .find("unsteady after 2000 τ: no average (last block KE 12, φ 0.5750) | not "
                      "measured |"),
            std::string::npos)
      << out;
  EXPECT_NE(rowOf(out, "touching pairs at k_n = 2e+07, 20° (last 200 τ)")
                .find("| 600 against 800 (-25%); the stiff point unsteady | yes |"),
            std::string::npos)
      << out;
  // More pairs is a no; the finished folder is read before a stale running one; a line half
  // written by a run still going is passed over.
  writeText(run / "angle_20.00_stiff" / "thermo.csv",
            "step,t,theta,contacts,steps_per_s\n10,300,20,900,0\n20,400,20,900,1000\n30,4");
  writeText(run / "angle_20.00_stiff-running" / "thermo.csv",
            "step,t,theta,contacts,steps_per_s\n10,300,20,100,0\n");
  ASSERT_EQ(compare(run, out), 0) << out;
  EXPECT_NE(rowOf(out, "touching pairs at k_n = 2e+07, 20° (last 200 τ)")
                .find("| 900 against 800 (+12%); the stiff point unsteady | no |"),
            std::string::npos)
      << out;
  // While it runs, the running folder is the one there is.
  fs::rename(run / "angle_20.00_stiff", run / "angle_20.00_stiff.done");
  ASSERT_EQ(compare(run, out), 0) << out;
  EXPECT_NE(rowOf(out, "touching pairs at k_n = 2e+07, 20° (last 200 τ)").find("| 100 against 800"),
            std::string::npos)
      << out;
  fs::remove_all(run / "angle_20.00_stiff-running");
  fs::rename(run / "angle_20.00_stiff.done", run / "angle_20.00_stiff");
  // A table without a theta column cannot say which rows are the soft angle's: no row.
  writeText(run / "thermo.csv", "step,t,contacts,steps_per_s\n0,0,9000,0\n1,50,2000,1000\n");
  ASSERT_EQ(compare(run, out), 0) << out;
  EXPECT_EQ(out.find("touching pairs"), std::string::npos) << out;
  // A stiff point that stopped has its averages, so it is judged.
  std::string stopped = slurp(run / "sweep.csv");
  const std::string unsteadyRow = "20,unsteady,2000,12,0,0.575,0,0,nan,nan,nan,nan,nan,nan";
  stopped.replace(stopped.find(unsteadyRow), unsteadyRow.size(),
                  "21,stopped,2000,1e-9,0,0.575,0,5,5.1,0,0.0,0,7.6,0");
  writeText(run / "sweep.csv", stopped);
  ASSERT_EQ(compare(run, out), 0) << out;
  EXPECT_NE(rowOf(out, "k_n = 2e+07 at 21° (Fig. 4 *)")
                .find("z_c 5.100, s_c 7.600 against 3.000, 4.050 | no |"),
            std::string::npos)
      << out;
  writeText(run / "thermo.csv", thermo);
  writeText(run / "angle_20.00_stiff" / "thermo.csv", "step,steps_per_s\n10,0\n1800010,1000\n");
  writeText(run / "sweep.csv", table);

  // A sweep whose thermo table is gone: one line naming the folder, non-zero exit.
  fs::rename(run / "thermo.csv", run / "thermo.moved");
  EXPECT_NE(compare(run, out), 0);
  EXPECT_NE(out.find(run.string() + ": thermo table unreadable"), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  fs::rename(run / "thermo.moved", run / "thermo.csv");

  // Static phi 0.610 is off the paper's by more than the errors.
  writeText(run / "sweep.csv",
            slurp(run / "sweep.csv")
                .replace(slurp(run / "sweep.csv").find("0,static,50,1e-9,0,0.595"), 24,
                         "0,static,50,1e-9,0,0.610"));
  ASSERT_EQ(compare(run, out), 0) << out;
  EXPECT_NE(rowOf(out, "static φ at θ = 0").find("| no |"), std::string::npos) << out;

  // Branches that disagree (stopped at 20, flowing at 19) bracket nothing.
  const std::string summary = slurp(run / "summary.json");
  writeText(run / "summary.json", R"({"kn": 200000.0, "theta_r_first_stopped_deg": 20.0,
                                      "theta_r_last_flowing_deg": 19.0, "threads": 2})");
  ASSERT_EQ(compare(run, out), 0) << out;
  EXPECT_NE(rowOf(out, "angle of repose θ_r")
                .find("no single bracket: stopped at 20°, yet moving at 19° | no |"),
            std::string::npos)
      << out;
  writeText(run / "summary.json", summary);

  // A folder without a sweep: one line naming the folder, non-zero exit.
  const fs::path empty = freshPath("chute_compare_", "empty");
  fs::create_directories(empty);
  EXPECT_NE(compare(empty, out), 0);
  EXPECT_NE(out.find(empty.string()), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
}
