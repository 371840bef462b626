// Making a run folder, locking it, and preparing a run in it (config.toml, the initial state).
#include "app/RunFolder.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <stdexcept>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <fmt/format.h>
#include <omp.h>

#include "app/RunFiles.hpp"
#include "io/AtomicFile.hpp"

namespace fs = std::filesystem;

namespace chute {

bool stoppedBeforeFirstCheckpoint(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec) || fs::is_empty(dir, ec))
    return false;
  bool started = false;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    const bool temporary = name.size() > 4 && name.substr(name.size() - 4) == ".tmp";
    if (!e.is_regular_file(ec) ||
        !(temporary || name == ".chute.lock" || name == "config.toml" || name == "in.lammps" ||
          name == kThermoFile || name == kDumpFile || name == kContactsFile ||
          name == "branches.json"))
      return false;
    started = started || name == "config.toml" || name == "config.toml.tmp";
  }
  return started && !ec;
}

void prepareRunFolder(const std::string& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec))
      throw std::runtime_error(fmt::format("--out {}: exists and is not a folder", dir));
    if (stoppedBeforeFirstCheckpoint(dir)) {
      const FolderLock notInUse(dir); // throws while the run that began it still runs
      for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename() != ".chute.lock")
          fs::remove(e.path());
    } else if (!fs::is_empty(dir, ec)) {
      throw std::runtime_error(
          fmt::format("--out {}: folder is not empty; refusing to overwrite an earlier run", dir));
    }
  }
  fs::create_directories(dir, ec);
  if (ec)
    throw std::runtime_error(fmt::format("--out {}: cannot create folder: {}", dir, ec.message()));
}

FolderLock::FolderLock(const std::string& dir) {
  const std::string path = (fs::path(dir) / ".chute.lock").string();
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw std::runtime_error(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    throw std::runtime_error(
        fmt::format("{}: in use by another chute process (it holds {})", dir, path));
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0)
    ::close(fd_); // releases the lock
}

PreparedRun prepareRun(Settings& settings, const RunOptions& opt, StartTilt tilt) {
  RunConfig cfg = RunConfig::from(settings);
  if (tilt == StartTilt::FirstSweepAngle)
    cfg.sim.thetaDeg = cfg.protocol.flowAngles.front();
  InitialState initial = makeInitialState(cfg); // reads init before anything is written
  // The box and sphere count of an init file become the run's: config.toml (and checkpoints)
  // then say them.
  settings.set("lx", fmt::format("{}", cfg.sim.box.lx));
  settings.set("ly", fmt::format("{}", cfg.sim.box.ly));
  if (!cfg.init.empty() && initial.store().mobileCount() > 0)
    settings.set("n", fmt::format("{}", initial.store().mobileCount()));
  prepareRunFolder(opt.outDir);
  writeFileAtomically((fs::path(opt.outDir) / "config.toml").string(),
                      [&](std::ostream& o) { o << settings.toToml(); });
  if (!opt.quiet)
    std::cerr << fmt::format("chute {}: {} spheres ({} mobile), box {} x {} d, theta = {} deg, "
                             "{} threads, run folder {}\n",
                             CHUTE_VERSION, initial.store().size(), initial.store().mobileCount(),
                             cfg.sim.box.lx, cfg.sim.box.ly, cfg.sim.thetaDeg,
                             omp_get_max_threads(), opt.outDir);
  return {std::move(cfg), std::move(initial)};
}

} // namespace chute
