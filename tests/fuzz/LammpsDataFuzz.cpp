// Fuzz target: readLammpsData (src/io/LammpsData), the LAMMPS data file of `--set init=FILE`.
// A std::exception is the expected answer to bad input; what the reader accepts must hold
// spheres chute can start from: ids unique and positive, types 1 or 2, every number finite,
// x and y folded into the box.
#include <algorithm>
#include <cmath>
#include <exception>
#include <vector>

#include "FuzzSupport.hpp"
#include "io/LammpsData.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const chute::fuzz::ScratchFile file("lammps.data");
  chute::LammpsState st;
  try {
    st = chute::readLammpsData(file.write(chute::fuzz::bytesOf(data, size)));
  } catch (const std::exception&) {
    return 0;
  }
  const auto& p = st.particles;
  if (!(std::isfinite(st.box.lx) && st.box.lx > 0 && std::isfinite(st.box.ly) && st.box.ly > 0))
    chute::fuzz::broken("accepted a box that is not finite and positive");
  std::vector<std::int32_t> ids(p.id.begin(), p.id.end());
  std::sort(ids.begin(), ids.end());
  if (std::adjacent_find(ids.begin(), ids.end()) != ids.end() || (!ids.empty() && ids[0] < 1))
    chute::fuzz::broken("accepted repeated or non-positive ids");
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (!(p.x[k] >= 0 && p.x[k] < st.box.lx && p.y[k] >= 0 && p.y[k] < st.box.ly))
      chute::fuzz::broken("accepted a position left outside the periodic box");
    if (!std::isfinite(p.z[k]))
      chute::fuzz::broken("accepted a non-finite z");
    for (const auto* c : {&p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz})
      if (!std::isfinite((*c)[k]))
        chute::fuzz::broken("accepted a non-finite velocity");
    if (p.type[k] != chute::ParticleType::Mobile && p.type[k] != chute::ParticleType::Bed)
      chute::fuzz::broken("accepted an unknown type");
  }
  return 0;
}
