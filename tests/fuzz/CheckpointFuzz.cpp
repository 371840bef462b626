// Fuzz target: readCheckpoint (src/io/Checkpoint), the checkpoint.chk that `chute resume` and
// `--set init=FILE.chk` read, then what resume does with it at once: the settings saved in it
// (settingsFromToml) and a Simulation built from its state. Each input is read twice: as it is,
// and, when it begins with the checkpoint magic, with its length and FNV-1a checksum made right,
// so that mutations reach the payload's records and not only the checksum test. A
// std::exception is the expected answer to bad input.
#include <cstring>
#include <exception>
#include <string>

#include "FuzzSupport.hpp"
#include "config/RunConfig.hpp"
#include "io/Checkpoint.hpp"
#include "sim/Simulation.hpp"

namespace {
// The file with its length field and trailing checksum recomputed over the bytes between.
std::string withValidFrame(std::string_view in) {
  std::string f(in);
  const std::uint64_t n = f.size() - 24;
  std::memcpy(f.data() + 8, &n, sizeof n);
  std::uint64_t h = 1469598103934665603ULL;
  for (std::size_t k = 16; k < 16 + n; ++k)
    h = (h ^ static_cast<unsigned char>(f[k])) * 1099511628211ULL;
  std::memcpy(f.data() + 16 + n, &h, sizeof h);
  return f;
}

void readOne(const chute::fuzz::ScratchFile& file, std::string_view bytes) {
  chute::Checkpoint c;
  try {
    c = chute::readCheckpoint(file.write(bytes));
  } catch (const std::exception&) {
    return;
  }
  try {
    const chute::SavedSettings saved = chute::settingsFromToml(c.configToml, file.path());
    const chute::Simulation sim(saved.cfg.sim, std::move(c.state));
    (void)sim;
  } catch (const std::exception&) {
  }
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const chute::fuzz::ScratchFile file("checkpoint.chk");
  const std::string_view input = chute::fuzz::bytesOf(data, size);
  readOne(file, input);
  if (input.size() >= 24 && input.substr(0, 7) == "CHUTECK")
    readOne(file, withValidFrame(input));
  return 0;
}
