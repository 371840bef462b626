// One check shared by the kernel tests: two contact histories equal bit for bit, column by column
// (each column named in a failure).
#pragma once

#include <gtest/gtest.h>

#include "neighbours/ContactHistory.hpp"

namespace chute::test {

inline void expectSameHistory(const ContactHistory& got, const ContactHistory& want) {
  EXPECT_EQ(got.sx, want.sx);
  EXPECT_EQ(got.sy, want.sy);
  EXPECT_EQ(got.sz, want.sz);
  EXPECT_EQ(got.touching, want.touching);
  EXPECT_EQ(got.plastic, want.plastic);
}

} // namespace chute::test
