// A run folder's checkpoint: its name, the tag line before the protocol state that tells `chute
// resume` which command the folder belongs to, and the folder's outputs cut back to it.
#pragma once

#include <string>
#include <utility>

#include "io/Checkpoint.hpp"

namespace chute {

inline constexpr const char* kCheckpointFile = "checkpoint.chk";
// The protocol state of a plain run's checkpoints (it has no protocol).
inline constexpr const char* kRunProtocolState = "run";

// A checkpoint's protocol state split into its tag line (see RunSession::setCheckpointTag) and
// the rest: a tag begins with "branch" and ends at the first newline, whatever bytes follow.
std::pair<std::string, std::string> splitCheckpointTag(const std::string& protocolState);
// Cuts thermo.csv, dump.lammpstrj and dump.contacts of dir back to the checkpoint's lengths; one
// the folder lacks starts afresh, and dir's checkpoint file is rewritten saying so.
void cutOutputsToCheckpoint(const std::string& dir, const Checkpoint& c);

} // namespace chute
