// Profiles against height above the bed top: packing fraction, velocity, granular temperature,
// stress tensor (kinetic and contact parts) and fabric, plus the bulk averages of the paper
// (phi, kinetic energy per sphere) and the Bagnold fit of the velocity profile.
#pragma once

#include <array>
#include <vector>

#include "analysis/AnalysisParams.hpp"
#include "analysis/BagnoldFit.hpp"
#include "analysis/Binning.hpp"
#include "analysis/BlockAverage.hpp"
#include "analysis/PileGeometry.hpp"
#include "sim/Snapshot.hpp"

namespace chute {

// Stress sign convention: compression positive, sigma_ab = (1/V) [sum_i m dv_a dv_b +
// sum_contacts b_a F_b] with b = r_a - r_b and F the force on a (minus the Cauchy stress). A
// contact adds to every bin its branch vector crosses, in proportion to the length inside
// (the method of planes averaged over the bin), so sigma_zb(z) is the b-force per area that
// the material above a plane exerts on the material below: in equilibrium sigma_zz is the
// weight above, m g cos(theta) N_above / A, and sigma_zx = -m g sin(theta) N_above / A.
// The kinetic part uses dv = v - u(z), u the mean velocity of the bin over the whole series.
inline constexpr const char* kStressComponents[9] = {"xx", "xy", "xz", "yx", "yy",
                                                     "yz", "zx", "zy", "zz"};
inline constexpr const char* kSymmetricComponents[6] = {"xx", "yy", "zz", "xy", "xz", "yz"};

struct PrincipalStress {
  std::array<double, 3> values{}; // descending: sigma_1 >= sigma_2 >= sigma_3
  double majorAngleDeg = 0;       // direction of sigma_1 in the xz plane, from +x towards +z
  double majorOutOfPlane = 0;     // |y component| of that unit vector
};
// Eigen's self-adjoint solver on the symmetric part of a 3x3 stress (row-major, as above).
PrincipalStress principalStress(const std::array<double, 9>& sigma);

struct DepthProfilesResult {
  LinearBins h;                      // height of the bin above the bed top, d
  std::vector<Estimate> phi;         // volume of mobile spheres (cut exactly by the bin faces)
  std::vector<Estimate> density;     // mobile sphere centres per d^3
  std::vector<Estimate> ux, uy, uz;  // mean velocity of the centres in the bin, sqrt(g d)
  std::vector<Estimate> temperature; // T = <|v - u|^2> / 3, m g d
  std::vector<Estimate> keRot;       // rotational kinetic energy per sphere, m g d
  std::array<std::vector<Estimate>, 6> kinetic; // symmetric components, kSymmetricComponents
  std::array<std::vector<Estimate>, 9> contact; // kStressComponents order
  std::vector<Estimate> szzWeight;              // m g cos(theta) N_above / A averaged over the bin
  std::vector<Estimate> szzOverWeight;          // total sigma_zz / szzWeight
  std::vector<Estimate> muEff; // -sigma_zx / sigma_zz (total): tan(theta) in steady state
  std::vector<PrincipalStress> principal;      // of the total stress of the bin
  std::array<std::vector<Estimate>, 6> fabric; // <n_a n_b> of contacts with contact point in bin
  std::vector<Estimate> contactDensity;        // contacts per d^3
  std::vector<Estimate> meanFn;                // mean |F_n| of the contacts in the bin, m g

  // Bulk region averages (bulk re-measured in every configuration).
  Estimate phiBulk, keTransBulk, keRotBulk, keTransAll, keRotAll, temperatureBulk;
  double bedTop = 0, surface = 0, bulkLo = 0, bulkHi = 0; // means over the series, absolute
  // The total stress averaged over the bins inside the mean bulk region, and its derived values.
  std::array<Estimate, 9> stressBulk;
  Estimate muEffBulk, szzOverWeightBulk;
  PrincipalStress principalBulk;
  std::array<Estimate, 6> fabricBulk;
  BagnoldFit bagnold;
  Estimate bagnoldA, bagnoldH; // the fit with errors from fitting each block
  double tanTheta = 0;
};

class DepthProfiles {
public:
  // Bins of p.profileBin from 2 d below the bed top to hMax above it.
  DepthProfiles(const AnalysisParams& p, double hMax);
  void add(const Snapshot& s, const PileGeometry& g);
  DepthProfilesResult result() const;
  bool consistent() const { return series_.consistent(); }
  template <class Archive> void visit(Archive& a) {
    a(bins_);
    a(area_);
    a(tanTheta_);
    series_.visit(a);
  }

private:
  AnalysisParams p_;
  LinearBins bins_;
  double area_ = 0, tanTheta_ = 0;
  BlockAverage series_;
};

} // namespace chute
