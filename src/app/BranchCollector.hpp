// The last stage of a branch sweep: once every branch is done, the stop search (or the static
// pile) continues serially in the run folder, then the table, summary and figures of the whole.
#pragma once

#include <filesystem>
#include <string>

#include "app/RunFolder.hpp"
#include "io/Checkpoint.hpp"

namespace chute {

// Collects root (locked by the caller): continues an interrupted tail stage from its checkpoint,
// or starts it; throws naming what is still missing, with sweep.csv written so far.
int collectInto(const std::filesystem::path& root, const RunOptions& opt);
// The tail stage from its checkpoint c, whose protocol state (without the tag) is given.
int resumeTail(const std::filesystem::path& root, Checkpoint c, const std::string& protocolState,
               const RunOptions& opt);

} // namespace chute
