// One dump-local frame per call, rows in (id1, id2) order.
#include "io/ContactDumpWriter.hpp"
#include "io/WriteFailure.hpp"

#include <algorithm>
#include <iterator>
#include <stdexcept>

#include <fmt/format.h>

#include "model/Units.hpp"

namespace chute {

const char* ContactDumpWriter::columns() {
  return "id1 id2 bx by bz fnx fny fnz ftx fty ftz fn ft overlap plastic";
}

ContactDumpWriter::ContactDumpWriter(const std::string& path)
    : path_(path), out_(path, std::ios::app) {
  if (!out_)
    throw std::runtime_error("cannot open contact dump file " + path);
}

void ContactDumpWriter::write(const Snapshot& s) {
  double zlo = 0, zhi = 1;
  if (s.size()) {
    auto [lo, hi] = std::minmax_element(s.z.begin(), s.z.end());
    zlo = *lo - kRadius;
    zhi = *hi + kRadius;
  }
  std::string buf;
  buf.reserve(s.contacts.size() * 200 + 256);
  fmt::format_to(std::back_inserter(buf),
                 "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ENTRIES\n{}\nITEM: BOX BOUNDS pp pp fm\n"
                 "0 {:.10g}\n0 {:.10g}\n{:.10g} {:.10g}\nITEM: ENTRIES {}\n",
                 s.step, s.contacts.size(), s.box.lx, s.box.ly, zlo, zhi, columns());
  for (const auto& c : s.contacts)
    fmt::format_to(std::back_inserter(buf),
                   "{} {} {:.10g} {:.10g} {:.10g} {:.10g} {:.10g} {:.10g} {:.10g} {:.10g} {:.10g} "
                   "{:.10g} {:.10g} {:.10g} {}\n",
                   s.id[c.a], s.id[c.b], c.bx, c.by, c.bz, c.fnx, c.fny, c.fnz, c.ftx, c.fty, c.ftz,
                   c.normalForce(), c.tangentialForce(), c.overlap, c.plastic ? 1 : 0);
  out_ << buf;
  out_.flush();
  if (!out_)
    throwWriteFailure(path_);
}

} // namespace chute
