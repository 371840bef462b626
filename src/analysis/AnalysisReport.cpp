// CSV tables and analysis.json from the analysis results.
#include "analysis/AnalysisReport.hpp"

#include <cmath>
#include <filesystem>
#include <iterator>

#include <fmt/format.h>

#include "io/AtomicFile.hpp"

namespace chute {

namespace {
using nlohmann::json;

// Columns of equal length; an Estimate column becomes NAME and NAME_err.
struct Csv {
  std::vector<std::string> comments, names;
  std::vector<std::vector<double>> cols;

  void add(const std::string& name, std::vector<double> v) {
    names.push_back(name);
    cols.push_back(std::move(v));
  }
  void add(const std::string& name, const std::vector<Estimate>& e) {
    std::vector<double> v, err;
    for (const auto& x : e) {
      v.push_back(x.value);
      err.push_back(x.error);
    }
    add(name, std::move(v));
    add(name + "_err", std::move(err));
  }
  void write(const std::string& path) const {
    writeFileAtomically(path, [&](std::ostream& o) {
      std::string buf;
      for (const auto& c : comments)
        fmt::format_to(std::back_inserter(buf), "# {}\n", c);
      for (std::size_t k = 0; k < names.size(); ++k)
        fmt::format_to(std::back_inserter(buf), "{}{}", k ? "," : "", names[k]);
      buf += "\n";
      const std::size_t rows = cols.empty() ? 0 : cols[0].size();
      for (std::size_t r = 0; r < rows; ++r) {
        for (std::size_t k = 0; k < cols.size(); ++k)
          fmt::format_to(std::back_inserter(buf), "{}{:.8g}", k ? "," : "", cols[k][r]);
        buf += "\n";
      }
      o << buf;
    });
  }
};

json est(const Estimate& e) {
  return {{"value", e.value}, {"error", e.error}};
}

template <class Bins> std::vector<double> lowers(const Bins& b) {
  std::vector<double> v;
  for (std::size_t i = 0; i < b.count; ++i)
    v.push_back(b.lower(i));
  return v;
}
template <class Bins> std::vector<double> uppers(const Bins& b) {
  std::vector<double> v;
  for (std::size_t i = 0; i < b.count; ++i)
    v.push_back(b.upper(i));
  return v;
}
template <class Bins> std::vector<double> centres(const Bins& b) {
  std::vector<double> v;
  for (std::size_t i = 0; i < b.count; ++i)
    v.push_back(b.centre(i));
  return v;
}

// A histogram's bin columns: x_lo, x_hi and the centre x.
template <class Bins> void addBinColumns(Csv& t, const std::string& x, const Bins& b) {
  t.add(x + "_lo", lowers(b));
  t.add(x + "_hi", uppers(b));
  t.add(x, centres(b));
}

json definitions(const AnalysisParams& p) {
  return {
      {"units", "d = m = g = 1; forces in m g, stresses in m g / d^2, energies in m g d, "
                "velocities in sqrt(g d), tau = sqrt(d / g)"},
      {"errors",
       p.blocks == 0
           ? std::string("correlation-aware standard errors by blocking (Flyvbjerg & Petersen "
                         "1989): the spread of estimates over blocks of 1, 2, 4, ... consecutive "
                         "configurations (block estimates from pooled sums), the block length "
                         "chosen by the rule of Lee et al., Phys. Rev. E 83, 066706 (2011), "
                         "among lengths with at least 8 blocks; where no length meets it, the "
                         "larger of the longest blocks' error and sqrt(s^2 g / N) over single "
                         "configurations, g their statistical inefficiency; null or nan with "
                         "one configuration")
           : fmt::format("standard errors from {} contiguous time blocks of configurations "
                         "taken as independent (block estimates from pooled sums); null or nan "
                         "with one block",
                         p.blocks)},
      {"bed_top", "height of the highest bed-sphere centre; profile heights h are above it"},
      {"free_surface", "bed top + twice the mean height of the mobile spheres above the bed top"},
      {"bulk_region",
       p.fixedBulk ? fmt::format("fixed slab {} <= z < {}", p.fixedBulk->zlo, p.fixedBulk->zhi)
                   : fmt::format("{} d above the bed top to {} d below the free surface, "
                                 "re-measured in every configuration",
                                 p.bulk.bottomMargin, p.bulk.topMargin)},
      {"phi", "volume of mobile spheres inside the region (spheres cut exactly by its planes) "
              "over the region's volume"},
      {"kinetic_energy", "per mobile sphere, m |v|^2 / 2 (translational, mean flow included) and "
                         "I |omega|^2 / 2 with I = m d^2 / 10 (rotational)"},
      {"P_f", fmt::format("f = |F_n| / <|F_n|>, the mean over the contacts of the same "
                          "configuration whose contact point lies in the same {} d slab "
                          "counted from the bed top (bed contacts included; slabs with fewer "
                          "than {} contacts left out); probability density of all contacts",
                          p.forceSlab, p.minContactsPerSlab)},
      {"zeta", fmt::format("zeta = |F_t| / (mu |F_n|) of the contacts whose contact point "
                           "(branch midpoint) lies in the bulk region; plastic when zeta >= 1 - "
                           "{:g}; P(zeta) bins of {} with the last bin closed at 1",
                           p.plasticTolerance, p.zetaBin)},
      {"z_c", fmt::format("contacts per mobile sphere with centre in the bulk region; bed "
                          "contacts counted, rattlers counted. Variants: _no_bed, "
                          "_no_rattlers (a rattler has at most {} contact(s); removed "
                          "iteratively with its contacts), _all (every mobile sphere)",
                          p.rattlerMaxContacts)},
      {"n_c", "fraction of bulk contacts at the Coulomb limit (zeta criterion); n_c_flag uses "
              "the contact law's own sliding flag"},
      {"s_c", "staticity index (3 - n_c) z_c / 2 with the bulk n_c and z_c; isostatic at 6"},
      {"g_r", "pair correlation of mobile sphere centres with both centres in the bulk region, "
              "normalised by rho = (N - 1) / V_bulk times the exact volume of each shell inside "
              "the bulk slab, so that an ideal gas in the slab gives 1; periodic in x and y, "
              "r < half the smaller box side"},
      {"S_q", "S(q) = |sum_j exp(-i q.r_j)|^2 / N of the mobile sphere centres in the bulk slab, "
              "the slab taken as a periodic box (q = 2 pi (kx/Lx, ky/Ly, kz/Lz)), Gaussian "
              "gridding NUFFT with FFTW, averaged over the modes in each |q| bin"},
      {"profiles", fmt::format("bins of {} d in height above the bed top; mobile spheres only, "
                               "by centre (phi by exact volume)",
                               p.profileBin)},
      {"temperature", "T = <|v - u(h)|^2> / 3 per bin, u(h) the mean velocity of the bin over the "
                      "whole series, m g d"},
      {"stress", "compression positive: sigma_ab = (1/V)[sum_i m dv_a dv_b + sum_c b_a F_b], b "
                 "= r_1 - r_2, F the force on sphere 1; each contact shared among the bins its "
                 "branch vector crosses by the length inside (method of planes); sigma_zz_weight "
                 "= m g cos(theta) (spheres above) / A averaged over the bin; mu_eff = "
                 "-sigma_zx / sigma_zz (tan theta in steady flow or at rest)"},
      {"principal_stress", "eigenvalues of the symmetric part of the total stress (Eigen "
                           "SelfAdjointEigenSolver), descending; angle of the major direction "
                           "in the xz plane from +x towards +z"},
      {"fabric", "<n_a n_b> over the contacts whose contact point lies in the bin"},
      {"bagnold", fmt::format("least-squares fit u_x(h) = A (H^1.5 - (H - h)^1.5) over the bins "
                              "from h = {} d to the free surface (plug above H)",
                              p.bagnoldFitFrom)},
  };
}
} // namespace

json analysisJson(const AnalysisResults& r) {
  const auto& c = r.contacts;
  const auto& pr = r.profiles;
  const auto& p = r.params;
  json stress = json::object();
  for (std::size_t k = 0; k < 9; ++k)
    stress[std::string("sigma_") + kStressComponents[k]] = est(pr.stressBulk[k]);
  json fabric = json::object();
  for (std::size_t k = 0; k < 6; ++k)
    fabric[std::string("R_") + kSymmetricComponents[k]] = est(pr.fabricBulk[k]);
  return {
      {"frames", r.frames},
      {"first_step", r.firstStep},
      {"last_step", r.lastStep},
      {"first_time_tau", r.firstTime},
      {"last_time_tau", r.lastTime},
      {"theta_deg", r.thetaDeg},
      {"mu", r.mu},
      {"box", {{"lx", r.box.lx}, {"ly", r.box.ly}}},
      {"bed_top_d", pr.bedTop},
      {"free_surface_d", pr.surface},
      {"bulk_region_d", {pr.bulkLo, pr.bulkHi}},
      {"phi_bulk", est(pr.phiBulk)},
      {"ke_trans_per_sphere_mgd_bulk", est(pr.keTransBulk)},
      {"ke_rot_per_sphere_mgd_bulk", est(pr.keRotBulk)},
      {"ke_trans_per_sphere_mgd_all", est(pr.keTransAll)},
      {"ke_rot_per_sphere_mgd_all", est(pr.keRotAll)},
      {"temperature_bulk_mgd", est(pr.temperatureBulk)},
      {"z_c", est(c.zc)},
      {"z_c_no_bed", est(c.zcNoBed)},
      {"z_c_no_rattlers", est(c.zcNoRattlers)},
      {"z_c_all", est(c.zcAll)},
      {"z_c_all_no_bed", est(c.zcAllNoBed)},
      {"z_c_all_no_rattlers", est(c.zcAllNoRattlers)},
      {"rattler_fraction", est(c.rattlerFraction)},
      {"n_c", est(c.nc)},
      {"n_c_flag", est(c.ncFlag)},
      {"n_c_all", est(c.ncAll)},
      {"s_c", est(c.sc)},
      {"s_c_no_rattlers", est(c.scNoRattlers)},
      {"mean_zeta_elastic", est(c.meanZetaElastic)},
      {"tensile_contact_fraction", est(c.tensileFraction)},
      {"contacts_per_frame", est(c.contactsPerFrame)},
      {"P_f_left_out_fraction", c.pfLeftOut},
      {"P_f_beyond_linear_range_fraction", c.pfOutsideLinear},
      {"zeta_above_one_fraction", c.zetaAboveOne},
      {"g_r_density", r.gr.density},
      {"g_r_max_d", r.gr.rMax},
      {"S_q_max", {{"value", r.sq.sMax}, {"q", r.sq.qOfMax}}},
      {"stress_bulk", stress},
      {"mu_eff_bulk", est(pr.muEffBulk)},
      {"tan_theta", pr.tanTheta},
      {"sigma_zz_over_weight_bulk", est(pr.szzOverWeightBulk)},
      {"principal_stress_bulk",
       {{"values", pr.principalBulk.values},
        {"major_angle_deg", pr.principalBulk.majorAngleDeg},
        {"major_out_of_plane", pr.principalBulk.majorOutOfPlane}}},
      {"fabric_bulk", fabric},
      {"bagnold",
       {{"A", est(pr.bagnoldA)},
        {"H_d", est(pr.bagnoldH)},
        {"rms_residual", pr.bagnold.rms},
        {"H_at_scan_limit", pr.bagnold.atScanLimit},
        {"points", pr.bagnold.points}}},
      {"parameters",
       {{"bulk_bottom_d", p.bulk.bottomMargin},
        {"bulk_top_d", p.bulk.topMargin},
        {"force_slab_d", p.forceSlab},
        {"min_contacts_per_slab", p.minContactsPerSlab},
        {"plastic_tolerance", p.plasticTolerance},
        {"rattler_max_contacts", p.rattlerMaxContacts},
        {"profile_bin_d", p.profileBin},
        {"g_r_bin_d", p.grBin},
        {"S_q_max_per_d", p.sqMax},
        {"S_q_bin_per_d", p.sqBin},
        {"blocks", p.blocks}}},
      {"definitions", definitions(p)},
  };
}

std::vector<std::string> writeAnalysisReport(const std::string& dir, const AnalysisResults& r,
                                             const json& source) {
  namespace fs = std::filesystem;
  const fs::path out(dir);
  const json defs = definitions(r.params);
  std::vector<std::string> written;
  auto put = [&](const std::string& name, Csv& csv) {
    csv.write((out / name).string());
    written.push_back(name);
  };
  const std::string errors = defs["errors"].get<std::string>();

  {
    Csv t;
    t.comments = {"P(f) on linear bins: " + defs["P_f"].get<std::string>(), errors};
    addBinColumns(t, "f", r.contacts.fLinear);
    t.add("P", r.contacts.pfLinear);
    put("pf_linear.csv", t);
  }
  {
    Csv t;
    t.comments = {"P(f) on logarithmic bins (f = geometric bin centre): " +
                      defs["P_f"].get<std::string>(),
                  errors};
    addBinColumns(t, "f", r.contacts.fLog);
    t.add("P", r.contacts.pfLog);
    put("pf_log.csv", t);
  }
  {
    Csv t;
    t.comments = {"P(zeta): " + defs["zeta"].get<std::string>(), errors};
    addBinColumns(t, "zeta", r.contacts.zeta);
    t.add("P", r.contacts.pzeta);
    put("pzeta.csv", t);
  }
  {
    Csv t;
    t.comments = {"g(r): " + defs["g_r"].get<std::string>(), errors};
    addBinColumns(t, "r", r.gr.r);
    t.add("g", r.gr.g);
    put("gr.csv", t);
  }
  {
    Csv t;
    t.comments = {"S(q): " + defs["S_q"].get<std::string>(), errors,
                  "modes: wave vectors in the bin per configuration (q and -q counted)"};
    addBinColumns(t, "q", r.sq.q);
    t.add("S", r.sq.s);
    t.add("modes", r.sq.modes);
    put("sq.csv", t);
  }
  const auto& pr = r.profiles;
  const std::vector<double> h = centres(pr.h);
  {
    Csv t;
    t.comments = {"packing fraction profile: " + defs["phi"].get<std::string>(),
                  defs["profiles"].get<std::string>(), errors,
                  "h: bin centre above the bed top (d); density: centres per d^3"};
    t.add("h", h);
    t.add("phi", pr.phi);
    t.add("density", pr.density);
    put("profile_phi.csv", t);
  }
  {
    Csv t;
    t.comments = {"velocity profile (mean velocity of the centres in each bin), sqrt(g d)",
                  defs["profiles"].get<std::string>(), errors,
                  "u_bagnold: " + defs["bagnold"].get<std::string>() +
                      fmt::format(", A = {:.6g}, H = {:.6g} d{}", pr.bagnold.a, pr.bagnold.h,
                                  pr.bagnold.atScanLimit
                                      ? " (at the scan limit: no Bagnold curvature)"
                                      : "")};
    t.add("h", h);
    t.add("ux", pr.ux);
    t.add("uy", pr.uy);
    t.add("uz", pr.uz);
    std::vector<double> fit;
    const double top = pr.surface - pr.bedTop;
    for (double hh : h)
      fit.push_back(std::isfinite(pr.bagnold.h) && hh >= 0 && hh <= top
                        ? pr.bagnold.a * (std::pow(pr.bagnold.h, 1.5) -
                                          std::pow(std::max(pr.bagnold.h - hh, 0.0), 1.5))
                        : NAN);
    t.add("u_bagnold", fit);
    put("profile_velocity.csv", t);
  }
  {
    Csv t;
    t.comments = {"granular temperature: " + defs["temperature"].get<std::string>(),
                  "ke_rot: rotational kinetic energy per sphere, m g d",
                  defs["profiles"].get<std::string>(), errors};
    t.add("h", h);
    t.add("T", pr.temperature);
    t.add("ke_rot", pr.keRot);
    put("profile_temperature.csv", t);
  }
  {
    Csv t;
    t.comments = {"stress profile: " + defs["stress"].get<std::string>(),
                  "k_*: kinetic part (symmetric), c_*: contact part (first index = branch "
                  "direction, second = force component), m g / d^2",
                  "s1 >= s2 >= s3, major_angle_deg: " + defs["principal_stress"].get<std::string>(),
                  defs["profiles"].get<std::string>(), errors};
    t.add("h", h);
    for (std::size_t k = 0; k < 6; ++k)
      t.add(std::string("k_") + kSymmetricComponents[k], pr.kinetic[k]);
    for (std::size_t k = 0; k < 9; ++k)
      t.add(std::string("c_") + kStressComponents[k], pr.contact[k]);
    t.add("szz_weight", pr.szzWeight);
    t.add("szz_over_weight", pr.szzOverWeight);
    t.add("mu_eff", pr.muEff);
    std::vector<double> s1, s2, s3, ang;
    for (const auto& ps : pr.principal) {
      s1.push_back(ps.values[0]);
      s2.push_back(ps.values[1]);
      s3.push_back(ps.values[2]);
      ang.push_back(ps.majorAngleDeg);
    }
    t.add("s1", s1);
    t.add("s2", s2);
    t.add("s3", s3);
    t.add("major_angle_deg", ang);
    put("profile_stress.csv", t);
  }
  {
    Csv t;
    t.comments = {"fabric profile: " + defs["fabric"].get<std::string>(),
                  "contact_density: contacts per d^3; mean_fn: mean |F_n| of those contacts, m g",
                  defs["profiles"].get<std::string>(), errors};
    t.add("h", h);
    for (std::size_t k = 0; k < 6; ++k)
      t.add(std::string("R_") + kSymmetricComponents[k], pr.fabric[k]);
    t.add("contact_density", pr.contactDensity);
    t.add("mean_fn", pr.meanFn);
    put("profile_fabric.csv", t);
  }

  json js = analysisJson(r);
  js["source"] = source;
  written.push_back(kAnalysisJson);
  js["files"] = written;
  writeFileAtomically((out / kAnalysisJson).string(),
                      [&](std::ostream& o) { o << js.dump(2) << "\n"; });
  return written;
}

std::string analysisSummaryText(const AnalysisResults& r) {
  const auto& c = r.contacts;
  const auto& p = r.profiles;
  auto pm = [](const Estimate& e, int digits) {
    if (std::isnan(e.error))
      return fmt::format("{:.{}f}", e.value, digits);
    return fmt::format("{:.{}f} +- {:.{}f}", e.value, digits, e.error, digits);
  };
  return fmt::format(
      "analysis of {} configurations, t = {:.3g} .. {:.3g} tau, theta = {} deg\n"
      "bulk phi {}, KE per sphere {} (trans) {} (rot) m g d\n"
      "z_c {} (no rattlers {}, all spheres {}), n_c {}, s_c {}\n"
      "mu_eff bulk {} (tan theta {:.4f}), sigma_zz / weight {}; Bagnold depth H {} d{}\n",
      r.frames, r.firstTime, r.lastTime, r.thetaDeg, pm(p.phiBulk, 4), pm(p.keTransBulk, 4),
      pm(p.keRotBulk, 4), pm(c.zc, 3), pm(c.zcNoRattlers, 3), pm(c.zcAll, 3), pm(c.nc, 4),
      pm(c.sc, 3), pm(p.muEffBulk, 4), p.tanTheta, pm(p.szzOverWeightBulk, 4), pm(p.bagnoldH, 2),
      p.bagnold.atScanLimit ? " (no Bagnold curvature)" : "");
}

} // namespace chute
