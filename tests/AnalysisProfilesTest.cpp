// Depth profiles on configurations with known answers: the packing fraction of a layer, the
// velocity and temperature of prescribed velocities, a Bagnold profile, fabric and principal
// stresses; and the stress of a pile at rest, which must carry exactly its weight.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <vector>

#include "AnalysisTestSupport.hpp"
#include "TestSystems.hpp"
#include "analysis/DepthProfiles.hpp"
#include "analysis/PileGeometry.hpp"

using namespace chute;

namespace {
Snapshot box(double lx, double ly, double theta = 0) {
  Snapshot s;
  s.box.lx = lx;
  s.box.ly = ly;
  s.thetaDeg = theta;
  return s;
}

DepthProfilesResult profilesOf(const Snapshot& s, const AnalysisParams& p, double hMax) {
  DepthProfiles d(p, hMax);
  d.add(s, pileGeometry(s, p));
  return d.result();
}

std::size_t binAt(const DepthProfilesResult& r, double h) {
  return static_cast<std::size_t>(r.h.index(h));
}
} // namespace

TEST(AnalysisProfiles, PackingFractionOfALayerIsCutExactlyByTheBins) {
  // 100 spheres on a square lattice of spacing d at h = 3.25, the centre of the bin [3, 3.5).
  Snapshot s = box(10, 10);
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j)
      s.addParticle(1 + i + 10 * j, ParticleType::Mobile, i + 0.5, j + 0.5, 3.25);
  const auto r = profilesOf(s, AnalysisParams{}, 10.0);
  const double a = 100.0, t = 0.5, rad = 0.5;
  // The central slice of thickness t of a sphere: pi (R^2 t - t^3 / 12).
  const double central = kPi * (rad * rad * t - t * t * t / 12.0);
  // Each neighbouring bin holds the zone between t/2 and R from the centre.
  auto zone = [&](double u, double w) {
    return kPi * (rad * rad * (w - u) - (w * w * w - u * u * u) / 3.0);
  };
  EXPECT_NEAR(r.phi[binAt(r, 3.25)].value, 100 * central / (a * t), 1e-12);
  EXPECT_NEAR(r.phi[binAt(r, 3.75)].value, 100 * zone(0.25, 0.5) / (a * t), 1e-12);
  EXPECT_NEAR(r.phi[binAt(r, 2.75)].value, 100 * zone(0.25, 0.5) / (a * t), 1e-12);
  double total = 0;
  for (const auto& e : r.phi)
    total += e.value * a * t;
  EXPECT_NEAR(total, 100 * kSphereVolume, 1e-10);
  EXPECT_NEAR(r.density[binAt(r, 3.25)].value, 100 / (a * t), 1e-12);
}

TEST(AnalysisProfiles, VelocityAndTemperatureOfPrescribedVelocities) {
  Snapshot s = box(10, 10);
  const double u = 0.8, dv = 0.3, dw = 0.2;
  const double vel[4][3] = {{u + dv, 0, 0}, {u - dv, 0, 0}, {u, dw, 0}, {u, -dw, 0}};
  for (int k = 0; k < 4; ++k) {
    s.addParticle(k + 1, ParticleType::Mobile, 2.0 * k + 1, 5, 4.2);
    s.vx.back() = vel[k][0];
    s.vy.back() = vel[k][1];
    s.vz.back() = vel[k][2];
    s.wz.back() = 1.0 * (k + 1);
  }
  const auto r = profilesOf(s, AnalysisParams{}, 10.0);
  const std::size_t b = binAt(r, 4.2);
  EXPECT_NEAR(r.ux[b].value, u, 1e-14);
  EXPECT_NEAR(r.uy[b].value, 0.0, 1e-14);
  // T = <|v - u|^2> / 3 = (2 dv^2 + 2 dw^2) / (4 x 3).
  EXPECT_NEAR(r.temperature[b].value, (dv * dv + dw * dw) / 6.0, 1e-14);
  EXPECT_NEAR(r.keRot[b].value, 0.5 * kInertia * (1 + 4 + 9 + 16) / 4.0, 1e-14);
  // Kinetic stress: (1/V) sum m dv dv, without the mean flow.
  const double v = 100 * 0.5;
  EXPECT_NEAR(r.kinetic[0][b].value, 2 * dv * dv / v, 1e-14);
  EXPECT_NEAR(r.kinetic[1][b].value, 2 * dw * dw / v, 1e-14);
  EXPECT_NEAR(r.kinetic[4][b].value, 0.0, 1e-14);
}

