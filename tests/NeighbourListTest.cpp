// The Verlet list, Morton reorder and history carry against the brute-force oracle.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <tuple>

#include <omp.h>

#include "BruteForceReference.hpp"
#include "OmpThreads.hpp"
#include "TestSystems.hpp"
#include "integrate/VelocityVerlet.hpp"

using namespace chute;

namespace {
std::map<std::pair<int, int>, bool> engineContacts(const Simulation& sim) {
  std::map<std::pair<int, int>, bool> c;
  const auto& p = sim.particles();
  const auto& l = sim.pairs();
  for (std::size_t k = 0; k < l.size(); ++k)
    if (sim.history().touching[k] > 0) {
      const int a = p.id[l.i[k]], b = p.id[l.j[k]];
      c[{std::min(a, b), std::max(a, b)}] = true;
    }
  return c;
}
} // namespace

namespace {
using IdPairs = std::set<std::pair<int, int>>;

// Every pair closer than cutoff (nearest image), by testing each particle against every other,
// bed-bed pairs left out: the set the list must hold.
IdPairs pairsWithin(const ParticleStore& p, const PeriodicBox& box, double cutoff) {
  IdPairs all;
  for (std::size_t a = 0; a < p.size(); ++a)
    for (std::size_t b = a + 1; b < p.size(); ++b) {
      if (!p.isMobile(a) && !p.isMobile(b))
        continue;
      const double dx = box.wrapDx(p.x[a] - p.x[b]), dy = box.wrapDy(p.y[a] - p.y[b]);
      const double dz = p.z[a] - p.z[b];
      if (dx * dx + dy * dy + dz * dz < cutoff * cutoff)
        all.insert({std::min(p.id[a], p.id[b]), std::max(p.id[a], p.id[b])});
    }
  return all;
}

IdPairs listed(const ParticleStore& p, const VerletList& l) {
  IdPairs got;
  for (std::size_t k = 0; k < l.size(); ++k) {
    EXPECT_LT(l.i[k], l.j[k]);
    if (k > 0)
      EXPECT_TRUE(l.i[k - 1] < l.i[k] || (l.i[k - 1] == l.i[k] && l.j[k - 1] < l.j[k]))
          << "pairs must be in canonical (i, j) order, at pair " << k;
    got.insert({std::min(p.id[l.i[k]], p.id[l.j[k]]), std::max(p.id[l.i[k]], p.id[l.j[k]])});
  }
  EXPECT_EQ(got.size(), l.size()) << "a pair is listed twice";
  // The pairs of first member a are [firstBegin[a], firstBegin[a + 1]).
  EXPECT_EQ(l.firstBegin.size(), p.size() + 1);
  EXPECT_EQ(l.firstBegin.back(), l.size());
  for (std::size_t k = 0; k < l.size(); ++k)
    EXPECT_TRUE(l.firstBegin[l.i[k]] <= k && k < l.firstBegin[l.i[k] + 1])
        << "pair " << k << " is outside its first member's range";
  return got;
}

// Two lists equal array for array: pairs, blocks and the cross shares.
void expectSameList(const VerletList& got, const VerletList& want) {
  EXPECT_EQ(got.i, want.i);
  EXPECT_EQ(got.j, want.j);
  EXPECT_EQ(got.firstBegin, want.firstBegin);
  EXPECT_EQ(got.blockSlots, want.blockSlots);
  EXPECT_EQ(got.blockPairBegin, want.blockPairBegin);
  EXPECT_EQ(got.crossBegin, want.crossBegin);
  EXPECT_EQ(got.crossPairs, want.crossPairs);
}

} // namespace

