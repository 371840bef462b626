// The compaction of touching pairs (kernels/PairData.hpp) against its plain loop: the same
// compacted indices, the same place for every pair, the same history resets, for lengths that
// leave every tail and masks of every density.
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "kernels/PairData.hpp"

using namespace chute;

namespace {

struct History {
  std::vector<double> sx, sy, sz, touch, plast;
  explicit History(std::size_t n) : sx(n), sy(n), sz(n), touch(n), plast(n) {}
  void into(PairData& d) {
    d.sx = sx.data(), d.sy = sy.data(), d.sz = sz.data();
    d.touch = touch.data(), d.plast = plast.data();
  }
  bool operator==(const History&) const = default;
};

} // namespace

TEST(TouchingCompaction, TheVectorLoopGivesThePlainLoopsIndicesPlacesAndResets) {
  std::mt19937_64 gen(31);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int cases = 0;
  for (double density : {0.0, 0.1, 0.5, 0.9, 1.0})
    for (std::ptrdiff_t k0 : {0, 3, 8})
      for (std::ptrdiff_t len : {0, 1, 7, 8, 9, 15, 16, 17, 63, 200}) {
        for (double advance : {1.0, 0.0}) {
          const std::ptrdiff_t k1 = k0 + len;
          const auto n = static_cast<std::size_t>(k1) + 1;
          std::vector<std::uint32_t> flag(n);
          History h(n);
          for (std::size_t k = 0; k < n; ++k) {
            flag[k] = u(gen) < density ? 1 : 0;
            // Some pairs that no longer touch still carry history (a contact that has just
            // opened): those are reset, and only those.
            if (u(gen) < 0.3) {
              h.touch[k] = 1.0, h.plast[k] = u(gen) < 0.5 ? 1.0 : 0.0;
              h.sx[k] = u(gen), h.sy[k] = u(gen), h.sz[k] = u(gen);
            }
          }
          History plainHistory = h;
          PairData d{};
          d.law.advance = advance;
          const std::uint32_t base = 1000;
          std::vector<std::uint32_t> out(n, 7), position(n, 7), plainOut(n, 7), plainPosition(n, 7);
          h.into(d);
          const std::uint32_t count =
              compactTouching(d, flag.data(), k0, k1, out.data(), position.data(), base);
          plainHistory.into(d);
          const std::uint32_t plainCount = compactTouchingPlain(
              d, flag.data(), k0, k1, plainOut.data(), plainPosition.data(), base);
          ASSERT_EQ(count, plainCount) << "density " << density << ", pairs " << k0 << ".." << k1;
          for (std::uint32_t m = 0; m < count; ++m)
            ASSERT_EQ(out[m], plainOut[m]) << m;
          for (std::ptrdiff_t k = k0; k < k1; ++k)
            ASSERT_EQ(position[static_cast<std::size_t>(k)],
                      plainPosition[static_cast<std::size_t>(k)])
                << k;
          EXPECT_TRUE(h == plainHistory) << "the history resets";
          std::uint32_t touching = 0;
          for (std::ptrdiff_t k = k0; k < k1; ++k)
            touching += flag[static_cast<std::size_t>(k)];
          EXPECT_EQ(count, touching);
          ++cases;
        }
      }
  EXPECT_EQ(cases, 300);
}
