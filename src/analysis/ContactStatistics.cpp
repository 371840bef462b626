// Per-configuration contact counts and force histograms, pooled into block estimates.
#include "analysis/ContactStatistics.hpp"

#include <cmath>
#include <limits>
#include <map>

namespace chute {

namespace {
// Channel layout of one configuration's sums: scalars first, then the three histograms.
enum Channel : std::size_t {
  kBulkSpheres,
  kBulkEnds,
  kBulkEndsNoBed,
  kBulkNonRattlers,
  kBulkNonRattlerEnds,
  kAllSpheres,
  kAllEnds,
  kAllEndsNoBed,
  kAllNonRattlers,
  kAllNonRattlerEnds,
  kBulkContacts, // bulk contacts with F_n != 0, the population of n_c and P(zeta)
  kBulkPlastic,
  kBulkPlasticFlag,
  kBulkZetaAbove,
  kAllContacts, // every contact with F_n != 0
  kAllPlastic,
  kAllTensile,
  kElasticZetaSum,
  kElasticCount,
  kTouching, // every touching pair
  kPfCounted,
  kPfLeftOut,
  kFrames, // 1 per configuration
  kScalarChannels
};

double contactHeight(const Snapshot& s, const SnapshotContact& c) {
  return s.z[c.a] - 0.5 * c.bz; // the contact point of equal spheres: the branch midpoint
}

double ratio(std::span<const double> v, std::size_t num, std::size_t den) {
  return v[den] > 0 ? v[num] / v[den] : std::numeric_limits<double>::quiet_NaN();
}
} // namespace

CoordinationCounts countCoordination(const Snapshot& s, const Slab& region,
                                     int rattlerMaxContacts) {
  const std::size_t n = s.size();
  std::vector<int> deg(n, 0), degNoBed(n, 0);
  for (const auto& c : s.contacts) {
    ++deg[c.a];
    ++deg[c.b];
    if (s.isMobile(c.a) && s.isMobile(c.b)) {
      ++degNoBed[c.a];
      ++degNoBed[c.b];
    }
  }
  // Removing a rattler can leave a neighbour with too few contacts: repeat until none is left.
  std::vector<char> alive(n, 1);
  std::vector<int> live = deg;
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t k = 0; k < n; ++k)
      if (alive[k] && s.isMobile(k) && live[k] <= rattlerMaxContacts) {
        alive[k] = 0;
        changed = true;
      }
    if (!changed)
      break;
    std::fill(live.begin(), live.end(), 0);
    for (const auto& c : s.contacts)
      if (alive[c.a] && alive[c.b]) {
        ++live[c.a];
        ++live[c.b];
      }
  }
  CoordinationCounts out;
  for (std::size_t k = 0; k < n; ++k) {
    if (!s.isMobile(k) || !region.contains(s.z[k]))
      continue;
    out.spheres += 1;
    out.ends += deg[k];
    out.endsNoBed += degNoBed[k];
    if (alive[k]) {
      out.nonRattlers += 1;
      out.nonRattlerEnds += live[k];
    }
  }
  return out;
}

std::vector<double> normalisedNormalForces(const Snapshot& s, double bedTop,
                                           const AnalysisParams& p) {
  const std::size_t nc = s.contacts.size();
  std::vector<long> slab(nc);
  std::map<long, std::pair<double, std::size_t>> sums; // slab -> (sum |F_n|, contacts)
  for (std::size_t k = 0; k < nc; ++k) {
    const auto& c = s.contacts[k];
    slab[k] = static_cast<long>(std::floor((contactHeight(s, c) - bedTop) / p.forceSlab));
    auto& e = sums[slab[k]];
    e.first += std::fabs(c.normalForce());
    e.second += 1;
  }
  std::vector<double> f(nc, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t k = 0; k < nc; ++k) {
    const auto& e = sums[slab[k]];
    if (e.second >= p.minContactsPerSlab && e.first > 0)
      f[k] = std::fabs(s.contacts[k].normalForce()) / (e.first / static_cast<double>(e.second));
  }
  return f;
}

ContactStatistics::ContactStatistics(const AnalysisParams& p)
    : p_(p), fLinear_(LinearBins::covering(0.0, p.fLinearMax, p.fLinearBin)),
      zeta_(LinearBins::covering(0.0, 1.0, p.zetaBin)),
      fLog_(LogBins::perDecade(p.fLogMin, p.fLogMax, p.fLogBinsPerDecade)),
      series_(kScalarChannels + fLinear_.count + fLog_.count + zeta_.count) {}