// The list against a test of every pair, for both cell orders: in a settled pile (sorted, and
// binned without sorting after a shuffle), and in a box only 3 cells wide, where the periodic
// neighbours of a cell on one side are the cells on the other (and the search's runs of cells
// wrap in x and y).
TEST(NeighbourList, HoldsExactlyThePairsWithinTheCutoff) {
  for (const CellOrder cellOrder : {CellOrder::Rows, CellOrder::Morton}) {
    SCOPED_TRACE(cellOrder == CellOrder::Rows ? "row order" : "Morton order");
    const double cutoff = 1.1;
    ParticleStore pile = test::densePile().particles();
    const PeriodicBox box = test::densePile().params().box;
    CellList cells(cellOrder);
    VerletList list;
    cells.sortAndBin(pile, box, cutoff);
    list.build(pile, box, cells, cutoff);
    const IdPairs expected = pairsWithin(pile, box, cutoff);
    ASSERT_GT(expected.size(), 900u); // the settled pile of 300 has ~1000
    EXPECT_EQ(listed(pile, list), expected);

    std::vector<std::uint32_t> order(pile.size());
    std::iota(order.begin(), order.end(), 0u);
    std::mt19937 rng(3);
    std::shuffle(order.begin(), order.end(), rng);
    pile.permute(order);
    cells.bin(pile, box, cutoff);
    list.build(pile, box, cells, cutoff);
    EXPECT_EQ(listed(pile, list), expected);

    // A 3.4 x 3.35 d box with a dense random gas (overlaps do not matter to the list), some of it
    // frozen, positions also outside [0, L) so that folding is exercised.
    ParticleStore gas;
    const PeriodicBox narrow{3.4, 3.35};
    std::uniform_real_distribution<double> u(-0.5, 1.5);
    for (int k = 0; k < 400; ++k)
      gas.add(k, k % 7 == 0 ? ParticleType::Bed : ParticleType::Mobile, narrow.lx * u(rng),
              narrow.ly * u(rng), 6.0 * u(rng));
    cells.sortAndBin(gas, narrow, cutoff);
    ASSERT_EQ(cells.nx(), 3);
    ASSERT_EQ(cells.ny(), 3);
    list.build(gas, narrow, cells, cutoff);
    const IdPairs gasPairs = pairsWithin(gas, narrow, cutoff);
    ASSERT_GT(gasPairs.size(), 1000u);
    EXPECT_EQ(listed(gas, list), gasPairs);
  }
}

// The same check where the earlier test leaves gaps: one cell list used in turn for piles of
// different heights (its cached rank table must follow the grid, taller and shorter), binning
// without a sort after a shuffle in a box 3 cells wide, and every thread count, which must give
// the same list array for array, not only the same pair set.
TEST(NeighbourList, OneCellListServesTallerAndShorterPilesAtEveryThreadCount) {
  test::OmpThreads threads(omp_get_max_threads());
  for (const CellOrder cellOrder : {CellOrder::Rows, CellOrder::Morton}) {
    SCOPED_TRACE(cellOrder == CellOrder::Rows ? "row order" : "Morton order");
    const double cutoff = 1.1;
    const PeriodicBox narrow{3.4, 3.35};
    CellList cells(cellOrder);
    VerletList list;
    std::mt19937 rng(5);
    for (const double height : {6.0, 14.0, 3.0}) {
      SCOPED_TRACE(height);
      ParticleStore gas;
      std::uniform_real_distribution<double> u(-0.5, 1.5), w(0.0, 1.0);
      const int n = static_cast<int>(70 * height);
      for (int k = 0; k < n; ++k)
        gas.add(k, k % 5 == 0 ? ParticleType::Bed : ParticleType::Mobile, narrow.lx * u(rng),
                narrow.ly * u(rng), height * w(rng));
      const ParticleStore unsorted = gas;
      threads.set(1);
      cells.sortAndBin(gas, narrow, cutoff);
      ASSERT_EQ(cells.nx(), 3);
      ASSERT_EQ(cells.ny(), 3);
      const IdPairs expected = pairsWithin(gas, narrow, cutoff); // positions now folded
      ASSERT_GT(expected.size(), 100u * height);
      list.build(gas, narrow, cells, cutoff);
      EXPECT_EQ(listed(gas, list), expected);
      const VerletList one = list;
      const auto sortedIds = gas.id;

      for (const int t : {2, 3, 4}) {
        SCOPED_TRACE(t);
        threads.set(t);
        gas = unsorted;
        cells.sortAndBin(gas, narrow, cutoff);
        list.build(gas, narrow, cells, cutoff);
        EXPECT_EQ(gas.id, sortedIds) << "the sort must not depend on the thread count";
        expectSameList(list, one);
      }

      std::vector<std::uint32_t> order(gas.size());
      std::iota(order.begin(), order.end(), 0u);
      std::shuffle(order.begin(), order.end(), rng);
      gas.permute(order);
      VerletList binnedOne;
      for (const int t : {1, 2, 3}) {
        SCOPED_TRACE(t);
        threads.set(t);
        cells.bin(gas, narrow, cutoff);
        list.build(gas, narrow, cells, cutoff);
        if (t == 1) {
          EXPECT_EQ(listed(gas, list), expected) << "binned without a sort";
          binnedOne = list;
          continue;
        }
        expectSameList(list, binnedOne);
      }
    }
  }
}

