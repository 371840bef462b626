// tools/plot_sweep.py on a hand-made sweep folder: what each figure marks (the paper's captions of
// Figures 1-5), read back from the matplotlib figures themselves rather than from the images.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "ScratchFiles.hpp"

using namespace chute::test;
namespace fs = std::filesystem;

namespace {
// Runs plot_sweep.main() with Figure.savefig replaced by a recorder, and writes, per saved file,
// each axes' limits, the x of its data lines, its lines across the axes (axhline), its arrows
// (x, y, line style and the coordinates of x and y), its legend's entries and the x range of its
// insets.
const char* kProbe = R"(import json, math, os, sys
tools, run, out = sys.argv[1:4]
sys.path.insert(0, tools)
import matplotlib
matplotlib.use("Agg")
from matplotlib.figure import Figure
saved = {}
Figure.savefig = lambda self, path, **kw: saved.__setitem__(os.path.basename(path), self)
import plot_sweep
sys.argv = ["plot_sweep.py", run]
plot_sweep.main()
def finite(v):
    return [float(x) for x in v if math.isfinite(float(x))]
def facts(ax):
    data = [l for l in ax.get_lines() if l.get_transform() == ax.transData]
    across = [l for l in ax.get_lines() if l.get_transform() != ax.transData]
    return {"xlim": finite(ax.get_xlim()), "ylim": finite(ax.get_ylim()),
            "data_x": sorted(set(x for l in data for x in finite(l.get_xdata()))),
            "across": sorted(finite(l.get_ydata()[0] for l in across)),
            "arrows": [[float(t.xy[0]), float(t.xy[1]), t.arrowprops.get("linestyle", "-"),
                        list(t.xycoords) if isinstance(t.xycoords, tuple) else [t.xycoords]]
                       for t in ax.texts if getattr(t, "arrowprops", None)],
            "legend": [x.get_text() for x in ax.get_legend().get_texts()] if ax.get_legend() else [],
            "insets": [finite(c.get_xlim()) for c in ax.child_axes],
            "stars": [[finite(l.get_xdata()), str(l.get_markerfacecolor())]
                      for l in data if l.get_marker() == "*"]}
json.dump({name: [facts(ax) for ax in fig.axes] for name, fig in saved.items()}, open(out, "w"))
)";

bool near(double a, double b) {
  return std::fabs(a - b) < 1e-9;
}

// Whether `arrows` holds a dashed arrow at edge x (in axes fractions) pointing at value y (in
// data units).
bool hasDashedArrow(const nlohmann::json& arrows, double x, double y) {
  return std::any_of(arrows.begin(), arrows.end(), [&](const nlohmann::json& a) {
    return near(a[0].get<double>(), x) && near(a[1].get<double>(), y) && a[2] == "--" &&
           a[3] == nlohmann::json::parse(R"(["axes fraction", "data"])");
  });
}

// Whether any legend entry of these axes mentions the static pile.
bool mentionsStatic(const nlohmann::json& axes) {
  for (const auto& ax : axes)
    for (const auto& entry : ax["legend"])
      if (entry.get<std::string>().find("taken to 0") != std::string::npos) // not "isostatic"
        return true;
  return false;
}

// Whether any legend entry of these axes contains `text`.
bool mentions(const nlohmann::json& axes, const std::string& text) {
  for (const auto& ax : axes)
    for (const auto& entry : ax["legend"])
      if (entry.get<std::string>().find(text) != std::string::npos)
        return true;
  return false;
}

// plot_sweep.main() on `run`, with what each figure shows (kProbe).
nlohmann::json probeFigures(const fs::path& run) {
  const fs::path probe = freshPath("chute_plot_", "probe.py"), facts = run / "facts.json",
                 log = freshPath("chute_plot_", "log.txt");
  writeText(probe, kProbe);
  const std::string cmd = "/usr/bin/python3 " + probe.string() + " " + CHUTE_SOURCE_DIR +
                          "/tools " + run.string() + " " + facts.string() + " > " + log.string() +
                          " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << slurp(log);
  const auto js = nlohmann::json::parse(fs::exists(facts) ? slurp(facts) : "{}");
  for (const char* fig :
       {"fig1_phi_ke.png", "fig2_pf.png", "fig3_gr.png", "fig4_zc_nc_sc.png", "fig5_pzeta.png"})
    EXPECT_TRUE(js.contains(fig)) << fig << " not drawn: " << slurp(log);
  return js;
}
} // namespace