TEST(AnalysisProfiles, BagnoldFitRecoversAmplitudeAndDepth) {
  const double amp = 0.37, depth = 10.3;
  Snapshot s = box(4, 4);
  int id = 1;
  for (int b = 0; b < 20; ++b) {
    const double h = 0.25 + 0.5 * b; // bin centres, so that bin means are the profile itself
    for (int k = 0; k < 4; ++k) {
      s.addParticle(id++, ParticleType::Mobile, 0.5 + k, 2.0, h);
      s.vx.back() = amp * (std::pow(depth, 1.5) - std::pow(depth - h, 1.5));
    }
  }
  const auto r = profilesOf(s, AnalysisParams{}, 12.0);
  EXPECT_NEAR(r.bagnold.a, amp, 1e-6 * amp);
  EXPECT_NEAR(r.bagnold.h, depth, 1e-5 * depth);
  EXPECT_LT(r.bagnold.rms, 1e-8);
  EXPECT_EQ(r.bagnold.points, 18u) << "bins from h = 1 d to the surface at h = 10 d";
  EXPECT_FALSE(r.bagnold.atScanLimit);
  // A linear profile (thin piles) is the H -> infinity limit: flagged, not a depth.
  std::vector<double> h, u;
  for (int k = 0; k < 10; ++k) {
    h.push_back(1.0 + k);
    u.push_back(0.1 * (1.0 + k));
  }
  EXPECT_TRUE(fitBagnold(h, u).atScanLimit);
}

TEST(AnalysisProfiles, FabricAndPrincipalStressesOfKnownContacts) {
  // Two contacts along x and two along z, all with contact points in the bin [4, 4.5).
  Snapshot s = box(10, 10);
  s.addParticle(1, ParticleType::Mobile, 1.0, 5, 4.2);
  s.addParticle(2, ParticleType::Mobile, 1.99, 5, 4.2);
  s.addParticle(3, ParticleType::Mobile, 4.0, 5, 4.2);
  s.addParticle(4, ParticleType::Mobile, 4.99, 5, 4.2);
  s.addParticle(5, ParticleType::Mobile, 7.0, 5, 4.7);
  s.addParticle(6, ParticleType::Mobile, 7.0, 5, 3.71);
  s.addParticle(7, ParticleType::Mobile, 9.0, 5, 4.7);
  s.addParticle(8, ParticleType::Mobile, 9.0, 5, 3.71);
  for (std::uint32_t k = 0; k < 8; k += 2)
    s.addContact(k, k + 1, 1.0, 0, 0, 0);
  const auto r = profilesOf(s, AnalysisParams{}, 10.0);
  const std::size_t b = binAt(r, 4.2);
  EXPECT_NEAR(r.fabric[0][b].value, 0.5, 1e-14); // xx
  EXPECT_NEAR(r.fabric[2][b].value, 0.5, 1e-14); // zz
  EXPECT_NEAR(r.fabric[1][b].value, 0.0, 1e-14); // yy
  EXPECT_NEAR(r.fabric[4][b].value, 0.0, 1e-14); // xz

  // sigma = [[2, 0, 1], [0, 1.5, 0], [1, 0, 2]]: eigenvalues 3, 1.5, 1, major axis (1, 0, 1).
  PrincipalStress ps = principalStress({2, 0, 1, 0, 1.5, 0, 1, 0, 2});
  EXPECT_NEAR(ps.values[0], 3, 1e-12);
  EXPECT_NEAR(ps.values[1], 1.5, 1e-12);
  EXPECT_NEAR(ps.values[2], 1, 1e-12);
  EXPECT_NEAR(ps.majorAngleDeg, 45, 1e-9);
  // Only the symmetric part counts; a major axis along -x + z is at -45 degrees.
  ps = principalStress({2, 0, -3, 0, 1.5, 0, 1, 0, 2});
  EXPECT_NEAR(ps.values[0], 3, 1e-12);
  EXPECT_NEAR(ps.majorAngleDeg, -45, 1e-9);
}