TEST(NeighbourList, SameContactsAndTrajectoryAsBruteForceAcrossRebuilds) {
  const Simulation& pile = test::densePile();
  // Both start from the same state with fresh history.
  Simulation sim(pile.params(), pile.particles());
  test::BruteForceReference ref(pile.params(), pile.particles());
  const auto rebuilds0 = sim.rebuildCount();
  double worst = 0;
  for (int block = 0; block < 15; ++block) {
    for (int k = 0; k < 100; ++k) {
      sim.step();
      ref.step();
    }
    ASSERT_EQ(engineContacts(sim), ref.contacts()) << "after " << (block + 1) * 100 << " steps";
    const auto& a = sim.particles();
    const auto& b = ref.particles();
    for (std::size_t k = 0; k < a.size(); ++k) {
      const std::size_t r = test::slotOfId(b, a.id[k]);
      worst = std::max({worst, std::fabs(a.z[k] - b.z[r]),
                        std::fabs(sim.params().box.wrapDx(a.x[k] - b.x[r])),
                        std::fabs(sim.params().box.wrapDy(a.y[k] - b.y[r]))});
    }
  }
  EXPECT_GT(sim.rebuildCount() - rebuilds0, 3) << "the test must cross several rebuilds";
  EXPECT_GT(engineContacts(sim).size(), 300u);
  // Summation order differs (pairs vs particles), so agreement is to round-off only.
  EXPECT_LT(worst, 1e-10);
}

// The rebuild test (driftNeedsRebuild): a list built with skin s stays complete while one shift c
// keeps every sphere's displacement within s / 2 of c, whether or not c is 0.
TEST(NeighbourList, ARebuildWaitsWhileOneShiftKeepsEverySphereWithinHalfTheSkin) {
  const double limit2 = 0.25 * 0.1 * 0.1; // skin 0.1
  // All spheres moved 0.08 downhill: each further than s / 2, but none from the others.
  EXPECT_FALSE(driftNeedsRebuild({0.08 * 0.08, {0.08, 0, 0}, {0.08, 0, 0}}, limit2));
  // One at rest (the bed), one 0.08 on: both within 0.04 of c = (0.04, 0, 0).
  EXPECT_FALSE(driftNeedsRebuild({0.08 * 0.08, {0, 0, 0}, {0.08, 0, 0}}, limit2));
  // 0.11 apart: no c keeps both within 0.05.
  EXPECT_TRUE(driftNeedsRebuild({0.11 * 0.11, {0, 0, 0}, {0.11, 0, 0}}, limit2));
  // Three spheres 0.04 along x, y and z and one at rest: none has moved s / 2, though the box of
  // their displacements has a half-diagonal of 0.035 and a wider one would not fit.
  EXPECT_FALSE(driftNeedsRebuild({0.04 * 0.04, {0, 0, 0}, {0.04, 0.04, 0.04}}, limit2));
  EXPECT_FALSE(
      driftNeedsRebuild({0.045 * 0.045, {-0.045, -0.045, -0.045}, {0.045, 0.045, 0.045}}, limit2));
  // Spread both ways in all three: the box's half-diagonal, 0.052, is past s / 2 and so is a
  // sphere.
  EXPECT_TRUE(
      driftNeedsRebuild({3 * 0.03 * 0.03, {-0.03, -0.03, -0.03}, {0.03, 0.03, 0.03}}, limit2));
}

