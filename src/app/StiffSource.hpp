// The source of the stiff point (paper Fig. 4 *): the exact state at the end of the lowest angle
// of sweep_angles that flowed steadily, and which angle that was.
#pragma once

#include <cstddef>
#include <string>

#include "config/RunConfig.hpp"
#include "io/Checkpoint.hpp"
#include "protocol/TiltProtocol.hpp"

namespace chute {

inline constexpr const char* kStiffSourceFile = "stiff_source.chk";

// The paper takes its stiff point at 20 deg, the lowest of its flowing angles. A pile whose last
// listed angle stops or never becomes steady has no steady flow there to stiffen, so the stiff
// point goes to the lowest listed angle that did flow steadily.
bool isStiffSourceRow(const AngleResult& r);

// Writes the state that ended the angle with this index (in sweep_angles) to path, atomically.
void writeStiffSource(const std::string& path, const std::string& configToml,
                      const SimulationState& state, std::size_t angleIndex);

// The index in sweep_angles of the angle a stiff source ended (the last, in a file written
// before the index was recorded); throws, naming file, if the source records none.
std::size_t stiffSourceIndex(const Checkpoint& source, const RunConfig& cfg,
                             const std::string& file);

} // namespace chute
