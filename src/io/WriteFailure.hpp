// The one-line error of a write that failed (a full disk, a file-size limit, an I/O error): the
// file and the system's reason, so that a user knows what to free before `chute resume`.
#pragma once

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace chute {

// Call right after the failed operation, while errno still holds its reason.
[[noreturn]] inline void throwWriteFailure(const std::string& path) {
  const int err = errno;
  throw std::runtime_error(path + ": write failed (" +
                           (err != 0 ? std::strerror(err) : "unknown reason") + ")");
}

} // namespace chute
