// Slab pair correlation: a cell search over the partner slab and the exact shell normalisation.
#include "analysis/PairCorrelation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>

#include "model/Units.hpp"

namespace chute {

double shellSlabVolume(double zc, double r1, double r2, double zlo, double zhi) {
  if (!(r2 > r1) || !(zhi > zlo))
    return 0.0;
  auto height = [&](double r) {
    return std::max(0.0, std::min(zhi, zc + r) - std::max(zlo, zc - r));
  };
  // h(r) is linear between the radii at which the sphere starts to cross a plane.
  double cuts[4] = {r1, std::fabs(zc - zlo), std::fabs(zc - zhi), r2};
  std::sort(cuts + 1, cuts + 3);
  double v = 0, u = r1;
  for (int k = 1; k < 4; ++k) {
    const double w = std::clamp(cuts[k], r1, r2);
    if (w <= u)
      continue;
    const double hu = height(u), hw = height(w);
    const double beta = (hw - hu) / (w - u), alpha = hu - beta * u;
    v += alpha * (w * w - u * u) / 2.0 + beta * (w * w * w - u * u * u) / 3.0;
    u = w;
  }
  return 2.0 * kPi * v;
}

PairCorrelation::PairCorrelation(const AnalysisParams& p, const PeriodicBox& box)
    : blocks_(p.blocks) {
  // Beyond half the box a sphere would meet its own periodic image.
  const double rMax = std::min(p.grMax, 0.5 * std::min(box.lx, box.ly));
  bins_ = LinearBins{0.0, p.grBin, static_cast<std::size_t>(std::floor(rMax / p.grBin + 1e-9))};
  series_ = BlockAverage(2 * bins_.count + 2);
}

void PairCorrelation::add(const Snapshot& s, const Slab& centres, double partnerMargin) {
  const Slab part{centres.zlo - partnerMargin, centres.zhi + partnerMargin};
  const std::size_t nb = bins_.count;
  std::vector<double> v(series_.channels(), 0.0);
  v[2 * nb + 1] = 1.0;
  std::vector<std::uint32_t> partners;
  for (std::size_t k = 0; k < s.size(); ++k)
    if (s.isMobile(k) && part.contains(s.z[k]))
      partners.push_back(static_cast<std::uint32_t>(k));
  if (partners.size() < 2 || !(part.thickness() > 0) || nb == 0) {
    series_.add(v);
    return;
  }
  const double rMax = bins_.hi(), rMax2 = rMax * rMax;
  const double lx = s.box.lx, ly = s.box.ly;
  const double rho = static_cast<double>(partners.size() - 1) / (lx * ly * part.thickness());
  v[2 * nb] = rho;

  // Cells at least rMax wide; with fewer than three along an axis, visit each cell once.
  const int ncx = std::max(1, static_cast<int>(lx / rMax));
  const int ncy = std::max(1, static_cast<int>(ly / rMax));
  const int ncz = std::max(1, static_cast<int>(part.thickness() / rMax));
  auto cellIndex = [&](double x, double y, double z) {
    const int cx = std::min(ncx - 1, static_cast<int>(x / lx * ncx));
    const int cy = std::min(ncy - 1, static_cast<int>(y / ly * ncy));
    const int cz =
        std::clamp(static_cast<int>((z - part.zlo) / part.thickness() * ncz), 0, ncz - 1);
    return std::array<int, 3>{cx, cy, cz};
  };
  std::vector<std::vector<std::uint32_t>> cells(static_cast<std::size_t>(ncx * ncy * ncz));
  auto linear = [&](int cx, int cy, int cz) {
    return static_cast<std::size_t>(cx + ncx * (cy + ncy * cz));
  };
  for (std::uint32_t k : partners) {
    const auto c = cellIndex(s.x[k], s.y[k], s.z[k]);
    cells[linear(c[0], c[1], c[2])].push_back(k);
  }
  auto neighbourCells = [](int c, int n, bool periodic) {
    std::set<int> out;
    for (int d = -1; d <= 1; ++d) {
      const int m = c + d;
      if (periodic)
        out.insert(((m % n) + n) % n);
      else if (m >= 0 && m < n)
        out.insert(m);
    }
    return out;
  };

  std::size_t interior = 0;
  for (std::uint32_t i : partners) {
    if (!centres.contains(s.z[i]))
      continue;
    const auto c = cellIndex(s.x[i], s.y[i], s.z[i]);
    for (int cz : neighbourCells(c[2], ncz, false))
      for (int cy : neighbourCells(c[1], ncy, true))
        for (int cx : neighbourCells(c[0], ncx, true))
          for (std::uint32_t j : cells[linear(cx, cy, cz)]) {
            if (j == i)
              continue;
            double dx = s.x[i] - s.x[j], dy = s.y[i] - s.y[j];
            dx -= lx * std::nearbyint(dx / lx);
            dy -= ly * std::nearbyint(dy / ly);
            const double dz = s.z[i] - s.z[j];
            const double r2 = dx * dx + dy * dy + dz * dz;
            if (r2 >= rMax2)
              continue;
            const long b = bins_.index(std::sqrt(r2));
            if (b >= 0)
              v[static_cast<std::size_t>(b)] += 1.0;
          }
    // Shells of a centre at least rMax from both faces lie wholly inside: add the full ones.
    const bool inside = s.z[i] - part.zlo >= rMax && part.zhi - s.z[i] >= rMax;
    if (inside)
      ++interior;
    else
      for (std::size_t b = 0; b < nb; ++b)
        v[nb + b] +=
            rho * shellSlabVolume(s.z[i], bins_.lower(b), bins_.upper(b), part.zlo, part.zhi);
  }
  for (std::size_t b = 0; b < nb; ++b)
    v[nb + b] += static_cast<double>(interior) * rho * 4.0 / 3.0 * kPi *
                 (std::pow(bins_.upper(b), 3) - std::pow(bins_.lower(b), 3));
  series_.add(v);
}

PairCorrelationResult PairCorrelation::result() const {
  const BlockingSums ps = series_.errorSums(blocks_);
  PairCorrelationResult r;
  r.r = bins_;
  r.rMax = bins_.count ? bins_.hi() : 0.0;
  const std::size_t nb = bins_.count;
  for (std::size_t b = 0; b < nb; ++b)
    r.g.push_back(ps.estimate([=](std::span<const double> v) {
      return v[nb + b] > 0 ? v[b] / v[nb + b] : std::numeric_limits<double>::quiet_NaN();
    }));
  r.density = ps.all[2 * nb + 1] > 0 ? ps.all[2 * nb] / ps.all[2 * nb + 1] : 0.0;
  return r;
}

} // namespace chute
