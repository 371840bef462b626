// A run folder from the outside: the options it is written with, a new one made (never over an
// earlier run), the lock that keeps a second process out, and a run prepared in it.
#pragma once

#include <string>

#include "app/InitialState.hpp"
#include "config/RunConfig.hpp"
#include "config/Settings.hpp"

namespace chute {

struct RunOptions {
  std::string outDir;
  bool quiet = false; // no progress bar
  bool plots = true;  // draw PNGs with the tools/ scripts when python3 + matplotlib exist
};

// Creates dir (and parents); throws when it exists and is not empty, so nothing is overwritten,
// unless it is a run stopped before its first checkpoint (below): that one is cleared and reused.
void prepareRunFolder(const std::string& dir);

// A folder that a run or sweep was stopped in before its first checkpoint: nothing in it but the
// start-up files and the first outputs (config.toml, in.lammps, a branch sweep's branches.json,
// thermo.csv, the dumps, the lock, half-written temporaries), all of which the same command writes
// again the same, bit for bit. There is nothing to resume; the command is run again into it.
bool stoppedBeforeFirstCheckpoint(const std::string& dir);

// An advisory lock on a run folder (flock on dir/.chute.lock), held while this object lives and
// released by the system when the process dies: two processes never write one folder (say a
// `chute resume` started while the sweep it resumes still runs). Throws naming the folder.
class FolderLock {
public:
  explicit FolderLock(const std::string& dir);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

private:
  int fd_ = -1;
};

// A new run folder with config.toml, and the initial state (built, or read from init). A sweep
// starts at its first angle, a run at theta.
struct PreparedRun {
  RunConfig cfg;
  InitialState initial; // started with startSimulation(cfg.sim, ...)
};
enum class StartTilt { Theta, FirstSweepAngle };
PreparedRun prepareRun(Settings& settings, const RunOptions& opt, StartTilt tilt);

} // namespace chute
