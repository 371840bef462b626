// Memory the step loop holds: arrays as long as the pair list keep at most an eighth over their
// length across rebuilds (std::vector alone would keep up to twice it).
#include <gtest/gtest.h>

#include <algorithm>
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

TEST(Memory, PairListArraysStayWithinAnEighthOfTheLongestListAcrossRebuilds) {
  // A copy of the dense pile starts with exact capacities; its flow rebuilds the list every
  // dozen steps or so, and the list must grow past that first length for the test to test the
  // growth. std::vector alone would leave up to twice the longest list.
  Simulation sim = test::densePile();
  const std::size_t first = sim.pairs().size();
  const std::int64_t rebuildsBefore = sim.rebuildCount();
  std::size_t longest = first;
  for (int chunk = 0; chunk < 100; ++chunk) {
    sim.run(30);
    longest = std::max(longest, sim.pairs().size());
  }
  ASSERT_GT(sim.rebuildCount(), rebuildsBefore + 10) << "the flow must rebuild its list";
  ASSERT_GT(longest, first) << "the list never grew past its first allocation";
  const auto within = [&](std::size_t capacity, const char* what) {
    EXPECT_GE(capacity, longest) << what;
    EXPECT_LE(capacity, longest + longest / 8 + 1)
        << what << ": capacity " << capacity << ", longest list " << longest;
  };
  within(sim.pairs().i.capacity(), "list i");
  within(sim.pairs().j.capacity(), "list j");
  within(sim.history().sx.capacity(), "history sx");
  within(sim.history().plastic.capacity(), "history plastic");
  within(sim.pairForces().fx.capacity(), "pair forces fx");
  within(sim.pairForces().flag.capacity(), "pair flags");
  within(sim.pairForces().active.capacity(), "touching pairs");
  within(sim.pairForces().position.capacity(), "pair positions");
}
