// Fuzz target: SnapshotReader (src/io/SnapshotReader), the particle dump (dump.lammpstrj) and
// contact dump (dump.contacts) that `chute analyze` reads, paired by time step. The input is
// the particle dump, a line "%%contacts", then the contact dump (without that line, the input
// is both). A std::exception is the expected answer to bad input; every snapshot returned must
// hold contacts between spheres of its frame and positions folded into its box.
#include <cmath>
#include <exception>
#include <string>

#include "FuzzSupport.hpp"
#include "io/SnapshotReader.hpp"

namespace {
constexpr std::string_view kContactsMarker = "%%contacts\n";
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const chute::fuzz::ScratchFile particles("dump.lammpstrj"), contacts("dump.contacts");
  const std::string_view input = chute::fuzz::bytesOf(data, size);
  const std::size_t marker = input.find(kContactsMarker);
  if (marker == std::string_view::npos) {
    particles.write(input);
    contacts.write(input);
  } else {
    particles.write(input.substr(0, marker));
    contacts.write(input.substr(marker + kContactsMarker.size()));
  }
  try {
    chute::SnapshotReader reader(particles.path(), contacts.path(), chute::SnapshotMeta{});
    chute::Snapshot s;
    while (reader.next(s)) {
      const std::size_t n = s.id.size();
      for (std::size_t k = 0; k < n; ++k)
        if (!(s.x[k] >= 0 && s.x[k] < s.box.lx && s.y[k] >= 0 && s.y[k] < s.box.ly) ||
            !std::isfinite(s.z[k]))
          chute::fuzz::broken("a snapshot position outside the periodic box");
      for (std::size_t k = 0; k < s.contacts.size(); ++k) {
        const auto& c = s.contacts[k];
        if (c.a >= n || c.b >= n || c.a >= c.b)
          chute::fuzz::broken("a snapshot contact names a missing sphere");
        if (k > 0 && !(s.contacts[k - 1].a < c.a ||
                       (s.contacts[k - 1].a == c.a && s.contacts[k - 1].b < c.b)))
          chute::fuzz::broken("snapshot contacts out of order or repeated");
      }
    }
  } catch (const std::exception&) {
  }
  return 0;
}
