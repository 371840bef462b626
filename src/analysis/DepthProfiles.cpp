// Per-bin sums of one configuration; profiles and bulk values are ratios of pooled sums.
#include "analysis/DepthProfiles.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "model/Units.hpp"
#include "sim/Observables.hpp"

namespace chute {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kBelowBed = 2.0; // d: bins start this far below the bed top (bed contacts)

// Channels of one bin.
enum BinChannel : std::size_t {
  cN,
  cVol,
  cV,                    // 3: sum v_x, v_y, v_z
  cVV = cV + 3,          // 6: sum v_a v_b, kSymmetricComponents
  cRot = cVV + 6,        // sum of rotational kinetic energy
  cStress = cRot + 1,    // 9: sum b_a F_b (fraction inside), kStressComponents
  cFabric = cStress + 9, // 6: sum n_a n_b, kSymmetricComponents
  cContacts = cFabric + 6,
  cFn,
  cWeightZ, // sum over spheres above of m g cos(theta) (bin-averaged)
  cWeightX, // the same with sin(theta)
  kPerBin
};
// Channels after the bins.
enum ScalarChannel : std::size_t {
  sFrames,
  sBulkSphereVolume,
  sBulkVolume,
  sBulkN,
  sBulkKeTrans,
  sBulkKeRot,
  sAllN,
  sAllKeTrans,
  sAllKeRot,
  sBedTop,
  sSurface,
  sBulkLo,
  sBulkHi,
  kScalars
};
constexpr int kSym[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};

double safeDiv(double a, double b) {
  return b != 0 ? a / b : kNaN;
}
} // namespace

PrincipalStress principalStress(const std::array<double, 9>& s) {
  Eigen::Matrix3d m;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      m(a, b) =
          0.5 * (s[static_cast<std::size_t>(3 * a + b)] + s[static_cast<std::size_t>(3 * b + a)]);
  PrincipalStress p;
  if (!m.allFinite()) {
    p.values = {kNaN, kNaN, kNaN};
    p.majorAngleDeg = p.majorOutOfPlane = kNaN;
    return p;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m);
  const auto& ev = es.eigenvalues(); // ascending
  p.values = {ev(2), ev(1), ev(0)};
  const Eigen::Vector3d e = es.eigenvectors().col(2);
  double angle = std::atan2(e(2), e(0)) * 180.0 / kPi;
  // A direction, not a vector: fold into (-90, 90].
  if (angle > 90.0)
    angle -= 180.0;
  if (angle <= -90.0)
    angle += 180.0;
  p.majorAngleDeg = angle;
  p.majorOutOfPlane = std::fabs(e(1));
  return p;
}

DepthProfiles::DepthProfiles(const AnalysisParams& p, double hMax)
    : p_(p), bins_(LinearBins::covering(-kBelowBed, std::max(hMax, 1.0), p.profileBin)) {
  series_ = BlockAverage(bins_.count * kPerBin + kScalars);
}

