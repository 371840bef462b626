// Reading snapshots back from a run folder: the particle dump (dump.lammpstrj, written by
// DumpWriter) and the contact dump (dump.contacts, ContactDumpWriter), paired by time step.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>

#include "sim/Snapshot.hpp"

namespace chute {

// What the dumps do not hold: taken from the run's config.toml.
struct SnapshotMeta {
  double dt = 1e-4;
  double thetaDeg = 0;
  double mu = 0.5;
  double gravity = 1.0;
};

// Line-counting text reader shared by both dump formats; every error names file and line.
class DumpLines {
public:
  explicit DumpLines(const std::string& path);
  bool next(std::string& line); // false at the end of the file
  [[noreturn]] void fail(const std::string& what) const;
  const std::string& path() const { return path_; }
  int line() const { return line_; }
  // Bytes of the file after the lines read so far: a count is checked against it before
  // anything is reserved for it.
  std::uintmax_t bytesLeft();

private:
  std::string path_;
  std::ifstream in_;
  int line_ = 0;
  std::uintmax_t bytes_ = 0, read_ = 0;
};

class SnapshotReader {
public:
  // Throws std::runtime_error naming the file when one cannot be opened.
  SnapshotReader(const std::string& particlePath, const std::string& contactPath,
                 const SnapshotMeta& meta);
  // The next contact frame with the particle frame of the same step (particle frames without
  // a contact frame are skipped). False at the clean end of the contact dump; a truncated or
  // malformed frame, or a contact frame without its particle frame, throws with file and line:
  // a count the rest of the file cannot hold (refused before anything is reserved), ids below 1
  // or repeated, repeated contacts, types other than 1 and 2, bounds with lo >= hi or a periodic
  // side over 2^21 d, non-finite numbers, a radius other than 1/2, a mobile sphere outside
  // [zlo, zhi]. Periodic x and y are wrapped into [0, L), up to 512 box lengths away.
  bool next(Snapshot& s);

private:
  bool readParticleFrame(Snapshot& s);
  SnapshotMeta meta_;
  DumpLines particles_, contacts_;
};

} // namespace chute
