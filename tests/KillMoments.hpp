// The seeded generator that kill tests draw their kill moments from, so that a failure replays:
// the seed is printed with the test's output, and CHUTE_KILL_SEED=<seed> draws the same moments.
#pragma once

#include <cstdlib>
#include <iostream>
#include <random>
#include <string>

#include <gtest/gtest.h>

namespace chute::test {

inline std::mt19937 killMoments() {
  const char* given = std::getenv("CHUTE_KILL_SEED");
  const std::uint32_t seed =
      given && *given ? static_cast<std::uint32_t>(std::stoul(given)) : std::random_device{}();
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::cout << "kill moments of " << info->test_suite_name() << "." << info->name()
            << " drawn with CHUTE_KILL_SEED=" << seed << std::endl;
  ::testing::Test::RecordProperty("kill_seed", std::to_string(seed));
  return std::mt19937(seed);
}

} // namespace chute::test
