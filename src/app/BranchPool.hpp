// The branches of a branch sweep run locally: at most `jobs` child processes at a time.
#pragma once

#include <filesystem>

#include "app/RunFolder.hpp"
#include "config/RunConfig.hpp"

namespace chute {

// Runs every branch not done yet (a running one is continued), then the stiff point as soon as
// its source is known; throws naming the failed ones and their logs once all have ended.
void runBranchesLocally(const std::filesystem::path& root, const SavedSettings& src, int jobs,
                        const RunOptions& opt);

} // namespace chute
