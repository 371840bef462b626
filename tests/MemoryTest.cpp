// Memory the step loop holds: arrays as long as the pair list keep at most an eighth over their
// length across rebuilds (std::vector alone would keep up to twice it).
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "TestSystems.hpp"
#include "particles/AlignedVector.hpp"

using namespace chute;

TEST(Memory, GrowingByAFewKeepsAnEighthOfHeadroomNotTwice) {
  std::vector<double> v(1000);
  v.shrink_to_fit();
  resizeWithHeadroom(v, 1001);
  EXPECT_EQ(v.size(), 1001u);
  EXPECT_EQ(v.capacity(), 1001u + 1001u / 8);
  // A length that wanders below the headroom reallocates nothing.
  const double* data = v.data();
  for (std::size_t n : {990u, 1100u, 1010u, 1126u, 1000u})
    resizeWithHeadroom(v, n);
  EXPECT_EQ(v.data(), data);
  EXPECT_EQ(v.capacity(), 1126u);
}

TEST(Memory, PairListArraysStayWithinAnEighthOfTheListAcrossRebuilds) {
  Simulation sim = test::densePile();
  const std::int64_t rebuildsBefore = sim.rebuildCount();
  sim.run(3000);
  ASSERT_GT(sim.rebuildCount(), rebuildsBefore + 10) << "the flow must rebuild its list";
  const auto within = [](std::size_t capacity, std::size_t size, const char* what) {
    EXPECT_LE(capacity, size + size / 8 + 1)
        << what << ": capacity " << capacity << ", length " << size;
  };
  const std::size_t pairs = sim.pairs().size();
  within(sim.pairs().i.capacity(), pairs, "list i");
  within(sim.history().sx.capacity(), pairs, "history sx");
  within(sim.history().plastic.capacity(), pairs, "history plastic");
  within(sim.pairForces().fx.capacity(), pairs, "pair forces fx");
  within(sim.pairForces().flag.capacity(), pairs, "pair flags");
}
