// The static structure factor S(q) = |sum_j exp(-i q.r_j)|^2 / N of the mobile spheres in the
// bulk slab, on the wave vectors of the slab taken as a periodic box, by a 3-D FFT (FFTW).
#pragma once

#include <array>
#include <vector>

#include "analysis/AnalysisParams.hpp"
#include "analysis/Binning.hpp"
#include "analysis/BlockAverage.hpp"
#include "sim/Snapshot.hpp"

namespace chute {

// S on every mode q = 2 pi (kx / Lx, ky / Ly, kz / Lz) with |k_a| < m_a / 2 and kz >= 0 (the
// other half follows from S(-q) = S(q)).
struct ModeSpectrum {
  std::array<int, 3> m{};         // modes per axis (even)
  std::array<double, 3> length{}; // box sides, d
  std::size_t points = 0;
  std::vector<double> s;

  int half(int a) const { return m[static_cast<std::size_t>(a)] / 2; }
  // S at integer mode (kx, ky, kz); |k_a| < m_a / 2.
  double at(int kx, int ky, int kz) const;
  std::array<double, 3> q(int kx, int ky, int kz) const;
};

// rho(q) = sum_j exp(-i q.r_j) for points in [0, L_a) on all modes with |q_a| <= qMax, by
// Gaussian gridding on a twice-oversampled grid and one real-to-complex FFT (Greengard and
// Lee, SIAM Rev. 46, 443 (2004)). With spread = 6 grid points either side the relative error of
// rho is about 1e-6: no window deconvolution or aliasing artefacts, unlike cloud-in-cell.
ModeSpectrum densityModes(const std::vector<std::array<double, 3>>& points,
                          const std::array<double, 3>& length, double qMax, int spread);

struct StructureFactorResult {
  LinearBins q;
  std::vector<Estimate> s;   // S averaged over the modes in each |q| bin
  std::vector<double> modes; // modes per bin and configuration (counting q and -q)
  double sMax = 0;           // the largest S of a single mode in any configuration
  std::array<double, 3> qOfMax{};
};

// The slab [zlo, zhi) is treated as periodic in z too: its faces cut the structure, which
// matters only for the few modes with q_z of order 2 pi / (slab thickness).
class StructureFactor {
public:
  explicit StructureFactor(const AnalysisParams& p);
  void add(const Snapshot& s, const Slab& slab);
  StructureFactorResult result() const;
  bool consistent() const { return series_.consistent(); }
  template <class Archive> void visit(Archive& a) {
    a(bins_);
    series_.visit(a);
    a(sMax_);
    a(qOfMax_);
  }

private:
  AnalysisParams p_;
  LinearBins bins_;
  BlockAverage series_; // per bin: sum of S over modes, mode count
  double sMax_ = 0;
  std::array<double, 3> qOfMax_{};
};

} // namespace chute
