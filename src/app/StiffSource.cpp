// The stiff point's source state and the angle it belongs to.
#include "app/StiffSource.hpp"

#include <cstdio>
#include <stdexcept>

#include <fmt/format.h>

namespace chute {

namespace {
constexpr const char* kTag = "stiff-source"; // protocolState: "stiff-source INDEX"
// Before the index was recorded, the file was kept for the last listed angle only.
constexpr const char* kLastAngleTag = "state-after-angle";
} // namespace

bool isStiffSourceRow(const AngleResult& r) {
  return r.state == AngleState::Flowing;
}

void writeStiffSource(const std::string& path, const std::string& configToml,
                      const SimulationState& state, std::size_t angleIndex) {
  Checkpoint c;
  c.configToml = configToml;
  c.protocolState = fmt::format("{} {}", kTag, angleIndex);
  c.state = state;
  writeCheckpoint(path, c);
}

std::size_t stiffSourceIndex(const Checkpoint& source, const RunConfig& cfg,
                             const std::string& file) {
  const std::size_t angles = cfg.protocol.flowAngles.size();
  if (source.protocolState == kLastAngleTag)
    return angles - 1;
  std::size_t index = 0;
  char tail = 0;
  const std::string format = fmt::format("{} %zu%c", kTag);
  if (std::sscanf(source.protocolState.c_str(), format.c_str(), &index, &tail) != 1 ||
      index >= angles)
    throw std::runtime_error(fmt::format(
        "{}: not a stiff point source (expected the state of one of the {} sweep_angles)", file,
        angles));
  return index;
}

} // namespace chute