// A gas of colliding spheres carried across the periodic box at 30 d/tau: the plain test would
// rebuild whenever the carried spheres had moved half the skin (every 16 steps); the shifted one
// waits for their motion relative to each other, and the list still holds every touching pair at
// every step, against the brute-force trajectory.
TEST(NeighbourList, ACarriedGasRebuildsOnlyForItsRelativeMotionAndMissesNoContact) {
  SimulationParams p = test::isolatedParams();
  ParticleStore gas = test::gasCluster(343, 7.6, 3, 2.0);
  for (auto& v : gas.vx)
    v += 30.0;
  Simulation sim(p, gas);
  test::BruteForceReference ref(p, gas);
  const auto rebuilds0 = sim.rebuildCount();
  const int steps = 1500;
  double worst = 0;
  std::size_t contactsSeen = 0;
  for (int s = 1; s <= steps; ++s) {
    sim.step();
    ref.step();
    if (s % 5 == 0) { // a missed pair would also part the trajectories, checked below
      const IdPairs touching = pairsWithin(sim.particles(), p.box, kDiameter);
      const IdPairs inList = listed(sim.particles(), sim.pairs());
      for (const auto& pair : touching)
        ASSERT_TRUE(inList.count(pair)) << "pair " << pair.first << "-" << pair.second
                                        << " touches but is not listed at step " << s;
      contactsSeen += touching.size();
    }
    if (s % 100 == 0) {
      ASSERT_EQ(engineContacts(sim), ref.contacts()) << "after " << s << " steps";
      const auto& a = sim.particles();
      const auto& b = ref.particles();
      for (std::size_t k = 0; k < a.size(); ++k) {
        const std::size_t r = test::slotOfId(b, a.id[k]);
        // The list wraps positions into the box at a rebuild; the oracle never does.
        worst = std::max({worst, std::fabs(a.z[k] - b.z[r]),
                          std::fabs(std::remainder(a.x[k] - b.x[r], p.box.lx)),
                          std::fabs(std::remainder(a.y[k] - b.y[r], p.box.ly))});
      }
    }
  }
  const double carried = 30.0 * steps * p.dt; // 4.5 d, across the 12 d box's face
  const double plainRebuilds = carried / (0.5 * p.skin);
  const auto rebuilds = sim.rebuildCount() - rebuilds0;
  EXPECT_GT(rebuilds, 3) << "the test must cross several rebuilds";
  EXPECT_LT(static_cast<double>(rebuilds), 0.4 * plainRebuilds) << rebuilds << " rebuilds";
  EXPECT_GT(contactsSeen, 20u * (steps / 5)) << "the gas must collide"; // about 50 a time
  EXPECT_LT(worst, 1e-10);
}

TEST(NeighbourList, ForcesAndHistoryFollowParticlesThroughAShuffle) {
  Simulation sim = test::densePile();
  sim.refresh();
  auto record = [](const Simulation& s) {
    std::map<int, std::array<double, 6>> f;
    const auto& p = s.particles();
    for (std::size_t k = 0; k < p.size(); ++k)
      f[p.id[k]] = {p.fx[k], p.fy[k], p.fz[k], p.tx[k], p.ty[k], p.tz[k]};
    std::map<std::pair<int, int>, std::array<double, 4>> h;
    const auto& l = s.pairs();
    for (std::size_t k = 0; k < l.size(); ++k)
      if (s.history().touching[k] > 0) {
        const int a = p.id[l.i[k]], b = p.id[l.j[k]];
        const double sign = a < b ? 1 : -1;
        h[{std::min(a, b), std::max(a, b)}] = {sign * s.history().sx[k], sign * s.history().sy[k],
                                               sign * s.history().sz[k], s.history().plastic[k]};
      }
    return std::pair{f, h};
  };
  const auto [f0, h0] = record(sim);
  ASSERT_GT(h0.size(), 200u);
  std::size_t plastic = 0, nonzero = 0;
  for (const auto& [k, v] : h0) {
    plastic += v[3] > 0;
    nonzero += v[0] != 0 || v[1] != 0 || v[2] != 0;
  }
  EXPECT_GT(nonzero, h0.size() / 2) << "the state must carry real shear history";

  // Scramble the slots (a random permutation), as a reorder would, then rebuild.
  std::vector<std::uint32_t> order(sim.particles().size());
  std::iota(order.begin(), order.end(), 0u);
  Random rng(3);
  std::shuffle(order.begin(), order.end(), rng.engine());
  sim.permute(order);
  const auto [f1, h1] = record(sim);
  ASSERT_EQ(h0.size(), h1.size());
  for (const auto& [key, v] : h0) {
    ASSERT_TRUE(h1.count(key));
    for (int c = 0; c < 4; ++c)
      EXPECT_EQ(v[c], h1.at(key)[c]) << "history of pair " << key.first << "-" << key.second;
  }
  for (const auto& [id, v] : f0)
    for (int c = 0; c < 6; ++c)
      EXPECT_NEAR(v[c], f1.at(id)[c], 1e-9 * (1 + std::fabs(v[c]))) << "particle " << id;
  (void)plastic;
}

