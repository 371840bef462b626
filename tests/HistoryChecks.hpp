// One check shared by the kernel tests: two contact histories equal bit for bit, column by column
// (each column named in a failure; -0 against +0 and NaN against NaN compared as bits).
#pragma once

#include <gtest/gtest.h>

#include <bit>
#include <cstddef>
#include <cstdint>

#include "neighbours/ContactHistory.hpp"

namespace chute::test {

template <class Column>
void expectSameBits(const Column& got, const Column& want, const char* name) {
  ASSERT_EQ(got.size(), want.size()) << name;
  std::size_t differ = 0, first = got.size();
  for (std::size_t k = 0; k < got.size(); ++k)
    if (std::bit_cast<std::uint64_t>(got[k]) != std::bit_cast<std::uint64_t>(want[k])) {
      first = differ == 0 ? k : first;
      ++differ;
    }
  EXPECT_EQ(differ, 0u) << name << ": " << differ << " of " << got.size()
                        << " entries differ, the first at " << first;
}

inline void expectSameHistory(const ContactHistory& got, const ContactHistory& want) {
  expectSameBits(got.sx, want.sx, "sx");
  expectSameBits(got.sy, want.sy, "sy");
  expectSameBits(got.sz, want.sz, "sz");
  expectSameBits(got.touching, want.touching, "touching");
  expectSameBits(got.plastic, want.plastic, "plastic");
}

} // namespace chute::test
