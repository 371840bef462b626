// The touching test read from the per-sphere records (kernels/PairData.hpp) against the same test
// read from the columns: the same flag for every pair, across the periodic seams, at exactly one
// diameter and one rounding step either side of it, for ranges that leave every tail.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "HistoryChecks.hpp"
#include "TestSystems.hpp"
#include "kernels/PairData.hpp"

using namespace chute;

namespace {

struct Spheres {
  AlignedVector<double> x, y, z, vx, vy, vz, wx, wy, wz, im;
  std::vector<std::uint32_t> i, j;
  void add(double px, double py, double pz, double inverseMass) {
    x.push_back(px), y.push_back(py), z.push_back(pz), im.push_back(inverseMass);
    // Every component its own value, so that a transposition would show.
    const double k = static_cast<double>(x.size());
    vx.push_back(0.25 * k), vy.push_back(0.7 - 0.13 * k), vz.push_back(0.031 * k * k);
    wx.push_back(-0.4 * k), wy.push_back(1.3 + 0.07 * k), wz.push_back(0.9 - 0.011 * k * k);
  }
  PairData data(const PeriodicBox& box) const {
    PairData d{};
    d.pi = i.data(), d.pj = j.data();
    d.x = x.data(), d.y = y.data(), d.z = z.data();
    d.vx = vx.data(), d.vy = vy.data(), d.vz = vz.data();
    d.wx = wx.data(), d.wy = wy.data(), d.wz = wz.data(), d.im = im.data();
    d.box = box;
    d.law.bedInvMass = 1.0;
    return d;
  }
};

// Flags of pairs [k0, k1) from the columns and from the records; entries outside stay 7.
void expectSameFlags(const Spheres& s, const PeriodicBox& box, std::ptrdiff_t k0,
                     std::ptrdiff_t k1) {
  PairData d = s.data(box);
  std::vector<std::uint32_t> columns(s.i.size() + 1, 7), records(s.i.size() + 1, 7);
  markTouching(d, columns.data(), k0, k1);
  AlignedVector<double> rec(12 * s.x.size());
  packRecords(d, 0, static_cast<std::ptrdiff_t>(s.x.size()), rec.data());
  d.rec = rec.data();
  markTouching(d, records.data(), k0, k1);
  std::size_t touching = 0;
  for (std::size_t k = 0; k < columns.size(); ++k) {
    ASSERT_EQ(records[k], columns[k]) << "pair " << k << " of [" << k0 << ", " << k1 << ")";
    touching += static_cast<std::ptrdiff_t>(k) >= k0 && static_cast<std::ptrdiff_t>(k) < k1 &&
                columns[k] == 1;
  }
  if (k1 - k0 > 100)
    EXPECT_GT(touching, 0u) << "a test without touching pairs tests nothing";
}

// 60 random spheres in a box of 4 x 2.5 (some a little outside it: positions are folded only at
// rebuilds), then pairs at one diameter. Half of x's length exceeds y's less one diameter, so a
// y image taken with x's length would show in a touching pair.
const PeriodicBox kSeamBox{4.0, 2.5};
Spheres seamSpheres() {
  Spheres s;
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> ux(-0.2, 4.2), uy(-0.2, 2.7), uz(0.0, 3.0);
  for (int p = 0; p < 60; ++p)
    s.add(ux(gen), uy(gen), uz(gen), p % 7 == 0 ? 0.0 : 1.0);
  // Pairs at exactly one diameter and one rounding step of the second member's coordinate either
  // side (the differences are then exact), along x, y and z, straight and across the seams.
  const auto step = [](double v, int by) {
    return by == 0 ? v : std::nextafter(v, by < 0 ? -HUGE_VAL : HUGE_VAL);
  };
  for (const int by : {-1, 0, 1}) {
    s.add(0.25, 1.0, 1.0, 1.0), s.add(step(1.25, by), 1.0, 1.0, 1.0);
    s.add(0.25, 1.0, 1.0, 1.0), s.add(step(3.25, by), 1.0, 1.0, 1.0); // across x's seam
    s.add(1.0, 0.25, 1.0, 1.0), s.add(1.0, step(1.75, by), 1.0, 1.0); // across y's seam
    s.add(1.0, 1.0, 0.5, 1.0), s.add(1.0, 1.0, step(1.5, by), 1.0);
  }
  // The list: first the twelve boundary pairs (so that they fill whole vectors of 4 from the
  // list's start, and the four that touch lead the compact list), then every pair of the random
  // spheres. The boundary spheres of different pairs may coincide, which no list would hold.
  for (auto a = std::uint32_t{60}; a < s.x.size(); a += 2)
    s.i.push_back(a), s.j.push_back(a + 1);
  for (std::uint32_t a = 0; a < 60; ++a)
    for (std::uint32_t b = a + 1; b < 60; ++b)
      s.i.push_back(a), s.j.push_back(b);
  return s;
}

} // namespace

