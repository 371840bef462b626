// Fuzz target: readRowFile (src/app/SweepTable), an angle folder's row.json, which `chute
// resume`, `chute branch` and `chute sweep --collect` read to learn which angles are done. A
// std::exception is the expected answer to bad input.
#include <exception>

#include "FuzzSupport.hpp"
#include "app/SweepTable.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const chute::fuzz::ScratchFile file("row.json");
  try {
    const chute::SweepRow row = chute::readRowFile(file.write(chute::fuzz::bytesOf(data, size)));
    (void)chute::angleFolderName(row);
  } catch (const std::exception&) {
  }
  return 0;
}