void ContactStatistics::add(const Snapshot& s, const PileGeometry& g) {
  std::vector<double> v(series_.channels(), 0.0);
  const std::size_t linOff = kScalarChannels, logOff = linOff + fLinear_.count,
                    zetaOff = logOff + fLog_.count;

  const CoordinationCounts bulk = countCoordination(s, g.bulk, p_.rattlerMaxContacts);
  const double inf = std::numeric_limits<double>::infinity();
  const CoordinationCounts all = countCoordination(s, Slab{-inf, inf}, p_.rattlerMaxContacts);
  v[kBulkSpheres] = bulk.spheres;
  v[kBulkEnds] = bulk.ends;
  v[kBulkEndsNoBed] = bulk.endsNoBed;
  v[kBulkNonRattlers] = bulk.nonRattlers;
  v[kBulkNonRattlerEnds] = bulk.nonRattlerEnds;
  v[kAllSpheres] = all.spheres;
  v[kAllEnds] = all.ends;
  v[kAllEndsNoBed] = all.endsNoBed;
  v[kAllNonRattlers] = all.nonRattlers;
  v[kAllNonRattlerEnds] = all.nonRattlerEnds;
  v[kFrames] = 1;

  for (const auto& c : s.contacts) {
    v[kTouching] += 1;
    const double fn = c.normalForce();
    if (fn < 0)
      v[kAllTensile] += 1;
    if (fn == 0)
      continue; // zeta is undefined; happens only for an exactly balanced damping term
    const double zeta = c.tangentialForce() / (s.mu * std::fabs(fn));
    const bool atLimit = zeta >= 1.0 - p_.plasticTolerance;
    v[kAllContacts] += 1;
    v[kAllPlastic] += atLimit;
    if (!g.bulk.contains(contactHeight(s, c)))
      continue;
    v[kBulkContacts] += 1;
    v[kBulkPlastic] += atLimit;
    v[kBulkPlasticFlag] += c.plastic;
    if (!atLimit) {
      v[kElasticZetaSum] += zeta;
      v[kElasticCount] += 1;
    }
    if (zeta > 1.0 + p_.plasticTolerance) {
      v[kBulkZetaAbove] += 1;
    } else {
      // The last bin is closed at zeta = 1, so contacts on the limit land in it.
      const long b = std::min(static_cast<long>(zeta_.count) - 1,
                              static_cast<long>(std::floor(zeta / zeta_.width)));
      v[zetaOff + static_cast<std::size_t>(b)] += 1;
    }
  }

  const std::vector<double> f = normalisedNormalForces(s, g.bedTop, p_);
  for (double fk : f) {
    if (std::isnan(fk)) {
      v[kPfLeftOut] += 1;
      continue;
    }
    v[kPfCounted] += 1;
    if (const long b = fLinear_.index(fk); b >= 0)
      v[linOff + static_cast<std::size_t>(b)] += 1;
    if (const long b = fLog_.index(fk); b >= 0)
      v[logOff + static_cast<std::size_t>(b)] += 1;
  }
  series_.add(v);
}

ContactStatisticsResult ContactStatistics::result() const {
  const BlockingSums ps = series_.errorSums(p_.blocks);
  ContactStatisticsResult r;
  auto est = [&](std::size_t num, std::size_t den) {
    return ps.estimate([=](std::span<const double> v) { return ratio(v, num, den); });
  };
  r.zc = est(kBulkEnds, kBulkSpheres);
  r.zcNoBed = est(kBulkEndsNoBed, kBulkSpheres);
  r.zcNoRattlers = est(kBulkNonRattlerEnds, kBulkNonRattlers);
  r.zcAll = est(kAllEnds, kAllSpheres);
  r.zcAllNoBed = est(kAllEndsNoBed, kAllSpheres);
  r.zcAllNoRattlers = est(kAllNonRattlerEnds, kAllNonRattlers);
  r.rattlerFraction = ps.estimate(
      [](std::span<const double> v) { return 1.0 - ratio(v, kAllNonRattlers, kAllSpheres); });
  r.nc = est(kBulkPlastic, kBulkContacts);
  r.ncFlag = est(kBulkPlasticFlag, kBulkContacts);
  r.ncAll = est(kAllPlastic, kAllContacts);
  r.sc = ps.estimate([](std::span<const double> v) {
    return (3.0 - ratio(v, kBulkPlastic, kBulkContacts)) * ratio(v, kBulkEnds, kBulkSpheres) / 2.0;
  });
  r.scNoRattlers = ps.estimate([](std::span<const double> v) {
    return (3.0 - ratio(v, kBulkPlastic, kBulkContacts)) *
           ratio(v, kBulkNonRattlerEnds, kBulkNonRattlers) / 2.0;
  });
  r.meanZetaElastic = est(kElasticZetaSum, kElasticCount);
  r.tensileFraction = est(kAllTensile, kTouching);
  r.contactsPerFrame = est(kTouching, kFrames);
  const double touching = ps.all[kTouching];
  r.pfLeftOut = touching > 0 ? ps.all[kPfLeftOut] / touching : 0.0;
  r.zetaAboveOne = ps.all[kBulkContacts] > 0 ? ps.all[kBulkZetaAbove] / ps.all[kBulkContacts] : 0.0;

  r.fLinear = fLinear_;
  r.fLog = fLog_;
  r.zeta = zeta_;
  const std::size_t linOff = kScalarChannels, logOff = linOff + fLinear_.count,
                    zetaOff = logOff + fLog_.count;
  double inLinear = 0;
  for (std::size_t b = 0; b < fLinear_.count; ++b) {
    const std::size_t ch = linOff + b;
    const double w = fLinear_.width;
    inLinear += ps.all[ch];
    r.pfLinear.push_back(
        ps.estimate([=](std::span<const double> v) { return ratio(v, ch, kPfCounted) / w; }));
  }
  r.pfOutsideLinear = ps.all[kPfCounted] > 0 ? 1.0 - inLinear / ps.all[kPfCounted] : 0.0;
  for (std::size_t b = 0; b < fLog_.count; ++b) {
    const std::size_t ch = logOff + b;
    const double w = fLog_.upper(b) - fLog_.lower(b);
    r.pfLog.push_back(
        ps.estimate([=](std::span<const double> v) { return ratio(v, ch, kPfCounted) / w; }));
  }
  for (std::size_t b = 0; b < zeta_.count; ++b) {
    const std::size_t ch = zetaOff + b;
    const double w = zeta_.width;
    r.pzeta.push_back(
        ps.estimate([=](std::span<const double> v) { return ratio(v, ch, kBulkContacts) / w; }));
  }
  return r;
}

} // namespace chute
