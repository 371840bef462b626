// Scratch paths, whole-file reads and running the chute program: shared by the tests that
// drive the program.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

namespace chute::test {

// A path under the test temp directory, named prefix + (this process's id) + name, with
// anything there removed. The id keeps tests that ctest runs in parallel, each in its own
// process, out of each other's files.
inline std::filesystem::path freshPath(const std::string& prefix, const std::string& name) {
  std::filesystem::path p = std::filesystem::path(::testing::TempDir()) /
                            (prefix + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(p);
  return p;
}

// Writes text to p, making its folders: the hand-made run folders of the script tests.
inline void writeText(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// thermo.csv without its last column (steps per wall-clock second, which no rerun repeats).
inline std::string thermoWithoutRate(const std::filesystem::path& p) {
  std::istringstream in(slurp(p));
  std::string line, out;
  while (std::getline(in, line))
    out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

// The exit code and captured output of one run of the chute program.
struct ChuteResult {
  int exitCode;
  std::string err;
  std::string out;
};

// Runs CHUTE_BINARY with `args` on `threads` OpenMP threads, capturing stdout and stderr;
// `shellPrefix` runs first in the same shell (e.g. a ulimit).
inline ChuteResult runChute(const std::string& args, int threads = 2,
                            const std::string& shellPrefix = "") {
  const std::filesystem::path errFile = freshPath("chute_proc_", "stderr.txt");
  const std::filesystem::path outFile = freshPath("chute_proc_", "stdout.txt");
  const std::string cmd = shellPrefix + "OMP_NUM_THREADS=" + std::to_string(threads) + " " +
                          CHUTE_BINARY + " " + args + " > " + outFile.string() + " 2> " +
                          errFile.string();
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(errFile), slurp(outFile)};
}

// Success of one run of the program; on failure, its exit code and what it printed, so that a
// failure on a machine nobody can log in to (CI) says why.
inline ::testing::AssertionResult succeeded(const ChuteResult& r) {
  if (r.exitCode == 0)
    return ::testing::AssertionSuccess();
  const auto tail = [](const std::string& s) {
    return s.size() > 4000 ? s.substr(s.size() - 4000) : s;
  };
  return ::testing::AssertionFailure() << "chute exited with " << r.exitCode << "\nstderr:\n"
                                       << tail(r.err) << "\nstdout:\n"
                                       << tail(r.out);
}

// A failure the program reports as it should: a non-zero exit and one line on stderr that
// mentions `mention`.
inline void expectOneLineError(const ChuteResult& r, const std::string& mention) {
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.err.find(mention), std::string::npos) << "stderr: " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "stderr: " << r.err;
}

} // namespace chute::test