void DepthProfiles::add(const Snapshot& s, const PileGeometry& g) {
  std::vector<double> v(series_.channels(), 0.0);
  const std::size_t nb = bins_.count;
  double* scal = v.data() + nb * kPerBin;
  auto bin = [&](std::size_t b) { return v.data() + b * kPerBin; };
  area_ = s.box.lx * s.box.ly;
  const double th = s.thetaDeg * kPi / 180.0;
  tanTheta_ = std::tan(th);
  const double wz = kMass * s.gravity * std::cos(th), wx = kMass * s.gravity * std::sin(th);

  scal[sFrames] = 1;
  scal[sBedTop] = g.bedTop;
  scal[sSurface] = g.surface;
  scal[sBulkLo] = g.bulk.zlo;
  scal[sBulkHi] = g.bulk.zhi;
  scal[sBulkVolume] = area_ * std::max(0.0, g.bulk.thickness());

  const double w = bins_.width;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (!s.isMobile(k))
      continue;
    const double ke = 0.5 * kMass * (s.vx[k] * s.vx[k] + s.vy[k] * s.vy[k] + s.vz[k] * s.vz[k]);
    const double kr = 0.5 * kInertia * (s.wx[k] * s.wx[k] + s.wy[k] * s.wy[k] + s.wz[k] * s.wz[k]);
    scal[sAllN] += 1;
    scal[sAllKeTrans] += ke;
    scal[sAllKeRot] += kr;
    if (g.bulk.thickness() > 0) {
      scal[sBulkSphereVolume] += sphereSlabVolume(s.z[k], g.bulk.zlo, g.bulk.zhi);
      if (g.bulk.contains(s.z[k])) {
        scal[sBulkN] += 1;
        scal[sBulkKeTrans] += ke;
        scal[sBulkKeRot] += kr;
      }
    }
    const double h = s.z[k] - g.bedTop;
    // Volume: every bin the sphere reaches.
    const double first = std::floor((h - kRadius - bins_.lo) / w);
    const double last = std::floor((h + kRadius - bins_.lo) / w);
    for (double fb = std::max(first, 0.0); fb <= std::min(last, static_cast<double>(nb) - 1.0);
         fb += 1.0) {
      const auto ub = static_cast<std::size_t>(fb);
      bin(ub)[cVol] += sphereSlabVolume(h, bins_.lower(ub), bins_.upper(ub));
    }
    // Weight above: the part of each bin below the sphere's centre, as a fraction of the bin.
    for (std::size_t b = 0; b < nb; ++b) {
      const double frac = std::clamp((h - bins_.lower(b)) / w, 0.0, 1.0);
      if (frac <= 0)
        break;
      bin(b)[cWeightZ] += wz * frac;
      bin(b)[cWeightX] += wx * frac;
    }
    const long bc = bins_.index(h);
    if (bc < 0)
      continue;
    double* q = bin(static_cast<std::size_t>(bc));
    const double vel[3] = {s.vx[k], s.vy[k], s.vz[k]};
    q[cN] += 1;
    for (int a = 0; a < 3; ++a)
      q[cV + static_cast<std::size_t>(a)] += vel[a];
    for (std::size_t c = 0; c < 6; ++c)
      q[cVV + c] += vel[kSym[c][0]] * vel[kSym[c][1]];
    q[cRot] += kr;
  }

  for (const auto& c : s.contacts) {
    const double b[3] = {c.bx, c.by, c.bz};
    const double f[3] = {c.fnx + c.ftx, c.fny + c.fty, c.fnz + c.ftz};
    const double za = s.z[c.a] - g.bedTop, zb = za - c.bz;
    const double lo = std::min(za, zb), hi = std::max(za, zb), len = hi - lo;
    const double r = c.length();
    const double n[3] = {b[0] / r, b[1] / r, b[2] / r};
    const double mid = 0.5 * (za + zb);
    auto addStress = [&](std::size_t ub, double frac) {
      double* q = bin(ub);
      for (int a = 0; a < 3; ++a)
        for (int e = 0; e < 3; ++e)
          q[cStress + static_cast<std::size_t>(3 * a + e)] += frac * b[a] * f[e];
    };
    if (len < 1e-12 * w) {
      if (const long bm = bins_.index(mid); bm >= 0)
        addStress(static_cast<std::size_t>(bm), 1.0);
    } else {
      for (std::size_t ub = 0; ub < nb; ++ub) {
        const double inside = std::min(hi, bins_.upper(ub)) - std::max(lo, bins_.lower(ub));
        if (inside > 0)
          addStress(ub, inside / len);
      }
    }
    const long bm = bins_.index(mid);
    if (bm < 0)
      continue;
    double* q = bin(static_cast<std::size_t>(bm));
    for (std::size_t k = 0; k < 6; ++k)
      q[cFabric + k] += n[kSym[k][0]] * n[kSym[k][1]];
    q[cContacts] += 1;
    q[cFn] += std::fabs(c.normalForce());
  }
  series_.add(v);
}

