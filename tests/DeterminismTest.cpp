// Bitwise reproducibility: the full state after 2000 steps of flow is the same for every number of
// OpenMP threads (no summation order may depend on the thread count).
#include <gtest/gtest.h>

#include <cstring>

#include <omp.h>

#include "OmpThreads.hpp"
#include "TestSystems.hpp"

using namespace chute;

namespace {
// FNV-1a over the bytes of every state column, in id order, plus the contact history by id pair.
std::uint64_t stateHash(const Simulation& sim) {
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&](const void* data, std::size_t bytes) {
    const auto* c = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < bytes; ++k)
      h = (h ^ c[k]) * 1099511628211ULL;
  };
  const auto& p = sim.particles();
  std::vector<std::size_t> byId(p.size());
  for (std::size_t k = 0; k < p.size(); ++k)
    byId[k] = k;
  std::sort(byId.begin(), byId.end(), [&](auto a, auto b) { return p.id[a] < p.id[b]; });
  for (std::size_t k : byId)
    for (const auto* col : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.fx,
                            &p.fy, &p.fz, &p.tx, &p.ty, &p.tz})
      mix(&(*col)[k], sizeof(double));
  const auto& l = sim.pairs();
  const auto& hist = sim.history();
  std::vector<std::tuple<int, int, std::size_t>> contacts;
  for (std::size_t k = 0; k < l.size(); ++k)
    if (hist.touching[k] > 0)
      contacts.emplace_back(std::min(p.id[l.i[k]], p.id[l.j[k]]),
                            std::max(p.id[l.i[k]], p.id[l.j[k]]), k);
  std::sort(contacts.begin(), contacts.end());
  for (const auto& [a, b, k] : contacts) {
    const double sign = p.id[l.i[k]] == a ? 1.0 : -1.0;
    const double s[4] = {sign * hist.sx[k], sign * hist.sy[k], sign * hist.sz[k], hist.plastic[k]};
    mix(&a, sizeof a);
    mix(&b, sizeof b);
    mix(s, sizeof s);
  }
  return h;
}
} // namespace

namespace {
// The state hash after 2000 steps of `params` on the dense pile at 1, 2, 3, 4 and 8 threads;
// `rebuilds` gets the number of neighbour rebuilds of the run.
std::vector<std::uint64_t> hashesOverThreadCounts(const SimulationParams& params,
                                                  std::int64_t& rebuilds) {
  test::OmpThreads restore(omp_get_max_threads());
  std::vector<std::uint64_t> hashes;
  for (int threads : {1, 2, 3, 4, 8}) {
    restore.set(threads);
    Simulation sim(params, test::densePile().particles());
    sim.run(2000);
    rebuilds = sim.rebuildCount();
    hashes.push_back(stateHash(sim));
  }
  return hashes;
}
} // namespace

TEST(Determinism, StateAfter2000StepsIsBitwiseIdenticalForEveryThreadCount) {
  std::int64_t rebuilds = 0;
  const std::vector<std::uint64_t> hashes =
      hashesOverThreadCounts(test::densePile().params(), rebuilds);
  EXPECT_GT(rebuilds, 3) << "the run must cross neighbour rebuilds and reorders";
  EXPECT_GE(test::densePile().pairs().blocks(), 4u) << "the sum must be shared between blocks";
  for (std::size_t k = 1; k < hashes.size(); ++k)
    EXPECT_EQ(hashes[k], hashes[0]) << "thread count index " << k;
}

// The same with the cells along the Morton curve (cell_order = morton).
TEST(Determinism, MortonOrderIsBitwiseIdenticalForEveryThreadCountToo) {
  SimulationParams params = test::densePile().params();
  params.cellOrder = CellOrder::Morton;
  std::int64_t rebuilds = 0;
  const std::vector<std::uint64_t> hashes = hashesOverThreadCounts(params, rebuilds);
  for (std::size_t k = 1; k < hashes.size(); ++k)
    EXPECT_EQ(hashes[k], hashes[0]) << "thread count index " << k;
}

TEST(Determinism, TheHashSeesASingleBitOfDifference) {
  Simulation a(test::densePile().params(), test::densePile().particles());
  Simulation b(test::densePile().params(), test::densePile().particles());
  auto& q = b.mutableParticles();
  std::size_t slot = 0; // a mobile sphere: the bed's velocities are not state
  while (!q.isMobile(slot))
    ++slot;
  q.vx[slot] = std::nextafter(q.vx[slot], 1e9);
  EXPECT_NE(stateHash(a), stateHash(b));
  // (After some steps such a difference may also be rounded away: a sphere resting on the bed
  // loses one ulp of its velocity in the next kick.)
}
