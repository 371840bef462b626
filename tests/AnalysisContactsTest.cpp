// z_c, n_c, s_c, P(zeta) and P(f) on hand-built configurations whose contacts and loads are
// known, so every expected number below is counted by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "analysis/ContactStatistics.hpp"
#include "analysis/PileGeometry.hpp"
#include "setup/Random.hpp"

using namespace chute;

namespace {
// A tangential force of magnitude ft perpendicular to the branch vector of the new contact.
void contact(Snapshot& s, std::uint32_t a, std::uint32_t b, double fn, double ft, bool flag) {
  // Every branch vector below has a z or x component; y is perpendicular to all of them.
  s.addContact(a, b, fn, 0.0, ft, 0.0, flag);
}

// Bed sphere 0 and mobile spheres 1..6 (ids 1..7) with the contact graph
//   c1 bed-M1 (zeta 1, flagged)   c2 M1-M2 (0.5)   c3 M1-M3 (0)   c4 M2-M3 (1 - 1e-8, not flagged)
//   c5 M2-M4 (0.5)   c6 M4-M5 (0.25)   c7 M3-M6 (0.25)
// M6 sits high above the others, outside the bulk slab [0, 5).
Snapshot handBuilt() {
  Snapshot s;
  s.box.lx = s.box.ly = 20;
  s.mu = 0.5;
  s.addParticle(1, ParticleType::Bed, 5.0, 5.0, 0.0);
  s.addParticle(2, ParticleType::Mobile, 5.0, 5.0, 1.0);  // M1
  s.addParticle(3, ParticleType::Mobile, 6.0, 5.0, 1.2);  // M2
  s.addParticle(4, ParticleType::Mobile, 5.0, 5.0, 2.0);  // M3
  s.addParticle(5, ParticleType::Mobile, 7.0, 5.0, 1.4);  // M4
  s.addParticle(6, ParticleType::Mobile, 8.0, 5.0, 1.6);  // M5
  s.addParticle(7, ParticleType::Mobile, 5.0, 5.0, 11.0); // M6
  contact(s, 0, 1, 4.0, 2.0, true);                       // zeta = 2 / (0.5 * 4) = 1
  contact(s, 1, 2, 2.0, 0.5, false);                      // 0.5
  contact(s, 1, 3, 2.0, 0.0, false);                      // 0
  contact(s, 2, 3, 1.0, 0.5 * (1 - 1e-8), false);         // 1 - 1e-8: plastic within 1e-6
  contact(s, 2, 4, 1.0, 0.25, false);                     // 0.5
  contact(s, 4, 5, 4.0, 0.5, false);                      // 0.25
  contact(s, 3, 6, 2.0, 0.25, false);                     // 0.25, contact point at z = 6.5
  return s;
}

AnalysisParams bulkBelow5() {
  AnalysisParams p;
  p.fixedBulk = Slab{0.0, 5.0};
  p.minContactsPerSlab = 1;
  return p;
}
} // namespace

TEST(AnalysisContacts, CoordinationCountsBedContactsAndRattlersAsStated) {
  const Snapshot s = handBuilt();
  const double inf = INFINITY;
  const CoordinationCounts all = countCoordination(s, Slab{-inf, inf}, 1);
  EXPECT_EQ(all.spheres, 6);
  EXPECT_EQ(all.ends, 13);      // 3 + 3 + 3 + 2 + 1 + 1
  EXPECT_EQ(all.endsNoBed, 12); // M1 loses its bed contact
  // M5 and M6 have one contact; once M5 is gone M4 has one too: three rattlers, and the
  // remaining M1, M2, M3 keep 3, 2 and 2 contacts among themselves and the bed.
  EXPECT_EQ(all.nonRattlers, 3);
  EXPECT_EQ(all.nonRattlerEnds, 7);

  const CoordinationCounts bulk = countCoordination(s, Slab{0.0, 5.0}, 1);
  EXPECT_EQ(bulk.spheres, 5);
  EXPECT_EQ(bulk.ends, 12);
  EXPECT_EQ(bulk.endsNoBed, 11);
}

