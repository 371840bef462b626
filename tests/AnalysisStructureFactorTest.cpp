// S(q) by Gaussian-gridding FFT against the direct sum, a lattice (Bragg peaks of height N at
// the reciprocal lattice vectors, nothing elsewhere) and an ideal gas (S = 1).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "analysis/StructureFactor.hpp"
#include "model/Units.hpp"
#include "setup/Random.hpp"

using namespace chute;

namespace {
double directS(const std::vector<std::array<double, 3>>& pts, const std::array<double, 3>& q) {
  std::complex<double> rho = 0;
  for (const auto& r : pts)
    rho += std::exp(std::complex<double>(0, -(q[0] * r[0] + q[1] * r[1] + q[2] * r[2])));
  return std::norm(rho) / static_cast<double>(pts.size());
}
} // namespace

TEST(AnalysisStructureFactor, GriddedTransformMatchesTheDirectSum) {
  Random rng(4);
  const std::array<double, 3> len = {3.0, 4.0, 5.0};
  std::vector<std::array<double, 3>> pts;
  for (int k = 0; k < 60; ++k)
    pts.push_back({rng.uniform(0, len[0]), rng.uniform(0, len[1]), rng.uniform(0, len[2])});
  const ModeSpectrum ms = densityModes(pts, len, 8.0, 6);
  double worst = 0;
  int modes = 0;
  for (int kx = -ms.half(0) + 1; kx < ms.half(0); ++kx)
    for (int ky = -ms.half(1) + 1; ky < ms.half(1); ++ky)
      for (int kz = -ms.half(2) + 1; kz < ms.half(2); ++kz) {
        const double want = directS(pts, ms.q(kx, ky, kz));
        worst = std::max(worst, std::fabs(ms.at(kx, ky, kz) - want) / std::max(1.0, want));
        ++modes;
      }
  EXPECT_GT(modes, 1000);
  EXPECT_LT(worst, 1e-5);
}

TEST(AnalysisStructureFactor, SimpleCubicLatticeHasBraggPeaksOfHeightNOnly) {
  Snapshot s;
  s.box.lx = s.box.ly = 6;
  int id = 1;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 6; ++k)
        s.addParticle(id++, ParticleType::Mobile, i + 0.3, j + 0.3, k + 10.3);
  std::vector<std::array<double, 3>> pts;
  for (std::size_t k = 0; k < s.size(); ++k)
    pts.push_back({s.x[k], s.y[k], s.z[k] - 10.0});
  const ModeSpectrum ms = densityModes(pts, {6, 6, 6}, 14.0, 6);
  const double n = 216;
  for (int kx = -ms.half(0) + 1; kx < ms.half(0); ++kx)
    for (int ky = -ms.half(1) + 1; ky < ms.half(1); ++ky)
      for (int kz = 0; kz < ms.half(2); ++kz) {
        if (kx == 0 && ky == 0 && kz == 0)
          continue;
        // Reciprocal lattice of the unit cubic lattice: q = 2 pi (h, k, l), i.e. k_a = 6 x integer.
        const bool bragg = kx % 6 == 0 && ky % 6 == 0 && kz % 6 == 0;
        if (bragg)
          EXPECT_NEAR(ms.at(kx, ky, kz), n, 1e-4 * n) << kx << " " << ky << " " << kz;
        else
          EXPECT_LT(ms.at(kx, ky, kz), 1e-6 * n) << kx << " " << ky << " " << kz;
      }

  // Through the radial average: the largest mode is a Bragg peak, in the bin of |q| = 2 pi.
  AnalysisParams p;
  p.sqMax = 7.0;
  StructureFactor sf(p);
  sf.add(s, Slab{10.0, 16.0});
  const auto r = sf.result();
  EXPECT_NEAR(r.sMax, n, 1e-4 * n);
  EXPECT_NEAR(std::hypot(r.qOfMax[0], r.qOfMax[1], r.qOfMax[2]), 2 * kPi, 1e-12);
  const std::size_t b = static_cast<std::size_t>(r.q.index(2 * kPi));
  // The bin holds the six Bragg modes (+-x, +-y, +-z) among r.modes[b] modes.
  EXPECT_NEAR(r.s[b].value, 6 * n / r.modes[b], 1e-3);
}

TEST(AnalysisStructureFactor, IdealGasHasSEqualToOne) {
  AnalysisParams p;
  p.sqMax = 12.0;
  p.sqBin = 0.5;
  p.blocks = 8;
  StructureFactor sf(p);
  Random rng(8);
  for (int frame = 0; frame < 8; ++frame) {
    Snapshot s;
    s.box.lx = s.box.ly = 10;
    for (int k = 0; k < 2000; ++k)
      s.addParticle(k + 1, ParticleType::Mobile, rng.uniform(0, 10), rng.uniform(0, 10),
                    rng.uniform(2, 10));
    sf.add(s, Slab{2.0, 10.0});
  }
  const auto r = sf.result();
  double sum = 0, modes = 0;
  for (std::size_t b = 2; b < r.q.count; ++b) { // |q| >= 1 / d
    EXPECT_NEAR(r.s[b].value, 1.0, std::max(0.1, 5 * r.s[b].error)) << "q = " << r.q.centre(b);
    sum += r.s[b].value * r.modes[b];
    modes += r.modes[b];
  }
  EXPECT_NEAR(sum / modes, 1.0, 0.01);
  EXPECT_LT(r.sMax, 25.0) << "an exponential variable over ~1e5 modes stays below ~ln(1e5) x 2";
}