TEST(AnalysisStress, ContactStressAcrossEachPlaneIsTheContactForceOnEverythingAbove) {
  // An identity of the method of planes, exact for any configuration (here the flowing pile):
  // the contacts crossing a plane carry the sum of the contact forces on the spheres above it,
  // since contacts between two spheres above cancel. The per-sphere contact forces come from the
  // simulation's own gather (store force minus gravity), a path independent of the analysis.
  analysis_test::SerialThreads serial;
  const Simulation& sim = test::densePile();
  ASSERT_EQ(sim.params().globalDamping, 0.0);
  const Snapshot s = takeSnapshot(sim);
  AnalysisParams ap;
  ap.profileBin = 0.7;
  const PileGeometry g = pileGeometry(s, ap);
  const auto r = profilesOf(s, ap, 30.0);
  const auto& p = sim.particles();
  const double th = sim.params().thetaDeg * kPi / 180.0, area = s.box.lx * s.box.ly;
  const double gravity[3] = {std::sin(th), 0.0, -std::cos(th)};
  int checked = 0;
  for (std::size_t b = 0; b < r.h.count; ++b) {
    const double lo = r.h.lower(b), hi = r.h.upper(b);
    if (lo < 0.0)
      continue;
    double expected[3] = {0, 0, 0}, scale = 0;
    for (std::size_t k = 0; k < p.size(); ++k) {
      const double w = std::clamp((p.z[k] - g.bedTop - lo) / (hi - lo), 0.0, 1.0);
      const double m = p.isMobile(k) ? kMass : 0.0;
      const double f[3] = {p.fx[k] - m * gravity[0], p.fy[k] - m * gravity[1],
                           p.fz[k] - m * gravity[2]};
      for (int a = 0; a < 3; ++a)
        expected[a] += w * f[a] / area;
      scale += w * m / area;
    }
    EXPECT_NEAR(r.contact[6][b].value, expected[0], 1e-9 * (1 + scale)) << "zx, h = " << lo;
    EXPECT_NEAR(r.contact[7][b].value, expected[1], 1e-9 * (1 + scale)) << "zy, h = " << lo;
    EXPECT_NEAR(r.contact[8][b].value, expected[2], 1e-9 * (1 + scale)) << "zz, h = " << lo;
    checked += scale > 1.0;
  }
  EXPECT_GE(checked, 5);
}

