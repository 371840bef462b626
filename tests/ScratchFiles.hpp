// Scratch paths and whole-file reads shared by the tests that drive the chute program.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace chute::test {

// A path under the test temp directory, named prefix + name, with anything there removed.
inline std::filesystem::path freshPath(const std::string& prefix, const std::string& name) {
  std::filesystem::path p = std::filesystem::path(::testing::TempDir()) / (prefix + name);
  std::filesystem::remove_all(p);
  return p;
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

} // namespace chute::test
