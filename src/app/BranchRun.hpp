// One branch of a branch sweep in this process: started fresh from its source, resumed from its
// checkpoint, and its folder committed (renamed to the state it ended in) once its row is safe.
#pragma once

#include <filesystem>
#include <string>

#include "app/BranchJobs.hpp"
#include "app/RunFolder.hpp"
#include "app/SweepTable.hpp"
#include "io/Checkpoint.hpp"

namespace chute {

// In root/angle_<A>_running (or _stiff-running), from branch_source.chk (stiff_source.chk).
SweepRow runBranchFresh(const std::filesystem::path& root, const Job& job, const RunOptions& opt);
// The branch in work from its checkpoint c, whose protocol state (without the tag) is given.
SweepRow resumeBranch(const std::filesystem::path& work, Checkpoint c, const Job& job,
                      const std::string& protocolState, const RunOptions& opt);
// A branch folder whose row.json was written but which was not renamed yet (its checkpoint is
// removed just before the rename).
SweepRow commitFinishedFolder(const std::filesystem::path& work);

} // namespace chute
