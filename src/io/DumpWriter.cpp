// One ITEM: TIMESTEP frame per call, appended, rows in id order.
#include "io/DumpWriter.hpp"
#include "io/WriteFailure.hpp"

#include <algorithm>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "model/Units.hpp"

namespace chute {

DumpWriter::DumpWriter(const std::string& path) : path_(path), out_(path, std::ios::app) {
  if (!out_)
    throw std::runtime_error("cannot open dump file " + path);
}

void DumpWriter::write(std::int64_t step, const ParticleStore& p, const PeriodicBox& box) {
  double zlo = 0, zhi = 1;
  if (p.size()) {
    auto [lo, hi] = std::minmax_element(p.z.begin(), p.z.end());
    zlo = *lo - kRadius;
    zhi = *hi + kRadius;
  }
  std::vector<std::size_t> byId(p.size());
  for (std::size_t k = 0; k < p.size(); ++k)
    byId[k] = k;
  std::sort(byId.begin(), byId.end(), [&](auto a, auto b) { return p.id[a] < p.id[b]; });
  std::string buf;
  buf.reserve(p.size() * 160);
  fmt::format_to(std::back_inserter(buf),
                 "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS pp pp fm\n"
                 "0 {:.10g}\n0 {:.10g}\n{:.10g} {:.10g}\n"
                 "ITEM: ATOMS id type x y z vx vy vz wx wy wz radius\n",
                 step, p.size(), box.lx, box.ly, zlo, zhi);
  for (std::size_t k : byId)
    fmt::format_to(std::back_inserter(buf),
                   "{} {} {:.9g} {:.9g} {:.9g} {:.7g} {:.7g} {:.7g} {:.7g} {:.7g} {:.7g} {}\n",
                   p.id[k], static_cast<int>(p.type[k]), box.foldX(p.x[k]), box.foldY(p.y[k]),
                   p.z[k], p.vx[k], p.vy[k], p.vz[k], p.wx[k], p.wy[k], p.wz[k], kRadius);
  out_ << buf;
  out_.flush();
  if (!out_)
    throwWriteFailure(path_);
}

} // namespace chute