TEST(NeighbourList, MortonCodeInterleavesBits) {
  EXPECT_EQ(CellList::mortonCode(1, 0, 0), 1u);
  EXPECT_EQ(CellList::mortonCode(0, 1, 0), 2u);
  EXPECT_EQ(CellList::mortonCode(0, 0, 1), 4u);
  EXPECT_EQ(CellList::mortonCode(3, 0, 0), 9u);
  EXPECT_EQ(CellList::mortonCode(2, 2, 2), 56u);
}

// The reorder against a plain sort by (rank of the cell: its Morton code, or its row-major index
// for CellOrder::Rows; id), with the cells worked out
// here from the box: gases of shuffled ids, crowded (so that a cell's spheres must be put in id
// order), whose height grows and shrinks between sorts (so the cell grid changes).
static void expectSortedByCellRankThenId(CellOrder order) {
  const double cutoff = 1.1;
  std::mt19937 rng(11);
  CellList cells(order);
  for (const auto& [box, height] : std::vector<std::pair<PeriodicBox, double>>{{{6.9, 5.6}, 4.0},
                                                                               {{6.9, 5.6}, 19.0},
                                                                               {{6.9, 5.6}, 2.5},
                                                                               {{8.9, 5.6}, 2.5},
                                                                               {{8.9, 4.4}, 7.0}}) {
    ParticleStore gas;
    std::vector<int> ids(600);
    std::iota(ids.begin(), ids.end(), -300);
    std::shuffle(ids.begin(), ids.end(), rng);
    std::uniform_real_distribution<double> u(-0.5, 1.5), h(0.0, 1.0);
    for (int id : ids)
      gas.add(id, ParticleType::Mobile, box.lx * u(rng), box.ly * u(rng), 3.0 + height * h(rng));
    const std::vector<int> before(gas.id.begin(), gas.id.end());

    const int nx = static_cast<int>(box.lx / cutoff), ny = static_cast<int>(box.ly / cutoff);
    const double zlo = *std::min_element(gas.z.begin(), gas.z.end());
    std::vector<std::tuple<std::uint64_t, int, std::array<int, 3>>> expected;
    for (std::size_t k = 0; k < gas.size(); ++k) {
      const int cx = std::min(nx - 1, static_cast<int>(box.foldX(gas.x[k]) / (box.lx / nx)));
      const int cy = std::min(ny - 1, static_cast<int>(box.foldY(gas.y[k]) / (box.ly / ny)));
      const int cz = static_cast<int>((gas.z[k] - zlo) / cutoff);
      const std::uint64_t rank =
          order == CellOrder::Rows
              ? static_cast<std::uint64_t>(cx + nx * (cy + static_cast<std::int64_t>(ny) * cz))
              : CellList::mortonCode(cx, cy, cz);
      expected.emplace_back(rank, gas.id[k], std::array<int, 3>{cx, cy, cz});
    }
    std::sort(expected.begin(), expected.end());

    cells.sortAndBin(gas, box, cutoff);
    ASSERT_EQ(cells.nx(), nx);
    ASSERT_EQ(cells.nz(),
              static_cast<int>((*std::max_element(gas.z.begin(), gas.z.end()) - zlo) / cutoff) + 1);
    std::size_t shared = 0;
    for (std::size_t k = 0; k < gas.size(); ++k) {
      const auto& [code, id, c] = expected[k];
      ASSERT_EQ(gas.id[k], id) << "slot " << k << " at height " << height;
      EXPECT_EQ(before[cells.order()[k]], id) << "order() must say where slot " << k << " was";
      EXPECT_LE(cells.begin(c[0], c[1], c[2]), k);
      EXPECT_GT(cells.end(c[0], c[1], c[2]), k);
      shared += k > 0 && std::get<0>(expected[k - 1]) == code;
    }
    EXPECT_GT(shared, 100u) << "too few cells hold several spheres to test the order by id";
  }
}