TEST(AnalysisContacts, PlasticFractionStaticityAndZetaDistributionOfKnownLoads) {
  const AnalysisParams p = bulkBelow5();
  ContactStatistics cs(p);
  const Snapshot s = handBuilt();
  cs.add(s, pileGeometry(s, p));
  const auto r = cs.result();
  EXPECT_DOUBLE_EQ(r.zc.value, 12.0 / 5.0);
  EXPECT_DOUBLE_EQ(r.zcNoBed.value, 11.0 / 5.0);
  EXPECT_DOUBLE_EQ(r.zcNoRattlers.value, 7.0 / 3.0);
  EXPECT_DOUBLE_EQ(r.zcAll.value, 13.0 / 6.0);
  EXPECT_DOUBLE_EQ(r.zcAllNoBed.value, 2.0);
  EXPECT_DOUBLE_EQ(r.rattlerFraction.value, 0.5);
  // Bulk contacts c1..c6 (c7's contact point is at z = 6.5): c1 and c4 are at the limit, only
  // c1 carries the contact law's flag.
  EXPECT_DOUBLE_EQ(r.nc.value, 2.0 / 6.0);
  EXPECT_DOUBLE_EQ(r.ncFlag.value, 1.0 / 6.0);
  EXPECT_DOUBLE_EQ(r.ncAll.value, 2.0 / 7.0);
  EXPECT_DOUBLE_EQ(r.sc.value, (3.0 - 2.0 / 6.0) * (12.0 / 5.0) / 2.0);
  EXPECT_DOUBLE_EQ(r.scNoRattlers.value, (3.0 - 2.0 / 6.0) * (7.0 / 3.0) / 2.0);
  EXPECT_DOUBLE_EQ(r.meanZetaElastic.value, (0.5 + 0.0 + 0.5 + 0.25) / 4.0);
  EXPECT_TRUE(std::isnan(r.zc.error)) << "one configuration: no error";

  // P(zeta): 6 bulk contacts in bins of 0.02; zeta = 1 and 1 - 1e-8 share the last bin.
  ASSERT_EQ(r.pzeta.size(), 50u);
  std::map<std::size_t, double> expected = {{0, 1}, {12, 1}, {25, 2}, {49, 2}};
  double integral = 0;
  for (std::size_t b = 0; b < 50; ++b) {
    const double want = expected.count(b) ? expected[b] / (6 * 0.02) : 0.0;
    EXPECT_NEAR(r.pzeta[b].value, want, 1e-9) << "bin " << b;
    integral += r.pzeta[b].value * 0.02;
  }
  EXPECT_NEAR(integral, 1.0, 1e-12);

  // A zero tolerance would count c4 as elastic.
  AnalysisParams strict = p;
  strict.plasticTolerance = 0;
  ContactStatistics cs0(strict);
  cs0.add(s, pileGeometry(s, strict));
  EXPECT_DOUBLE_EQ(cs0.result().nc.value, 1.0 / 6.0);
}

TEST(AnalysisContacts, NormalForcesAreScaledByTheMeanOfTheirOwnSlab) {
  // Bed top at z = 0. Two contacts with contact points in [2, 3) carry 1 and 3 (mean 2), three
  // in [5, 6) carry 10, 30 and 20 (mean 20): f = 0.5, 1.5 and 0.5, 1.5, 1.0.
  Snapshot s;
  s.box.lx = s.box.ly = 20;
  s.addParticle(1, ParticleType::Bed, 1.0, 1.0, 0.0);
  const double forces[5] = {1, 3, 10, 30, 20};
  const double heights[5] = {2.2, 2.8, 5.1, 5.5, 5.9};
  for (int k = 0; k < 5; ++k) {
    s.addParticle(2 + 2 * k, ParticleType::Mobile, 2.0 + 2 * k, 3.0, heights[k] + 0.45);
    s.addParticle(3 + 2 * k, ParticleType::Mobile, 2.0 + 2 * k, 3.0, heights[k] - 0.45);
  }
  for (std::uint32_t k = 0; k < 5; ++k)
    s.addContact(1 + 2 * k, 2 + 2 * k, forces[k], 0, 0, 0);
  AnalysisParams p;
  p.minContactsPerSlab = 2;
  const std::vector<double> f = normalisedNormalForces(s, 0.0, p);
  const double want[5] = {0.5, 1.5, 0.5, 1.5, 1.0};
  for (int k = 0; k < 5; ++k)
    EXPECT_DOUBLE_EQ(f[static_cast<std::size_t>(k)], want[k]) << "contact " << k;

  ContactStatistics cs(p);
  cs.add(s, pileGeometry(s, p));
  const auto r = cs.result();
  const double w = p.fLinearBin;
  for (std::size_t b = 0; b < r.pfLinear.size(); ++b) {
    const double count = b == 10 ? 2 : b == 20 ? 1 : b == 30 ? 2 : 0; // f = 0.5, 1.0, 1.5
    EXPECT_NEAR(r.pfLinear[b].value, count / (5 * w), 1e-9) << "bin " << b;
  }

  // A slab with fewer contacts than the minimum is left out, not normalised to f = 1.
  p.minContactsPerSlab = 3;
  const std::vector<double> g = normalisedNormalForces(s, 0.0, p);
  EXPECT_TRUE(std::isnan(g[0]) && std::isnan(g[1]));
  EXPECT_DOUBLE_EQ(g[4], 1.0);
}

