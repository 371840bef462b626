// The shared test systems are what they say: the dense pile loaded from the build's fixture is
// the pile settled from scratch, bit for bit, pair forces included.
#include <gtest/gtest.h>

#include <cstring>

#include "TestSystems.hpp"

namespace chute {
namespace {

template <class V> bool sameBits(const V& a, const V& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0);
}

TEST(TestSystems, TheSavedDensePileIsTheSettledPileBitForBit) {
  (void)test::loadOrSettleDensePile(); // makes sure the fixture exists
  const Simulation loaded = test::loadOrSettleDensePile();
  const Simulation settled =
      test::settledPile(300, 5.0, 5.0, test::kDensePileTime, test::kDensePileTheta);
  ASSERT_EQ(loaded.stepCount(), settled.stepCount());
  const ParticleStore& a = loaded.particles();
  const ParticleStore& b = settled.particles();
  for (auto m : {&ParticleStore::x, &ParticleStore::y, &ParticleStore::z, &ParticleStore::vx,
                 &ParticleStore::vy, &ParticleStore::vz, &ParticleStore::wx, &ParticleStore::wy,
                 &ParticleStore::wz, &ParticleStore::fx, &ParticleStore::fy, &ParticleStore::fz,
                 &ParticleStore::tx, &ParticleStore::ty, &ParticleStore::tz})
    EXPECT_TRUE(sameBits(a.*m, b.*m));
  ASSERT_TRUE(sameBits(loaded.pairs().i, settled.pairs().i));
  ASSERT_TRUE(sameBits(loaded.pairs().j, settled.pairs().j));
  const ContactHistory& ha = loaded.history();
  const ContactHistory& hb = settled.history();
  for (auto m : {&ContactHistory::sx, &ContactHistory::sy, &ContactHistory::sz,
                 &ContactHistory::touching, &ContactHistory::plastic})
    EXPECT_TRUE(sameBits(ha.*m, hb.*m));
  // The pair forces of the last step, of every touching pair (stored where position[k] says).
  const PairForceArrays& pa = loaded.pairForces();
  const PairForceArrays& pb = settled.pairForces();
  EXPECT_GT(pa.touchingPairs, 300u); // a dense pile: more contacts than spheres
  EXPECT_EQ(pa.touchingPairs, pb.touchingPairs);
  std::size_t compared = 0, differing = 0;
  for (std::size_t k = 0; k < loaded.pairs().size(); ++k) {
    if (ha.touching[k] == 0.0)
      continue;
    const std::uint32_t ea = pa.position[k], eb = pb.position[k];
    for (auto m : {&PairForceArrays::fx, &PairForceArrays::fy, &PairForceArrays::fz,
                   &PairForceArrays::tx, &PairForceArrays::ty, &PairForceArrays::tz})
      differing += std::memcmp(&(pa.*m)[ea], &(pb.*m)[eb], sizeof(double)) != 0;
    ++compared;
  }
  EXPECT_EQ(compared, pa.touchingPairs);
  EXPECT_EQ(differing, 0u);
}

} // namespace
} // namespace chute