TEST(NeighbourList, MortonReorderSortsByCellCodeThenId) {
  expectSortedByCellRankThenId(CellOrder::Morton);
}

TEST(NeighbourList, RowOrderSortsByRowMajorCellThenId) {
  expectSortedByCellRankThenId(CellOrder::Rows);
}

// A position that is not a number anywhere in the store, in any coordinate, is a blow-up.
TEST(NeighbourList, ANonFinitePositionAnywhereIsABlowUp) {
  const PeriodicBox box{6.9, 5.6};
  for (int coordinate = 0; coordinate < 3; ++coordinate) {
    ParticleStore gas;
    for (int k = 0; k < 300; ++k)
      gas.add(k, ParticleType::Mobile, 0.02 * k, 0.015 * k, 0.01 * k);
    (coordinate == 0 ? gas.x : coordinate == 1 ? gas.y : gas.z)[157] = std::nan("");
    CellList cells(CellOrder::Rows);
    try {
      cells.sortAndBin(gas, box, 1.1);
      ADD_FAILURE() << "a NaN in coordinate " << coordinate << " was not caught";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "simulation blew up: a particle position is not finite");
    }
  }
}

// One sphere thrown far above a small pile: far below the 2e6 layers of the Morton range, but the
// cell table would need more than 64 cells per sphere (+2^20), so it is a blow-up, not a table of
// millions of empty cells; a span within the bound is binned as usual.
TEST(NeighbourList, ASpanNeedingTooManyCellsPerSphereIsABlowUp) {
  const PeriodicBox box{6.9, 5.6}; // 6 x 5 cells of 1.1 d: 30 a layer
  const auto pileWithOneAt = [](double top) {
    ParticleStore gas;
    for (int k = 0; k < 300; ++k)
      gas.add(k, ParticleType::Mobile, 0.02 * k, 0.015 * k, 0.01 * k);
    gas.z[123] = top;
    return gas;
  };
  // 64 * 300 + 2^20 = 1 067 776 cells, 35 592.5 layers of 30, a span of 39 152 d: 3.9e4 d
  // (1 063 636 cells) is within only because of the 64 cells per sphere, 3.93e4 d is beyond.
  ParticleStore within = pileWithOneAt(3.9e4), beyond = pileWithOneAt(3.93e4);
  CellList cells(CellOrder::Rows);
  EXPECT_NO_THROW(cells.sortAndBin(within, box, 1.1));
  try {
    cells.sortAndBin(beyond, box, 1.1);
    ADD_FAILURE() << "a span of 3.93e4 d over 300 spheres was not caught";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "simulation blew up: particles span 3.93e+04 d in z");
  }
}