TEST(PlotSweep, FiguresMarkTheStaticPileTheIsostaticValuesAndTheInsetsAsThePaperDoes) {
  const fs::path run = freshPath("chute_plot_", "run");
  // Flowing at 21, unsteady at 20, stopped at 19, the static pile at 0, a stiff point at 21.
  writeText(run / "sweep.csv",
            "# comment line\n"
            "theta,state,t_wait,ke,ke_err,phi,phi_err,configurations,z_c,z_c_err,n_c,n_c_err,s_c,"
            "s_c_err,kn,ke_drift,phi_drift\n"
            "21,flowing,300,6,0.1,0.584,0.001,1000,3.75,0.01,0.35,0.001,4.97,0.01,200000,nan,nan\n"
            "20,unsteady,2000,0.3,nan,0.589,nan,0,nan,nan,nan,nan,nan,nan,200000,nan,nan\n"
            "19,stopped,63,1e-6,1e-7,0.592,1e-5,5,5.0,0,0.0,0,7.5,0,200000,nan,nan\n"
            "0,static,630,8e-9,4e-10,0.5945,1e-5,5,4.9,0,0.002,0,7.4,0,200000,nan,nan\n"
            "21,flowing,300,5,0.1,0.585,0.001,1000,3.6,0.01,0.3,0.001,4.8,0.01,20000000,nan,nan\n");
  for (const char* folder : {"angle_21.00_flowing", "angle_19.00_stopped", "angle_00.00_static"}) {
    writeText(run / folder / "pf_linear.csv",
              "# P(f)\nf_lo,f_hi,f,P,P_err\n0,1,0.5,0.9,0\n1,2,1.5,0.3,0\n"
              "2,3,2.5,0.05,0\n");
    writeText(run / folder / "gr.csv",
              "# g(r)\nr_lo,r_hi,r,g,g_err\n0.9,1.1,1,5,0\n1.1,1.9,1.5,0.8,0\n"
              "1.9,2.1,2,1.3,0\n2.1,3,2.5,1,0\n");
    writeText(run / folder / "pzeta.csv",
              "# P(zeta)\nzeta_lo,zeta_hi,zeta,P,P_err\n0,0.5,0.25,1.5,0\n"
              "0.5,1,0.75,0.5,0\n");
  }
  writeText(run / "angle_21.00_flowing" / "analysis.json",
            R"({"ke_trans_per_sphere_mgd_bulk": {"value": 5.8, "error": 0.1}})");

  const auto js = probeFigures(run);
  ASSERT_FALSE(::testing::Test::HasFailure());

  // Fig. 1: the axis spans the angles on the incline (19-21, a degree to spare), and the static
  // phi (theta taken to 0 from 19) is the dashed arrow at the left edge, not a point at 0.
  const auto& phi = js["fig1_phi_ke.png"][0];
  EXPECT_NEAR(phi["xlim"][0].get<double>(), 18.0, 1e-9);
  EXPECT_NEAR(phi["xlim"][1].get<double>(), 22.0, 1e-9);
  EXPECT_GE(phi["data_x"].front().get<double>(), 19.0) << phi.dump();
  EXPECT_TRUE(hasDashedArrow(phi["arrows"], 0.0, 0.5945)) << phi.dump();
  EXPECT_LT(phi["ylim"][0].get<double>(), 0.5945);
  EXPECT_GT(phi["ylim"][1].get<double>(), 0.5945) << "the arrow inside the frame";

  // Fig. 4: the isostatic z_c = 4 and s_c = 6 across the axes, the static z_c and s_c as dashed
  // arrows at the left, its n_c at the right, on n_c's own axis.
  const auto& zs = js["fig4_zc_nc_sc.png"][0];
  const auto& nc = js["fig4_zc_nc_sc.png"][1];
  EXPECT_EQ(zs["across"], nlohmann::json::parse("[4.0, 6.0]")) << zs.dump();
  EXPECT_TRUE(hasDashedArrow(zs["arrows"], 0.0, 4.9)) << zs.dump();
  EXPECT_TRUE(hasDashedArrow(zs["arrows"], 0.0, 7.4)) << zs.dump();
  EXPECT_TRUE(hasDashedArrow(nc["arrows"], 1.0, 0.002)) << nc.dump();
  EXPECT_GE(zs["data_x"].front().get<double>(), 19.0) << zs.dump();
  EXPECT_NEAR(zs["xlim"][0].get<double>(), 18.0, 1e-9);

  // Fig. 2's inset: small forces; Fig. 3's: the second peak of g(r).
  EXPECT_EQ(js["fig2_pf.png"][0]["insets"], nlohmann::json::parse("[[0.0, 1.5]]"));
  EXPECT_EQ(js["fig3_gr.png"][0]["insets"], nlohmann::json::parse("[[1.5, 2.2]]"));
  EXPECT_EQ(js["fig5_pzeta.png"][0]["insets"].size(), 0u);
  EXPECT_TRUE(mentionsStatic(js["fig1_phi_ke.png"]));
  EXPECT_TRUE(mentionsStatic(js["fig4_zc_nc_sc.png"]));
  EXPECT_TRUE(mentions(js["fig4_zc_nc_sc.png"], "2e+07")) << "the averaged stiff point's star";
  EXPECT_EQ(js["fig1_phi_ke.png"][0]["stars"], nlohmann::json::parse(R"([[[21.0], "gold"]])"));

  // A stiff point that never became steady has only its last block: marked so in Fig. 1, and
  // absent from Fig. 4, where it has no contact statistics to show.
  {
    std::string table = slurp(run / "sweep.csv");
    const std::string stiffRow =
        "21,flowing,300,5,0.1,0.585,0.001,1000,3.6,0.01,0.3,0.001,4.8,0.01,";
    table.replace(table.find(stiffRow), stiffRow.size(),
                  "21,unsteady,2000,2.2,nan,0.585,nan,0,nan,nan,nan,nan,nan,nan,");
    const std::string averaged = slurp(run / "sweep.csv");
    writeText(run / "sweep.csv", table);
    const auto open = probeFigures(run);
    ASSERT_FALSE(::testing::Test::HasFailure());
    EXPECT_TRUE(mentions(open["fig1_phi_ke.png"], "2e+07 mg/d, unsteady (last block)"))
        << open["fig1_phi_ke.png"].dump();
    EXPECT_FALSE(mentions(open["fig4_zc_nc_sc.png"], "2e+07")) << open["fig4_zc_nc_sc.png"].dump();
    for (const auto& ax : open["fig4_zc_nc_sc.png"])
      EXPECT_TRUE(ax["stars"].empty()) << ax.dump();
    for (const auto& ax : open["fig1_phi_ke.png"])
      EXPECT_EQ(ax["stars"], nlohmann::json::parse(R"([[[21.0], "none"]])")) << ax.dump();
    writeText(run / "sweep.csv", averaged);
  }

  // A static row without numbers has no arrow to draw, and no legend entry for one.
  std::string table = slurp(run / "sweep.csv");
  const std::string staticRow = "0,static,630,8e-9,4e-10,0.5945,1e-5,5,4.9,0,0.002,0,7.4,0,";
  table.replace(table.find(staticRow), staticRow.size(),
                "0,static,630,nan,nan,nan,nan,5,nan,nan,nan,nan,nan,nan,");
  writeText(run / "sweep.csv", table);
  const auto bare = probeFigures(run);
  ASSERT_FALSE(::testing::Test::HasFailure());
  for (const char* fig : {"fig1_phi_ke.png", "fig4_zc_nc_sc.png"}) {
    SCOPED_TRACE(fig);
    EXPECT_FALSE(mentionsStatic(bare[fig]));
    for (const auto& ax : bare[fig])
      EXPECT_TRUE(ax["arrows"].empty()) << ax.dump();
  }
}