TEST(SphereRecords, TheTouchingTestGivesTheColumnsFlagsAcrossSeamsAndAtOneDiameter) {
  const PeriodicBox box = kSeamBox;
  const Spheres s = seamSpheres();
  const auto np = static_cast<std::ptrdiff_t>(s.i.size());
  // The boundary pairs touch only strictly inside one diameter, as the columns' test says.
  {
    std::vector<std::uint32_t> flag(s.i.size());
    markTouching(s.data(box), flag.data(), 0, np);
    int boundaryTouching = 0;
    for (std::size_t k = 0; k < 12; ++k)
      boundaryTouching += static_cast<int>(flag[k]);
    ASSERT_EQ(boundaryTouching, 4) << "only the four pairs one rounding step inside touch";
  }
#if !defined(__AVX2__)
  GTEST_SKIP() << "built without AVX2: the records are read by the scalar loop, as the columns";
#endif
  for (std::ptrdiff_t k0 : {0, 1, 2, 3, 5})
    for (std::ptrdiff_t len : {0, 1, 3, 4, 5, 8, 11, 301})
      expectSameFlags(s, box, k0, k0 + len);
  expectSameFlags(s, box, 0, np);
  expectSameFlags(s, box, 7, np);
}

TEST(SphereRecords, TheTouchingTestGivesTheColumnsFlagsOnTheDensePile) {
#if !defined(__AVX2__)
  GTEST_SKIP() << "built without AVX2: the records are read by the scalar loop, as the columns";
#endif
  const Simulation& pile = test::densePile();
  const ParticleStore& p = pile.particles();
  Spheres s;
  for (std::size_t q = 0; q < p.size(); ++q) {
    s.add(p.x[q], p.y[q], p.z[q], p.invMass[q]);
    s.vx[q] = p.vx[q], s.vy[q] = p.vy[q], s.vz[q] = p.vz[q];
    s.wx[q] = p.wx[q], s.wy[q] = p.wy[q], s.wz[q] = p.wz[q];
  }
  s.i.assign(pile.pairs().i.begin(), pile.pairs().i.end());
  s.j.assign(pile.pairs().j.begin(), pile.pairs().j.end());
  expectSameFlags(s, pile.params().box, 0, static_cast<std::ptrdiff_t>(s.i.size()));
  expectSameFlags(s, pile.params().box, 3, static_cast<std::ptrdiff_t>(s.i.size()) - 2);
}

// The staged law from the records against the law through the indices, on the pairs above (the
// dense pile's box is square, where a y image taken with x's length would go unseen).
TEST(SphereRecords, TheStagedLawFromRecordsGivesTheIndexedLawAcrossSeams) {
#if !defined(__AVX2__)
  GTEST_SKIP() << "built without AVX2: the staging from the records is the scalar loop";
#endif
  const Spheres s = seamSpheres();
  const auto np = static_cast<std::ptrdiff_t>(s.i.size());
  PairData d = s.data(kSeamBox);
  d.law = ContactLaw::from(ContactParams{}, 1e-4);
  std::vector<std::uint32_t> flag(s.i.size()), active(s.i.size()), position(s.i.size());
  markTouching(d, flag.data(), 0, np);
  d.active = active.data();
  // History as a step leaves it, different for every pair.
  ContactHistory history;
  for (auto* c : {&history.sx, &history.sy, &history.sz, &history.touching, &history.plastic})
    c->assign(s.i.size(), 0.0);
  for (std::size_t k = 0; k < s.i.size(); ++k)
    if (flag[k])
      history.sx[k] = 1e-3 * static_cast<double>(k % 13), history.sz[k] = -2e-4,
      history.touching[k] = 1.0;
  d.sx = history.sx.data(), d.sy = history.sy.data(), d.sz = history.sz.data();
  d.touch = history.touching.data(), d.plast = history.plastic.data();
  const auto count = static_cast<std::ptrdiff_t>(
      compactTouching(d, flag.data(), 0, np, active.data(), position.data(), 0));
  ASSERT_GT(count, 130) << "more than one chunk of touching pairs";
  for (std::ptrdiff_t m = 0; m < 4; ++m)
    ASSERT_LT(active[static_cast<std::size_t>(m)], 12u) << "the boundary pairs lead, in a vector";
  struct Outcome {
    ContactHistory history;
    std::vector<double> f[6];
  } indexed{history, {}}, staged{history, {}};
  AlignedVector<double> rec(12 * s.x.size());
  packRecords(d, 0, static_cast<std::ptrdiff_t>(s.x.size()), rec.data());
  for (Outcome* o : {&indexed, &staged}) {
    PairData e = d;
    e.sx = o->history.sx.data(), e.sy = o->history.sy.data(), e.sz = o->history.sz.data();
    e.touch = o->history.touching.data(), e.plast = o->history.plastic.data();
    for (auto& c : o->f)
      c.assign(static_cast<std::size_t>(count), 0.0);
    e.ofx = o->f[0].data(), e.ofy = o->f[1].data(), e.ofz = o->f[2].data();
    e.otx = o->f[3].data(), e.oty = o->f[4].data(), e.otz = o->f[5].data();
    if (o == &indexed) {
      for (std::ptrdiff_t m = 0; m < count; ++m)
        e.evaluate<double, true>(m);
    } else {
      e.rec = rec.data();
      e.evaluateStaged<double, true>(0, count);
    }
  }
  test::expectSameHistory(staged.history, indexed.history);
  std::size_t mismatch = 0;
  for (int c = 0; c < 6; ++c)
    for (std::ptrdiff_t m = 0; m < count; ++m) {
      const auto q = static_cast<std::size_t>(m);
      mismatch += std::bit_cast<std::uint64_t>(staged.f[c][q]) !=
                  std::bit_cast<std::uint64_t>(indexed.f[c][q]);
    }
  EXPECT_EQ(mismatch, 0u) << "of " << 6 * count << " force and torque components";
}
