// Writing a file so that a reader never sees it half-written: temporary file, fsync, rename.
#pragma once

#include <functional>
#include <ostream>
#include <string>

namespace chute {

// Calls write(stream) on a temporary next to path, then renames it over path.
// Throws std::runtime_error naming path when any step fails; the old file is then untouched.
void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

} // namespace chute
