// Temporary-file, fsync, rename.
#include "io/AtomicFile.hpp"
#include "io/FaultInjection.hpp"
#include "io/WriteFailure.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <fcntl.h>
#include <unistd.h>

namespace chute {

namespace {
// Some file systems (FUSE, CIFS, 9p mounts) cannot sync a folder and say so with EINVAL or
// ENOTSUP; there the rename is as durable as they make it, and the write still stands.
void syncOrThrow(const std::string& path, int flags, bool folder) {
  const int fd = ::open(path.c_str(), flags);
  if (fd < 0)
    throw std::runtime_error("cannot open " + path + " to sync it: " + std::strerror(errno));
  const bool synced = ::fsync(fd) == 0;
  const int err = errno;
  ::close(fd);
  if (!synced && !(folder && (err == EINVAL || err == ENOTSUP)))
    throw std::runtime_error("cannot sync " + path + " to disk: " + std::strerror(err));
}
} // namespace

void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out)
      throw std::runtime_error("cannot write " + tmp + ": " + std::strerror(errno));
    write(out);
    out.flush();
    if (!out) {
      // The old file stays as it was; the half-written temporary goes, so that a full disk
      // leaves nothing behind but what was whole before.
      const int err = errno;
      out.close();
      std::remove(tmp.c_str());
      errno = err;
      throwWriteFailure(path);
    }
  }
  // The data must be on disk before the rename makes it the file, or a crash could leave a
  // whole-looking file with nothing in it.
  try {
    syncOrThrow(tmp, O_RDONLY, false);
  } catch (...) {
    std::remove(tmp.c_str()); // a full disk may only tell at the sync
    throw;
  }
  fault::beforeRename(path);
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + std::strerror(errno));
  // And the rename itself lives in the folder's entry, synced apart from the file.
  const std::filesystem::path folder = std::filesystem::path(path).parent_path();
  syncOrThrow(folder.empty() ? "." : folder.string(), O_RDONLY | O_DIRECTORY, true);
}

} // namespace chute
