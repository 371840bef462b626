// g(r) of the slab analysis against an ideal gas (exactly 1 with the slab normalisation) and an
// FCC block (shells at 1, sqrt 2, sqrt 3, 2 d holding 12, 6, 24, 12 neighbours).
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/PairCorrelation.hpp"
#include "model/Units.hpp"
#include "setup/Random.hpp"

using namespace chute;

namespace {
Snapshot emptyBox(double lx, double ly) {
  Snapshot s;
  s.box.lx = lx;
  s.box.ly = ly;
  return s;
}

// Neighbours per centre in [r1, r2): rho * sum over bins of g * shell volume. Exact when the
// partner slab contains every shell (the normalisation is then rho times the full shell).
double neighbours(const PairCorrelationResult& r, double r1, double r2) {
  double n = 0;
  for (std::size_t b = 0; b < r.r.count; ++b)
    if (r.r.centre(b) >= r1 && r.r.centre(b) < r2)
      n += r.density * r.g[b].value * 4.0 / 3.0 * kPi *
           (std::pow(r.r.upper(b), 3) - std::pow(r.r.lower(b), 3));
  return n;
}
} // namespace

TEST(AnalysisPairCorrelation, ShellSlabVolumeMatchesGeometry) {
  // Shell far from both planes: the whole shell.
  EXPECT_NEAR(shellSlabVolume(5.0, 1.0, 1.2, 0.0, 10.0), 4.0 / 3.0 * kPi * (1.728 - 1.0), 1e-12);
  // A thin shell of radius ~r centred in a slab of thickness t << r: the zone has area 2 pi r t.
  const double r = 3.0, dr = 1e-4, t = 0.5;
  EXPECT_NEAR(shellSlabVolume(0.0, r, r + dr, -t / 2, t / 2) / dr, 2 * kPi * r * t, 1e-3);
  // Centre on a face: exactly half of the shell lies on each side.
  EXPECT_NEAR(shellSlabVolume(2.0, 0.3, 0.9, 2.0, 10.0), 0.5 * 4.0 / 3.0 * kPi * (0.729 - 0.027),
              1e-12);
  // Additive over a partition of the slab, including a centre outside the slab.
  for (double zc : {0.7, 1.9, 3.4})
    EXPECT_NEAR(shellSlabVolume(zc, 0.4, 2.0, 0.0, 1.3) + shellSlabVolume(zc, 0.4, 2.0, 1.3, 2.5),
                shellSlabVolume(zc, 0.4, 2.0, 0.0, 2.5), 1e-12);
}

TEST(AnalysisPairCorrelation, IdealGasInAThinSlabGivesOne) {
  // The slab is only 4 d thick and g(r) runs to 3 d: without the shell-in-slab normalisation
  // g would fall to about 1 - r / (2 x 4) = 0.6 at the largest r.
  AnalysisParams p;
  p.grBin = 0.1;
  p.grMax = 3.0;
  p.blocks = 6;
  const double lx = 12, ly = 12, zlo = 5, zhi = 9;
  PairCorrelation gr(p, emptyBox(lx, ly).box);
  Random rng(3);
  for (int frame = 0; frame < 6; ++frame) {
    Snapshot s = emptyBox(lx, ly);
    for (int k = 0; k < 3000; ++k)
      s.addParticle(k + 1, ParticleType::Mobile, rng.uniform(0, lx), rng.uniform(0, ly),
                    rng.uniform(zlo, zhi));
    // Spheres outside the slab must not count as partners.
    for (int k = 0; k < 300; ++k)
      s.addParticle(3001 + k, ParticleType::Mobile, rng.uniform(0, lx), rng.uniform(0, ly),
                    rng.uniform(zhi, zhi + 1.0));
    gr.add(s, Slab{zlo, zhi});
  }
  const auto r = gr.result();
  ASSERT_EQ(r.r.count, 30u);
  double worst = 0;
  for (std::size_t b = 3; b < r.r.count; ++b) { // r >= 0.3 d: enough pairs per bin
    EXPECT_NEAR(r.g[b].value, 1.0, 0.03) << "r = " << r.r.centre(b);
    EXPECT_LT(std::fabs(r.g[b].value - 1.0), 5 * r.g[b].error + 1e-3) << "r = " << r.r.centre(b);
    worst = std::max(worst, std::fabs(r.g[b].value - 1.0));
  }
  EXPECT_NEAR(r.density, 2999.0 / (lx * ly * (zhi - zlo)), 1e-12);
}

TEST(AnalysisPairCorrelation, FccBlockHasItsShellsAtTheRightRadiiWithTheRightCounts) {
  // FCC with nearest-neighbour distance d: cube side a = sqrt 2 d, 4 spheres per cube.
  const double a = std::sqrt(2.0);
  const int cells = 6;
  const double lx = cells * a, ly = cells * a;
  Snapshot s = emptyBox(lx, ly);
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  int id = 1;
  for (int k = 0; k < 10; ++k)
    for (int j = 0; j < cells; ++j)
      for (int i = 0; i < cells; ++i)
        for (const auto& q : basis)
          s.addParticle(id++, ParticleType::Mobile, (i + q[0] + 0.25) * a, (j + q[1] + 0.25) * a,
                        (k + q[2]) * a + 1.0);
  AnalysisParams p;
  p.grBin = 0.01;
  p.grMax = 2.2;
  PairCorrelation gr(p, s.box);
  // Centres in the middle layers; partners 2.5 d beyond, so that every shell is complete.
  const Slab centres{1.0 + 4.5 * a - 0.01, 1.0 + 5.5 * a - 0.01};
  gr.add(s, centres, 2.5);
  const auto r = gr.result();

  const struct {
    double radius;
    double count;
  } shells[] = {{1.0, 12}, {std::sqrt(2.0), 6}, {std::sqrt(3.0), 24}, {2.0, 12}};
  for (const auto& sh : shells) {
    EXPECT_NEAR(neighbours(r, sh.radius - 0.02, sh.radius + 0.02), sh.count, 1e-9)
        << "shell at r = " << sh.radius;
    // The peak sits in the bin that holds the shell radius.
    const long b = r.r.index(sh.radius + 1e-9);
    EXPECT_GT(r.g[static_cast<std::size_t>(b)].value + r.g[static_cast<std::size_t>(b - 1)].value,
              10.0);
  }
  EXPECT_NEAR(neighbours(r, 0.0, 2.15), 12 + 6 + 24 + 12, 1e-9) << "nothing between the shells";
  EXPECT_NEAR(neighbours(r, 1.05, 1.38), 0.0, 1e-12);

  // With centres and partners in the same slab (production) the shells stay where they are.
  PairCorrelation same(p, s.box);
  same.add(s, centres, 0.0);
  const auto q = same.result();
  for (std::size_t b = 0; b < q.r.count; ++b) {
    const double rc = q.r.centre(b);
    bool nearShell = false;
    for (const auto& sh : shells)
      nearShell = nearShell || std::fabs(rc - sh.radius) < 0.011;
    if (!nearShell) {
      EXPECT_EQ(q.g[b].value, 0.0) << "r = " << rc;
    }
  }
}
