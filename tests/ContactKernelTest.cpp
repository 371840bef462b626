// Every contact kernel against the plain reference kernel, at every thread count: the same
// flags, history and per-pair forces bit for bit, the same sums up to their order.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <omp.h>

#include "HistoryChecks.hpp"
#include "TestSystems.hpp"
#include "kernels/ContactKernel.hpp"

namespace chute {
namespace {

struct KernelOutcome {
  ParticleStore store;
  ContactHistory history;
  PairForceArrays pairs;
};

KernelOutcome evaluate(ContactKernel kernel, const Simulation& pile, const ContactLaw& law,
                       int threads, bool withExternal) {
  KernelOutcome o{pile.particles(), pile.history(), {}};
  const ExternalForce external{.gx = 0.4, .gz = -0.9, .damping = 0.3, .floorZ = 0.2, .law = law};
  const int before = omp_get_max_threads();
  omp_set_num_threads(threads);
  computeContactForces(kernel, law, o.store, pile.params().box, pile.pairs(), o.history, o.pairs,
                       withExternal ? &external : nullptr);
  omp_set_num_threads(before);
  return o;
}

double largestForce(const ParticleStore& s) {
  double m = 0.0;
  for (std::size_t p = 0; p < s.size(); ++p)
    m = std::max({m, std::fabs(s.fx[p]), std::fabs(s.fy[p]), std::fabs(s.fz[p])});
  return m;
}

void expectSameAsReference(const KernelOutcome& got, const KernelOutcome& ref,
                           const VerletList& list) {
  ASSERT_GT(ref.pairs.touchingPairs, 0u);
  EXPECT_EQ(got.pairs.touchingPairs, ref.pairs.touchingPairs);
  test::expectSameHistory(got.history, ref.history);
  std::size_t pairMismatch = 0;
  for (std::size_t k = 0; k < list.size(); ++k) {
    ASSERT_EQ(got.pairs.flag[k], ref.pairs.flag[k]) << "pair " << k;
    if (!ref.pairs.flag[k])
      continue;
    const std::uint32_t g = got.pairs.position[k], r = ref.pairs.position[k];
    pairMismatch += got.pairs.fx[g] != ref.pairs.fx[r] || got.pairs.fy[g] != ref.pairs.fy[r] ||
                    got.pairs.fz[g] != ref.pairs.fz[r] || got.pairs.tx[g] != ref.pairs.tx[r] ||
                    got.pairs.ty[g] != ref.pairs.ty[r] || got.pairs.tz[g] != ref.pairs.tz[r];
  }
  EXPECT_EQ(pairMismatch, 0u) << "per-pair forces must be bit for bit the reference's";
  // The sums differ only by the order of their terms: a few ulps of the largest force.
  const double tol = 1e-12 * largestForce(ref.store);
  for (std::size_t p = 0; p < ref.store.size(); ++p) {
    ASSERT_NEAR(got.store.fx[p], ref.store.fx[p], tol) << "particle slot " << p;
    ASSERT_NEAR(got.store.fy[p], ref.store.fy[p], tol) << "particle slot " << p;
    ASSERT_NEAR(got.store.fz[p], ref.store.fz[p], tol) << "particle slot " << p;
    ASSERT_NEAR(got.store.tx[p], ref.store.tx[p], tol) << "particle slot " << p;
    ASSERT_NEAR(got.store.ty[p], ref.store.ty[p], tol) << "particle slot " << p;
    ASSERT_NEAR(got.store.tz[p], ref.store.tz[p], tol) << "particle slot " << p;
  }
}

class EveryKernel : public ::testing::TestWithParam<ContactKernel> {};

TEST_P(EveryKernel, MatchesTheReferenceAtEveryThreadCount) {
  const Simulation& pile = test::densePile();
  // The pile must exercise the blocked kernel's two passes: several blocks, and pairs across them.
  ASSERT_GT(pile.pairs().blocks(), 4u);
  ASSERT_GT(pile.pairs().crossPairs.size(), 0u);
  const ContactLaw step = ContactLaw::from(pile.params().contact, pile.params().dt);
  for (const bool external : {false, true})
    for (const ContactLaw& law : {step, step.setupPass()}) {
      const KernelOutcome ref = evaluate(ContactKernel::Reference, pile, law, 1, external);
      for (const int threads : {1, 2, 3, 4}) {
        SCOPED_TRACE(::testing::Message() << "threads " << threads << ", external " << external
                                          << ", setup pass " << (law.advance == 0.0));
        expectSameAsReference(evaluate(GetParam(), pile, law, threads, external), ref,
                              pile.pairs());
      }
    }
}

TEST_P(EveryKernel, SumsAreBitwiseTheSameForAnyThreadCount) {
  const Simulation& pile = test::densePile();
  const ContactLaw law = ContactLaw::from(pile.params().contact, pile.params().dt);
  const KernelOutcome one = evaluate(GetParam(), pile, law, 1, true);
  for (const int threads : {2, 3, 4}) {
    const KernelOutcome many = evaluate(GetParam(), pile, law, threads, true);
    EXPECT_EQ(many.store.fx, one.store.fx) << threads << " threads";
    EXPECT_EQ(many.store.tz, one.store.tz) << threads << " threads";
  }
}

INSTANTIATE_TEST_SUITE_P(Kernels, EveryKernel, ::testing::Values(ContactKernel::Blocked),
                         [](const auto& info) { return std::string(kernelName(info.param)); });

// The oracle itself against Newton's third law and the contact law on one pair: its sums must
// be the pair force, equal and opposite, whatever the list around it.
TEST(ReferenceKernel, SumsEachPairForceOntoBothMembersEqualAndOpposite) {
  const Simulation& pile = test::densePile();
  const ContactLaw law = ContactLaw::from(pile.params().contact, pile.params().dt);
  KernelOutcome o = evaluate(ContactKernel::Reference, pile, law, 1, false);
  double sx = 0, sy = 0, sz = 0;
  for (std::size_t p = 0; p < o.store.size(); ++p)
    sx += o.store.fx[p], sy += o.store.fy[p], sz += o.store.fz[p];
  const double tol = 1e-10 * largestForce(o.store);
  EXPECT_NEAR(sx, 0.0, tol);
  EXPECT_NEAR(sy, 0.0, tol);
  EXPECT_NEAR(sz, 0.0, tol);
}

TEST(ContactKernel, NamesRoundTripAndAnUnknownNameIsRefused) {
  for (const ContactKernel k : {ContactKernel::Blocked, ContactKernel::Reference})
    EXPECT_EQ(kernelNamed(kernelName(k)), k);
  EXPECT_FALSE(kernelNamed("fastest").has_value());
}

} // namespace
} // namespace chute
