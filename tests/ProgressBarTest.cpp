// The progress bar as a log sees it (plain lines, no carriage returns) and as a terminal does.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

#include "app/ProgressBar.hpp"

namespace chute {
namespace {

std::string contents(std::FILE* f) {
  std::rewind(f);
  std::string s;
  for (int c; (c = std::fgetc(f)) != EOF;)
    s.push_back(static_cast<char>(c));
  return s;
}

TEST(ProgressBar, InALogWritesAPlainLineEveryFivePercentAndNoRedraws) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    ProgressBar bar(1000, true, f, false);
    for (int done = 1; done <= 1000; ++done)
      bar.update(done, "t 1.0 tau");
  }
  const std::string log = contents(f);
  std::fclose(f);
  EXPECT_EQ(log.find('\r'), std::string::npos);
  // One line at each of 5%, 10%, ... 100%: 20 lines.
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 20);
  EXPECT_NE(log.find(" 50.0%"), std::string::npos);
  EXPECT_NE(log.find("100.0%"), std::string::npos);
}

TEST(ProgressBar, OnATerminalRedrawsOneLineAndEndsIt) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    ProgressBar bar(10, true, f, true);
    bar.update(1, "start");
    bar.update(10, "end");
  }
  const std::string screen = contents(f);
  std::fclose(f);
  EXPECT_EQ(std::count(screen.begin(), screen.end(), '\r'), 2);
  EXPECT_EQ(std::count(screen.begin(), screen.end(), '\n'), 1);
  EXPECT_EQ(screen.back(), '\n');
}

TEST(ProgressBar, DisabledWritesNothing) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  ProgressBar bar(10, false, f, false);
  bar.update(10, "end");
  EXPECT_EQ(contents(f), "");
  std::fclose(f);
}

} // namespace
} // namespace chute