TEST(AnalysisContacts, ForceDistributionIntegratesToOneWithMeanOneInEachSlab) {
  // Pressure growing with depth: exponential forces whose mean is 5 (40 - z), 2000 contacts.
  Snapshot s;
  s.box.lx = s.box.ly = 50;
  s.addParticle(1, ParticleType::Bed, 1.0, 1.0, 0.0);
  Random rng(9);
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const double zc = rng.uniform(0.5, 30.0), x = rng.uniform(0, 50), y = rng.uniform(0, 50);
    s.addParticle(2 + 2 * k, ParticleType::Mobile, x, y, zc + 0.45);
    s.addParticle(3 + 2 * k, ParticleType::Mobile, x, y, zc - 0.45);
  }
  std::vector<double> slabOf;
  for (int k = 0; k < n; ++k) {
    const double zc = s.z[static_cast<std::size_t>(1 + 2 * k)] - 0.45;
    const double fn = -5.0 * (40 - zc) * std::log(1 - rng.uniform());
    s.addContact(static_cast<std::uint32_t>(1 + 2 * k), static_cast<std::uint32_t>(2 + 2 * k), fn,
                 0, 0, 0);
    slabOf.push_back(std::floor(zc / 1.5));
  }
  AnalysisParams p;
  p.forceSlab = 1.5;
  p.fLinearMax = 40; // the whole tail inside the linear histogram
  p.fLinearBin = 0.05;
  const std::vector<double> f = normalisedNormalForces(s, 0.0, p);
  std::map<double, std::pair<double, int>> perSlab;
  for (int k = 0; k < n; ++k) {
    perSlab[slabOf[static_cast<std::size_t>(k)]].first += f[static_cast<std::size_t>(k)];
    perSlab[slabOf[static_cast<std::size_t>(k)]].second += 1;
  }
  ASSERT_EQ(perSlab.size(), 20u);
  for (const auto& [slab, e] : perSlab)
    EXPECT_NEAR(e.first / e.second, 1.0, 1e-12) << "slab " << slab;

  ContactStatistics cs(p);
  cs.add(s, pileGeometry(s, p));
  const auto r = cs.result();
  double integral = 0, mean = 0;
  for (std::size_t b = 0; b < r.pfLinear.size(); ++b) {
    integral += r.pfLinear[b].value * r.fLinear.width;
    mean += r.pfLinear[b].value * r.fLinear.width * r.fLinear.centre(b);
  }
  EXPECT_NEAR(integral, 1.0, 1e-12);
  // Bin centres stand for the contacts: the mean is exact to half a bin width at most.
  EXPECT_NEAR(mean, 1.0, 0.5 * p.fLinearBin);
  double logIntegral = 0;
  for (std::size_t b = 0; b < r.pfLog.size(); ++b)
    logIntegral += r.pfLog[b].value * (r.fLog.upper(b) - r.fLog.lower(b));
  EXPECT_NEAR(logIntegral, 1.0, 1e-3) << "f < 1e-4 falls below the logarithmic range";
  EXPECT_EQ(r.pfLeftOut, 0.0);
}