TEST(NeighbourList, BlocksOwnTheirPairsInCanonicalOrderAndCrossPairsAreIndexed) {
  const Simulation& sim = test::densePile();
  const VerletList& l = sim.pairs();
  const std::size_t n = sim.particles().size();
  const std::size_t S = l.blockSlots;
  ASSERT_EQ(S, VerletList::blockSlotsFor(n));
  ASSERT_EQ(l.blocks(), (n + S - 1) / S);
  ASSERT_EQ(l.blockPairBegin.front(), 0u);
  ASSERT_EQ(l.blockPairBegin.back(), l.size());
  ASSERT_EQ(l.crossBegin.size(), l.blocks() + 1);
  // The cross pairs each block must receive, worked out from the pairs alone.
  std::vector<std::vector<std::uint32_t>> expected(l.blocks());
  for (std::size_t b = 0; b < l.blocks(); ++b)
    for (std::size_t k = l.blockPairBegin[b]; k < l.blockPairBegin[b + 1]; ++k) {
      ASSERT_EQ(l.i[k] / S, b) << "pair " << k << " is not owned by its first member's block";
      ASSERT_LT(l.i[k], l.j[k]);
      if (k > 0)
        ASSERT_TRUE(l.i[k - 1] < l.i[k] || (l.i[k - 1] == l.i[k] && l.j[k - 1] < l.j[k]))
            << "pairs " << k - 1 << " and " << k << " are out of canonical order";
      if (l.j[k] / S != b)
        expected[l.j[k] / S].push_back(static_cast<std::uint32_t>(k));
    }
  std::size_t crossPairs = 0;
  for (std::size_t b = 0; b < l.blocks(); ++b) {
    const std::vector<std::uint32_t> listed(l.crossPairs.begin() + l.crossBegin[b],
                                            l.crossPairs.begin() + l.crossBegin[b + 1]);
    ASSERT_EQ(listed, expected[b]) << "cross pairs reaching into block " << b;
    crossPairs += listed.size();
  }
  EXPECT_GE(l.blocks(), 4u) << "the test system must exercise several blocks";
  EXPECT_GT(crossPairs, 0u);
}

TEST(NeighbourList, OrderDependsOnlyOnThePairSet) {
  // A checkpoint stores the list in its order; arranging it again, or any shuffle of it, must
  // give back the same order, or a resumed run would sum forces differently.
  const VerletList& l = test::densePile().pairs();
  VerletList shuffled = l;
  std::vector<std::uint32_t> order(l.size());
  std::iota(order.begin(), order.end(), 0u);
  Random rng(11);
  std::shuffle(order.begin(), order.end(), rng.engine());
  for (std::size_t k = 0; k < l.size(); ++k) {
    shuffled.i[k] = l.i[order[k]];
    shuffled.j[k] = l.j[order[k]];
  }
  const std::vector<std::uint32_t> from =
      shuffled.arrangeInBlocks(test::densePile().particles().size());
  EXPECT_EQ(shuffled.i, l.i);
  EXPECT_EQ(shuffled.j, l.j);
  EXPECT_EQ(shuffled.blockPairBegin, l.blockPairBegin);
  EXPECT_EQ(shuffled.crossBegin, l.crossBegin);
  EXPECT_EQ(shuffled.crossPairs, l.crossPairs);
  for (std::size_t k = 0; k < l.size(); ++k)
    ASSERT_EQ(l.i[order[from[k]]], shuffled.i[k]);
}

TEST(NeighbourList, ReorderingEveryFourthRebuildFollowsTheSameTrajectory) {
  // Between reorders the cell list indexes slots instead of moving particles; the physics must
  // not notice (only the summation order differs, so agreement is to round-off).
  const Simulation& pile = test::densePile();
  SimulationParams every4 = pile.params();
  every4.reorderEvery = 4;
  Simulation a(pile.params(), pile.particles());
  Simulation b(every4, pile.particles());
  const auto rebuilds0 = b.rebuildCount();
  auto idsAtRebuild = b.particles().id;
  std::int64_t seen = b.rebuildCount(), unchangedOrders = 0, changedOrders = 0;
  for (int k = 0; k < 1500; ++k) {
    a.step();
    b.step();
    if (b.rebuildCount() != seen) {
      const bool reordered = (b.rebuildCount() - 1) % 4 == 0;
      const bool same = b.particles().id == idsAtRebuild;
      EXPECT_EQ(same, !reordered) << "rebuild " << b.rebuildCount();
      unchangedOrders += same;
      changedOrders += !same;
      idsAtRebuild = b.particles().id;
      seen = b.rebuildCount();
    }
  }
  EXPECT_GT(b.rebuildCount() - rebuilds0, 4);
  EXPECT_GT(unchangedOrders, 0);
  EXPECT_GT(changedOrders, 0);
  EXPECT_EQ(engineContacts(a), engineContacts(b));
  double worst = 0;
  for (std::size_t k = 0; k < a.particles().size(); ++k) {
    const std::size_t r = test::slotOfId(b.particles(), a.particles().id[k]);
    worst = std::max({worst, std::fabs(a.particles().z[k] - b.particles().z[r]),
                      std::fabs(a.params().box.wrapDx(a.particles().x[k] - b.particles().x[r]))});
  }
  EXPECT_LT(worst, 1e-10);
}

