// Gaussian gridding type-1 NUFFT of the point density, and the radial average of |rho|^2 / N.
#include "analysis/StructureFactor.hpp"

#include <cmath>
#include <complex>
#include <stdexcept>

#include <fftw3.h>

#include "model/Units.hpp"

namespace chute {

double ModeSpectrum::at(int kx, int ky, int kz) const {
  if (kz < 0) {
    kx = -kx;
    ky = -ky;
    kz = -kz;
  }
  const auto ix = static_cast<std::size_t>(kx + half(0));
  const auto iy = static_cast<std::size_t>(ky + half(1));
  return s[(ix * static_cast<std::size_t>(m[1]) + iy) * static_cast<std::size_t>(half(2)) +
           static_cast<std::size_t>(kz)];
}

std::array<double, 3> ModeSpectrum::q(int kx, int ky, int kz) const {
  return {2 * kPi * kx / length[0], 2 * kPi * ky / length[1], 2 * kPi * kz / length[2]};
}

namespace {
// The smallest n' >= n whose prime factors are 2, 3, 5 and 7: FFTW is several times faster on
// those sizes than on sizes with a large prime factor.
int fftFriendly(int n) {
  for (int m = n;; ++m) {
    int r = m;
    for (int f : {2, 3, 5, 7})
      while (r % f == 0)
        r /= f;
    if (r == 1)
      return m;
  }
}
} // namespace

ModeSpectrum densityModes(const std::vector<std::array<double, 3>>& points,
                          const std::array<double, 3>& length, double qMax, int spread) {
  ModeSpectrum out;
  out.length = length;
  out.points = points.size();
  std::array<int, 3> mr{};
  std::array<double, 3> tau{}, h{};
  for (std::size_t a = 0; a < 3; ++a) {
    // Modes k with |k| < m/2 cover |q| <= qMax: m/2 - 1 >= qMax L / (2 pi).
    out.m[a] = 2 * (static_cast<int>(std::ceil(qMax * length[a] / (2 * kPi))) + 1);
    // Oversampling R = mr / m >= 2: tau = pi spread / (m^2 R (R - 1/2)).
    mr[a] = fftFriendly(2 * out.m[a]);
    h[a] = 2 * kPi / mr[a];
    const double ratio = static_cast<double>(mr[a]) / out.m[a];
    tau[a] = kPi * spread / (out.m[a] * out.m[a] * ratio * (ratio - 0.5));
  }
  const std::size_t nx = static_cast<std::size_t>(mr[0]), ny = static_cast<std::size_t>(mr[1]),
                    nz = static_cast<std::size_t>(mr[2]);
  const std::size_t nzc = nz / 2 + 1;
  double* grid = fftw_alloc_real(nx * ny * nz);
  fftw_complex* spec = fftw_alloc_complex(nx * ny * nzc);
  if (!grid || !spec)
    throw std::runtime_error("S(q): cannot allocate the FFT grid");
  std::fill(grid, grid + nx * ny * nz, 0.0);

  const int w = 2 * spread;
  std::vector<double> wx(static_cast<std::size_t>(w)), wy(wx.size()), wz(wx.size());
  std::vector<std::size_t> ix(wx.size()), iy(wx.size()), iz(wx.size());
  auto weights = [&](std::size_t a, double xi, std::vector<double>& wt,
                     std::vector<std::size_t>& idx) {
    const int m0 = static_cast<int>(std::floor(xi / h[a]));
    for (int l = 0; l < w; ++l) {
      const int mm = m0 - spread + 1 + l;
      const double d = xi - mm * h[a];
      wt[static_cast<std::size_t>(l)] = std::exp(-d * d / (4 * tau[a]));
      idx[static_cast<std::size_t>(l)] = static_cast<std::size_t>(((mm % mr[a]) + mr[a]) % mr[a]);
    }
  };
  for (const auto& p : points) {
    weights(0, 2 * kPi * p[0] / length[0], wx, ix);
    weights(1, 2 * kPi * p[1] / length[1], wy, iy);
    weights(2, 2 * kPi * p[2] / length[2], wz, iz);
    for (std::size_t i = 0; i < wx.size(); ++i)
      for (std::size_t j = 0; j < wy.size(); ++j) {
        const double wij = wx[i] * wy[j];
        double* row = grid + (ix[i] * ny + iy[j]) * nz;
        for (std::size_t k = 0; k < wz.size(); ++k)
          row[iz[k]] += wij * wz[k];
      }
  }

  fftw_plan plan = fftw_plan_dft_r2c_3d(mr[0], mr[1], mr[2], grid, spec, FFTW_ESTIMATE);
  fftw_execute(plan);
  fftw_destroy_plan(plan);

  // sum_j exp(-i k xi_j) = h F(k) exp(k^2 tau) / (2 sqrt(pi tau)) on each axis.
  auto factor = [&](std::size_t a, int k) {
    return h[a] * std::exp(k * k * tau[a]) / (2 * std::sqrt(kPi * tau[a]));
  };
  const int hx = out.half(0), hy = out.half(1), hz = out.half(2);
  out.s.assign(static_cast<std::size_t>(out.m[0]) * static_cast<std::size_t>(out.m[1]) *
                   static_cast<std::size_t>(hz),
               0.0);
  const double n = static_cast<double>(std::max<std::size_t>(1, points.size()));
  for (int kx = -hx + 1; kx < hx; ++kx)
    for (int ky = -hy + 1; ky < hy; ++ky)
      for (int kz = 0; kz < hz; ++kz) {
        const std::size_t gx = static_cast<std::size_t>(kx < 0 ? mr[0] + kx : kx);
        const std::size_t gy = static_cast<std::size_t>(ky < 0 ? mr[1] + ky : ky);
        const fftw_complex& c = spec[(gx * ny + gy) * nzc + static_cast<std::size_t>(kz)];
        const double f = factor(0, kx) * factor(1, ky) * factor(2, kz);
        const double re = c[0] * f, im = c[1] * f;
        out.s[(static_cast<std::size_t>(kx + hx) * static_cast<std::size_t>(out.m[1]) +
               static_cast<std::size_t>(ky + hy)) *
                  static_cast<std::size_t>(hz) +
              static_cast<std::size_t>(kz)] = (re * re + im * im) / n;
      }
  fftw_free(grid);
  fftw_free(spec);
  return out;
}

StructureFactor::StructureFactor(const AnalysisParams& p)
    : p_(p), bins_(LinearBins::covering(0.0, p.sqMax, p.sqBin)), series_(2 * bins_.count) {}

void StructureFactor::add(const Snapshot& s, const Slab& slab) {
  std::vector<double> v(series_.channels(), 0.0);
  std::vector<std::array<double, 3>> pts;
  for (std::size_t k = 0; k < s.size(); ++k)
    if (s.isMobile(k) && slab.contains(s.z[k]))
      pts.push_back({s.x[k], s.y[k], s.z[k] - slab.zlo});
  if (pts.size() < 2 || !(slab.thickness() > 0)) {
    series_.add(v);
    return;
  }
  const ModeSpectrum ms =
      densityModes(pts, {s.box.lx, s.box.ly, slab.thickness()}, p_.sqMax, p_.sqSpread);
  const std::size_t nb = bins_.count;
  for (int kx = -ms.half(0) + 1; kx < ms.half(0); ++kx)
    for (int ky = -ms.half(1) + 1; ky < ms.half(1); ++ky)
      for (int kz = 0; kz < ms.half(2); ++kz) {
        if (kz == 0 && (ky < 0 || (ky == 0 && kx <= 0)))
          continue; // q = 0, and the kz = 0 modes already met as -q
        const auto q = ms.q(kx, ky, kz);
        const double qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
        const long b = bins_.index(qn);
        if (b < 0)
          continue;
        const double sk = ms.at(kx, ky, kz);
        v[static_cast<std::size_t>(b)] += 2 * sk; // q and -q
        v[nb + static_cast<std::size_t>(b)] += 2;
        if (sk > sMax_) {
          sMax_ = sk;
          qOfMax_ = q;
        }
      }
  series_.add(v);
}

StructureFactorResult StructureFactor::result() const {
  const BlockingSums ps = series_.errorSums(p_.blocks);
  StructureFactorResult r;
  r.q = bins_;
  const std::size_t nb = bins_.count;
  const double frames = static_cast<double>(std::max<std::size_t>(1, series_.frames()));
  for (std::size_t b = 0; b < nb; ++b) {
    r.s.push_back(ps.estimate([=](std::span<const double> v) {
      return v[nb + b] > 0 ? v[b] / v[nb + b] : std::numeric_limits<double>::quiet_NaN();
    }));
    r.modes.push_back(ps.all[nb + b] / frames);
  }
  r.sMax = sMax_;
  r.qOfMax = qOfMax_;
  return r;
}

} // namespace chute
