// The law on staged inputs (PairData::evaluateStaged, the AVX-512 build's law), staged from the
// columns and from the per-sphere records, against the law through the pair indices
// (PairData::evaluate): the same forces and next history bit for bit, over ranges that start
// anywhere and end inside, at and past the chunk boundaries.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <utility>

#include "HistoryChecks.hpp"
#include "TestSystems.hpp"
#include "kernels/PairData.hpp"

namespace chute {
namespace {

struct Pairs {
  ContactHistory history;
  PairForceArrays out;
};

using StagedLaw = void (*)(const PairData&, std::ptrdiff_t, std::ptrdiff_t);

template <bool Advance> void stagedPlain(const PairData& d, std::ptrdiff_t m0, std::ptrdiff_t m1) {
  d.template evaluateStaged<double, Advance>(m0, m1);
}

#if defined(CHUTE_LAW_AVX512)
// As the production kernel compiles it: 8 wide.
template <bool Advance>
[[gnu::noinline, gnu::target("avx512f,avx512dq,avx512vl")]] void
stagedAvx512(const PairData& d, std::ptrdiff_t m0, std::ptrdiff_t m1) {
  d.template evaluateStaged<double, Advance>(m0, m1);
}
#endif

// The pile's touching pairs compacted over the whole list as one range, then the law over
// [m0, m1) both ways, from the same history.
void expectStagedEqualsIndexed(const ContactLaw& law, StagedLaw staged, std::ptrdiff_t m0,
                               std::ptrdiff_t m1End, bool fromRecords) {
  const Simulation& pile = test::densePile();
  const VerletList& list = pile.pairs();
  ParticleStore store = pile.particles();
  Pairs indexed{pile.history(), {}}, viaStage{pile.history(), {}};
  for (Pairs* p : {&indexed, &viaStage}) {
    p->out.resize(list.size());
    const PairData d = pairData(law, store, pile.params().box, list, p->history, p->out);
    const auto np = static_cast<std::ptrdiff_t>(list.size());
    markTouching(d, p->out.flag.data(), 0, np);
    p->out.touchingPairs = compactTouching(d, p->out.flag.data(), 0, np, p->out.active.data(),
                                           p->out.position.data(), 0);
  }
  const auto count = static_cast<std::ptrdiff_t>(indexed.out.touchingPairs);
  // The ranges must end where asked (all but the whole list), or the chunks' edges go untested.
  if (m1End < (1 << 30))
    ASSERT_GE(count, m1End);
  const std::ptrdiff_t m1 = std::min(m1End, count);
  ASSERT_LT(m0, m1);
  {
    const PairData d = pairData(law, store, pile.params().box, list, indexed.history, indexed.out);
    for (std::ptrdiff_t m = m0; m < m1; ++m)
      law.advance > 0.0 ? d.evaluate<double, true>(m) : d.evaluate<double, false>(m);
  }
  {
    PairData d = pairData(law, store, pile.params().box, list, viaStage.history, viaStage.out);
    AlignedVector<double> records(12 * store.size());
    if (fromRecords) {
      packRecords(d, 0, static_cast<std::ptrdiff_t>(store.size()), records.data());
      d.rec = records.data();
    }
    staged(d, m0, m1);
  }
  test::expectSameHistory(viaStage.history, indexed.history);
  std::size_t mismatch = 0;
  for (std::ptrdiff_t m = m0; m < m1; ++m) {
    const auto q = static_cast<std::size_t>(m);
    const auto differ = [](double a, double b) {
      return std::bit_cast<std::uint64_t>(a) != std::bit_cast<std::uint64_t>(b);
    };
    mismatch += differ(viaStage.out.fx[q], indexed.out.fx[q]) ||
                differ(viaStage.out.fy[q], indexed.out.fy[q]) ||
                differ(viaStage.out.fz[q], indexed.out.fz[q]) ||
                differ(viaStage.out.tx[q], indexed.out.tx[q]) ||
                differ(viaStage.out.ty[q], indexed.out.ty[q]) ||
                differ(viaStage.out.tz[q], indexed.out.tz[q]);
  }
  EXPECT_EQ(mismatch, 0u) << "of " << m1 - m0 << " touching pairs";
}

} // namespace

TEST(StagedLaw, GivesTheIndexedLawsForcesAndHistoryBitForBit) {
  const Simulation& pile = test::densePile();
  const ContactLaw step = ContactLaw::from(pile.params().contact, pile.params().dt);
  // The chunks are 128 pairs: ranges inside one, exactly one, across one and several, from an
  // unaligned start, and the whole list.
  const std::pair<std::ptrdiff_t, std::ptrdiff_t> ranges[] = {{0, 1},   {0, 127}, {0, 128},
                                                              {0, 129}, {5, 262}, {3, 1 << 30}};
  for (const auto& [m0, m1] : ranges)
    for (const ContactLaw& law : {step, step.setupPass()}) {
      SCOPED_TRACE(::testing::Message()
                   << "pairs [" << m0 << ", " << m1 << "), setup pass " << (law.advance == 0.0));
      const bool advance = law.advance > 0.0;
      // Staged from the columns and from the records (4 pairs at a time, the rest scalar).
      for (const bool records : {false, true}) {
        SCOPED_TRACE(records ? "from the records" : "from the columns");
        expectStagedEqualsIndexed(law, advance ? stagedPlain<true> : stagedPlain<false>, m0, m1,
                                  records);
#if defined(CHUTE_LAW_AVX512)
        expectStagedEqualsIndexed(law, advance ? stagedAvx512<true> : stagedAvx512<false>, m0, m1,
                                  records);
#endif
      }
    }
}

} // namespace chute