TEST(ContactKernel, SetupPassLeavesTheHistoryBitForBitAndAStepAdvancesIt) {
  // A resumed or rebuilt state recomputes its forces with a setup pass; if that pass touched the
  // springs, the continuation would differ from the uninterrupted run.
  const Simulation& pile = test::densePile();
  const ContactLaw step = ContactLaw::from(pile.params().contact, pile.params().dt);
  ParticleStore store = pile.particles();
  ContactHistory history = pile.history();
  PairForceArrays pairs;
  computeContactForces(ContactKernel::Blocked, step.setupPass(), store, pile.params().box,
                       pile.pairs(), history, pairs);
  EXPECT_EQ(history.sx, pile.history().sx);
  EXPECT_EQ(history.sy, pile.history().sy);
  EXPECT_EQ(history.sz, pile.history().sz);
  EXPECT_EQ(history.touching, pile.history().touching);
  EXPECT_EQ(history.plastic, pile.history().plastic);
  ASSERT_GT(pairs.touchingPairs, 0u);
  double largest = 0.0;
  for (std::size_t k = 0; k < store.size(); ++k)
    largest = std::max(largest, std::fabs(store.fz[k]));
  EXPECT_GT(largest, 0.0) << "the setup pass must still give the contact forces";

  // The law of a time step, from the same state, moves on the springs of the contacts whose
  // surfaces move against each other.
  computeContactForces(ContactKernel::Blocked, step, store, pile.params().box, pile.pairs(),
                       history, pairs);
  std::size_t moved = 0;
  for (std::size_t k = 0; k < history.sx.size(); ++k)
    moved += history.sx[k] != pile.history().sx[k] ? 1 : 0;
  EXPECT_GT(moved, 0u);
}

// The settings check and the cell list apply one rule: for every skin, the smallest side the
// settings accept is a side the cell list bins, and the double just below it fails both (with
// skin 0.342, 3 (1 + skin) = 4.026 rounds to a side the cell list divides into only 2 cells;
// with others the double below 3 (1 + skin) still makes 3 cells).
TEST(NeighbourList, TheSmallestBoxTheSettingsAcceptIsOneTheCellListBins) {
  int roundedShort = 0, roundedLong = 0;
  for (int k = 0; k <= 2000; ++k) {
    const double skin = 0.001 * k, cell = kDiameter + skin, side = minBoxSide(skin);
    const double below = std::nextafter(side, 0.0);
    roundedShort += side > 3.0 * cell;
    roundedLong += side < 3.0 * cell;
    ASSERT_TRUE(fitsCellList(side, skin)) << "skin " << skin;
    ASSERT_FALSE(fitsCellList(below, skin)) << "skin " << skin;
    ParticleStore one;
    one.add(0, ParticleType::Mobile, 0.5, 0.5, 0.5);
    CellList cells(CellOrder::Rows);
    EXPECT_NO_THROW(cells.sortAndBin(one, PeriodicBox{side, side}, cell)) << "skin " << skin;
    EXPECT_EQ(cells.nx(), 3);
    EXPECT_THROW(cells.sortAndBin(one, PeriodicBox{below, side}, cell), std::invalid_argument)
        << "skin " << skin;
    EXPECT_THROW(cells.sortAndBin(one, PeriodicBox{side, below}, cell), std::invalid_argument)
        << "skin " << skin;
  }
  EXPECT_GT(roundedShort, 100) << "skins where 3 (1 + skin) falls short of 3 cells";
  EXPECT_GT(roundedLong, 100) << "skins where a side below 3 (1 + skin) makes 3 cells";
}