DepthProfilesResult DepthProfiles::result() const {
  const BlockingSums ps = series_.errorSums(p_.blocks);
  const std::size_t nb = bins_.count;
  // Lambdas below capture copies, not this.
  const LinearBins bins = bins_;
  const double area = area_, binVolume = area_ * bins_.width, fitFrom = p_.bagnoldFitFrom;
  DepthProfilesResult r;
  r.h = bins;
  r.tanTheta = tanTheta_;
  auto at = [](std::span<const double> v, std::size_t b, std::size_t c) {
    return v[b * kPerBin + c];
  };
  auto sc = [nb](std::span<const double> v, std::size_t c) { return v[nb * kPerBin + c]; };
  // Stress components of bin b from pooled sums (frames x bin volume in the denominator).
  auto kineticOf = [=](std::span<const double> v, std::size_t b, std::size_t c) {
    const double n = at(v, b, cN);
    if (!(n > 0))
      return 0.0; // an empty bin carries no momentum flux
    const int i = kSym[c][0], j = kSym[c][1];
    const double flux = at(v, b, cVV + c) - at(v, b, cV + static_cast<std::size_t>(i)) *
                                                at(v, b, cV + static_cast<std::size_t>(j)) / n;
    return kMass * flux / (sc(v, sFrames) * binVolume);
  };
  auto contactOf = [=](std::span<const double> v, std::size_t b, std::size_t c) {
    return at(v, b, cStress + c) / (sc(v, sFrames) * binVolume);
  };
  auto symIndex = [](int a, int e) {
    for (std::size_t c = 0; c < 6; ++c)
      if ((kSym[c][0] == a && kSym[c][1] == e) || (kSym[c][0] == e && kSym[c][1] == a))
        return c;
    return std::size_t{0};
  };
  auto totalOf = [=](std::span<const double> v, std::size_t b, int a, int e) {
    return contactOf(v, b, static_cast<std::size_t>(3 * a + e)) + kineticOf(v, b, symIndex(a, e));
  };

  for (std::size_t b = 0; b < nb; ++b) {
    auto est = [&](auto f) { return ps.estimate([=](std::span<const double> v) { return f(v); }); };
    r.phi.push_back(est([=](auto v) { return at(v, b, cVol) / (sc(v, sFrames) * binVolume); }));
    r.density.push_back(est([=](auto v) { return at(v, b, cN) / (sc(v, sFrames) * binVolume); }));
    r.ux.push_back(est([=](auto v) { return safeDiv(at(v, b, cV), at(v, b, cN)); }));
    r.uy.push_back(est([=](auto v) { return safeDiv(at(v, b, cV + 1), at(v, b, cN)); }));
    r.uz.push_back(est([=](auto v) { return safeDiv(at(v, b, cV + 2), at(v, b, cN)); }));
    r.temperature.push_back(est([=](auto v) {
      const double n = at(v, b, cN);
      if (!(n > 0))
        return kNaN;
      double t = 0;
      for (std::size_t a = 0; a < 3; ++a)
        t += at(v, b, cVV + a) - at(v, b, cV + a) * at(v, b, cV + a) / n;
      return kMass * t / (3.0 * n);
    }));
    r.keRot.push_back(est([=](auto v) { return safeDiv(at(v, b, cRot), at(v, b, cN)); }));
    for (std::size_t c = 0; c < 6; ++c)
      r.kinetic[c].push_back(est([=](auto v) { return kineticOf(v, b, c); }));
    for (std::size_t c = 0; c < 9; ++c)
      r.contact[c].push_back(est([=](auto v) { return contactOf(v, b, c); }));
    r.szzWeight.push_back(
        est([=](auto v) { return at(v, b, cWeightZ) / (sc(v, sFrames) * area); }));
    r.szzOverWeight.push_back(est([=](auto v) {
      return safeDiv(totalOf(v, b, 2, 2), at(v, b, cWeightZ) / (sc(v, sFrames) * area));
    }));
    r.muEff.push_back(
        est([=](auto v) { return safeDiv(-totalOf(v, b, 2, 0), totalOf(v, b, 2, 2)); }));
    std::array<double, 9> total{};
    for (int a = 0; a < 3; ++a)
      for (int e = 0; e < 3; ++e)
        total[static_cast<std::size_t>(3 * a + e)] = totalOf(ps.all, b, a, e);
    r.principal.push_back(principalStress(total));
    for (std::size_t c = 0; c < 6; ++c)
      r.fabric[c].push_back(
          est([=](auto v) { return safeDiv(at(v, b, cFabric + c), at(v, b, cContacts)); }));
    r.contactDensity.push_back(
        est([=](auto v) { return at(v, b, cContacts) / (sc(v, sFrames) * binVolume); }));
    r.meanFn.push_back(est([=](auto v) { return safeDiv(at(v, b, cFn), at(v, b, cContacts)); }));
  }

  auto est = [&](auto f) { return ps.estimate([=](std::span<const double> v) { return f(v); }); };
  r.phiBulk = est([=](auto v) { return safeDiv(sc(v, sBulkSphereVolume), sc(v, sBulkVolume)); });
  r.keTransBulk = est([=](auto v) { return safeDiv(sc(v, sBulkKeTrans), sc(v, sBulkN)); });
  r.keRotBulk = est([=](auto v) { return safeDiv(sc(v, sBulkKeRot), sc(v, sBulkN)); });
  r.keTransAll = est([=](auto v) { return safeDiv(sc(v, sAllKeTrans), sc(v, sAllN)); });
  r.keRotAll = est([=](auto v) { return safeDiv(sc(v, sAllKeRot), sc(v, sAllN)); });
  const double frames = sc(ps.all, sFrames);
  if (frames > 0) {
    r.bedTop = sc(ps.all, sBedTop) / frames;
    r.surface = sc(ps.all, sSurface) / frames;
    r.bulkLo = sc(ps.all, sBulkLo) / frames;
    r.bulkHi = sc(ps.all, sBulkHi) / frames;
  }

  // Bins wholly inside the mean bulk region.
  std::vector<std::size_t> inBulk;
  for (std::size_t b = 0; b < nb; ++b)
    if (bins.lower(b) >= r.bulkLo - r.bedTop && bins.upper(b) <= r.bulkHi - r.bedTop)
      inBulk.push_back(b);
  auto bulkMean = [inBulk](auto f) {
    return [inBulk, f](std::span<const double> v) {
      if (inBulk.empty())
        return kNaN;
      double s = 0;
      for (std::size_t b : inBulk)
        s += f(v, b);
      return s / static_cast<double>(inBulk.size());
    };
  };
  for (int a = 0; a < 3; ++a)
    for (int e = 0; e < 3; ++e)
      r.stressBulk[static_cast<std::size_t>(3 * a + e)] = ps.estimate(
          bulkMean([=](std::span<const double> v, std::size_t b) { return totalOf(v, b, a, e); }));
  r.muEffBulk = ps.estimate([=](std::span<const double> v) {
    const double szx =
        bulkMean([=](std::span<const double> u, std::size_t b) { return totalOf(u, b, 2, 0); })(v);
    const double szz =
        bulkMean([=](std::span<const double> u, std::size_t b) { return totalOf(u, b, 2, 2); })(v);
    return safeDiv(-szx, szz);
  });
  r.szzOverWeightBulk = ps.estimate([=](std::span<const double> v) {
    const double szz =
        bulkMean([=](std::span<const double> u, std::size_t b) { return totalOf(u, b, 2, 2); })(v);
    const double wgt = bulkMean([=](std::span<const double> u, std::size_t b) {
      return at(u, b, cWeightZ) / (sc(u, sFrames) * area);
    })(v);
    return safeDiv(szz, wgt);
  });
  r.temperatureBulk = ps.estimate([=](std::span<const double> v) {
    double t = 0, n = 0;
    for (std::size_t b : inBulk) {
      const double nb2 = at(v, b, cN);
      if (!(nb2 > 0))
        continue;
      for (std::size_t a = 0; a < 3; ++a)
        t += at(v, b, cVV + a) - at(v, b, cV + a) * at(v, b, cV + a) / nb2;
      n += nb2;
    }
    return n > 0 ? kMass * t / (3.0 * n) : kNaN;
  });
  std::array<double, 9> bulkStress{};
  for (std::size_t c = 0; c < 9; ++c)
    bulkStress[c] = r.stressBulk[c].value;
  r.principalBulk = principalStress(bulkStress);
  for (std::size_t c = 0; c < 6; ++c)
    r.fabricBulk[c] = ps.estimate([=](std::span<const double> v) {
      double s = 0, n = 0;
      for (std::size_t b : inBulk) {
        s += at(v, b, cFabric + c);
        n += at(v, b, cContacts);
      }
      return safeDiv(s, n);
    });

  // Bagnold fit of u_x over the bins from bagnoldFitFrom up to the mean free surface that hold
  // at least one sphere per configuration on average; the same fit on every block gives errors.
  auto fitOf = [=](std::span<const double> v) {
    std::vector<double> hs, us;
    const double top = r.surface - r.bedTop;
    for (std::size_t b = 0; b < nb; ++b) {
      const double n = at(v, b, cN);
      if (bins.centre(b) < fitFrom || bins.centre(b) > top || n < sc(v, sFrames))
        continue;
      hs.push_back(bins.centre(b));
      us.push_back(at(v, b, cV) / n);
    }
    return fitBagnold(hs, us);
  };
  r.bagnold = fitOf(ps.all);
  r.bagnoldA = ps.estimate([=](std::span<const double> v) { return fitOf(v).a; });
  r.bagnoldH = ps.estimate([=](std::span<const double> v) { return fitOf(v).h; });
  return r;
}

} // namespace chute