TEST(AnalysisStress, PileAtRestCarriesItsWeightAndHasShearOverNormalEqualToTanTheta) {
  // A hand-built pile that can come to rest exactly: eight square layers of spacing 1.02 d in
  // FCC (100) stacking, each sphere in the pocket of the four below, on a frozen square bed,
  // tilted to 8 degrees and damped (SimulationParams::globalDamping, and gamma_t for the
  // tangential modes). At rest every sphere is in equilibrium, so across any horizontal plane
  // the contacts carry the weight of the spheres above: sigma_zz = m g cos(theta) N_above / A
  // and sigma_zx = -m g sin(theta) N_above / A, so -sigma_zx / sigma_zz = tan(theta) exactly.
  // (Real disordered piles of a few hundred spheres keep a sphere rolling down a groove of their
  // free surface for many tau, which no damping of the translation alone removes.)
  analysis_test::SerialThreads serial;
  const double s0 = 1.02, layer = std::sqrt(1.0 - s0 * s0 / 2.0), th = 8.0 * kPi / 180.0;
  const int n = 4, layers = 8;
  SimulationParams params = test::isolatedParams();
  params.box.lx = params.box.ly = n * s0;
  params.gravity = 1.0;
  params.thetaDeg = 8.0;
  params.globalDamping = 10.0;
  params.contact.gammaT = 50.0;
  ParticleStore store;
  int id = 1;
  for (int k = 0; k <= layers; ++k)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double off = (k % 2) * 0.5 * s0;
        store.add(id++, k == 0 ? ParticleType::Bed : ParticleType::Mobile, i * s0 + off,
                  j * s0 + off, 1.0 + k * layer * 1.0005);
      }
  Simulation sim(params, std::move(store));
  sim.run(30000);
  double ke = 0;
  const auto& p = sim.particles();
  for (std::size_t k = 0; k < p.size(); ++k)
    ke += 0.5 * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k] + p.vz[k] * p.vz[k]) +
          0.5 * kInertia * (p.wx[k] * p.wx[k] + p.wy[k] * p.wy[k] + p.wz[k] * p.wz[k]);
  // What is left is a slow rocking of the spheres in their pockets (rolling is not damped):
  // averaging over two of its periods removes its inertia from the balance.
  ASSERT_LT(ke / static_cast<double>(p.mobileCount()), 1e-6) << "the pile must be at rest";
  AnalysisParams ap;
  ap.profileBin = 0.25;
  ap.bulk = BulkRegion{1.0, 1.0};
  DepthProfiles d(ap, 10.0);
  std::vector<Snapshot> frames;
  for (int k = 0; k < 40; ++k) {
    sim.run(200);
    frames.push_back(takeSnapshot(sim));
    d.add(frames.back(), pileGeometry(frames.back(), ap));
  }
  const auto r = d.result();
  const double bedTop = pileGeometry(frames[0], ap).bedTop;
  const double area = params.box.lx * params.box.ly;
  int checked = 0;
  double worstZ = 0, worstMu = 0;
  for (std::size_t b = 0; b < r.h.count; ++b) {
    const double lo = r.h.lower(b), hi = r.h.upper(b);
    if (lo < 0.0 || hi > (layers - 0.5) * layer)
      continue;
    // The weight above a plane, averaged over the bin and the frames: counted from the centres.
    double above = 0;
    for (const Snapshot& snap : frames)
      for (std::size_t k = 0; k < snap.size(); ++k)
        if (snap.isMobile(k))
          above += std::clamp((snap.z[k] - bedTop - lo) / (hi - lo), 0.0, 1.0);
    const double weight =
        kMass * std::cos(th) * above / (area * static_cast<double>(frames.size()));
    const double szz = r.contact[8][b].value + r.kinetic[2][b].value;
    const double szx = r.contact[6][b].value + r.kinetic[4][b].value;
    EXPECT_NEAR(szz / weight, 1.0, 1e-5) << "h = " << r.h.centre(b);
    EXPECT_NEAR(-szx / szz / std::tan(th), 1.0, 1e-3) << "h = " << r.h.centre(b);
    EXPECT_NEAR(r.muEff[b].value, -szx / szz, 1e-12) << "h = " << r.h.centre(b);
    EXPECT_NEAR(r.szzOverWeight[b].value, szz / weight, 1e-12) << "h = " << r.h.centre(b);
    worstZ = std::max(worstZ, std::fabs(szz / weight - 1));
    worstMu = std::max(worstMu, std::fabs(-szx / szz / std::tan(th) - 1));
    ++checked;
  }
  std::cout << "crystal pile at rest: |sigma_zz / weight - 1| <= " << worstZ
            << ", |mu_eff / tan(theta) - 1| <= " << worstMu << " over " << checked << " bins\n";
  EXPECT_GE(checked, 15);
  // The bulk average (1 d above the bed top to 1 d below the surface) obeys the same.
  EXPECT_NEAR(r.muEffBulk.value / std::tan(th), 1.0, 1e-3);
}
