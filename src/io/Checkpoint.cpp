// Binary checkpoint format, version 3 (little-endian, as written by x86-64):
//   "CHUTECK3" | u64 payload bytes | payload | u64 FNV-1a hash of the payload
// Version 2 added the analysis state at the end of the payload; version 3 the drifts across the
// averages in the protocol state's rows (so that an older chute refuses the file by its version,
// not as corrupt). Version 1 and 2 files still load.
#include "io/Checkpoint.hpp"

#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "io/AtomicFile.hpp"
#include "io/BinaryArchive.hpp"

namespace chute {

namespace {
constexpr char kMagic[8] = {'C', 'H', 'U', 'T', 'E', 'C', 'K', '3'};

std::uint64_t fnv1a(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : bytes)
    h = (h ^ c) * 1099511628211ULL;
  return h;
}

template <class Store, class F> void eachColumn(Store& p, F&& f) {
  for (auto* c : {&p.x, &p.y, &p.z, &p.vx, &p.vy, &p.vz, &p.wx, &p.wy, &p.wz, &p.fx, &p.fy, &p.fz,
                  &p.tx, &p.ty, &p.tz, &p.invMass})
    f(*c);
}
} // namespace

void writeCheckpoint(const std::string& path, const Checkpoint& c) {
  BinaryWriter w;
  w.text(c.configToml);
  w.text(c.protocolState);
  w.pod(c.thermoBytes);
  w.pod(c.dumpBytes);
  w.pod(c.contactBytes);
  const SimulationState& s = c.state;
  w.pod(s.step);
  w.pod(s.rebuilds);
  w.pod(s.thetaDeg);
  w.pod(s.globalDamping);
  w.pod<std::uint64_t>(s.particles.size());
  eachColumn(s.particles, [&](const auto& col) { w.column(col); });
  w.column(s.particles.id);
  w.column(s.particles.type);
  w.column(s.x0);
  w.column(s.y0);
  w.column(s.z0);
  w.pod<std::uint64_t>(s.list.i.size());
  w.column(s.list.i);
  w.column(s.list.j);
  for (const auto* h : {&s.history.sx, &s.history.sy, &s.history.sz, &s.history.touching,
                        &s.history.plastic})
    w.column(*h);
  w.text(c.analysisState);
  const std::string& payload = w.bytes();
  writeFileAtomically(path, [&](std::ostream& out) {
    out.write(kMagic, sizeof kMagic);
    const std::uint64_t n = payload.size(), hash = fnv1a(payload);
    out.write(reinterpret_cast<const char*>(&n), sizeof n);
    out.write(payload.data(), static_cast<std::streamsize>(payload.size()));
    out.write(reinterpret_cast<const char*>(&hash), sizeof hash);
  });
}

Checkpoint readCheckpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::runtime_error(fmt::format("{}: cannot open checkpoint", path));
  const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (file.size() < sizeof kMagic + 16 || std::memcmp(file.data(), kMagic, 7) != 0)
    throw std::runtime_error(fmt::format("{}: not a chute checkpoint", path));
  const char version = file[7];
  if (version < '1' || version > '3')
    throw std::runtime_error(
        fmt::format("{}: checkpoint format version byte 0x{:02x}, this chute reads versions 1 to 3",
                    path, static_cast<unsigned char>(version)));
  std::uint64_t n = 0, hash = 0;
  std::memcpy(&n, file.data() + 8, sizeof n);
  if (n != file.size() - 24) // file.size() >= 24, checked above
    throw std::runtime_error(fmt::format(
        "{}: truncated checkpoint: {} bytes, expected {}", path, file.size(), 8 + 8 + n + 8));
  const std::string payload = file.substr(16, n);
  std::memcpy(&hash, file.data() + 16 + n, sizeof hash);
  if (hash != fnv1a(payload))
    throw std::runtime_error(fmt::format("{}: corrupt checkpoint: checksum mismatch", path));

  BinaryReader r(payload, path);
  Checkpoint c;
  c.configToml = r.text();
  // Settings added after checkpoints were first written, with the value a checkpoint from before
  // each ran with (cells along the Morton curve; m_eff = m against the bed; no widening of the
  // stationarity fit): its settings say so, so that it goes on bit for bit under the newer
  // defaults.
  for (const auto& [key, before] :
       {std::pair{"cell_order", "\"morton\""}, std::pair{"bed_damping_mass", "\"mobile\""},
        std::pair{"steady_max_blocks", "0"}})
    if (c.configToml.find(fmt::format("\n{} = ", key)) == std::string::npos)
      c.configToml +=
          fmt::format("{} = {}  # from a checkpoint older than the setting\n", key, before);
  c.protocolState = r.text();
  c.thermoBytes = r.pod<std::uint64_t>();
  c.dumpBytes = r.pod<std::uint64_t>();
  c.contactBytes = r.pod<std::uint64_t>();
  SimulationState& s = c.state;
  s.step = r.pod<std::int64_t>();
  s.rebuilds = r.pod<std::int64_t>();
  s.thetaDeg = r.pod<double>();
  s.globalDamping = r.pod<double>();
  const auto particles = r.pod<std::uint64_t>();
  eachColumn(s.particles, [&](auto& col) { r.column(col, particles); });
  r.column(s.particles.id, particles);
  r.column(s.particles.type, particles);
  r.column(s.x0, particles);
  r.column(s.y0, particles);
  r.column(s.z0, particles);
  const auto pairs = r.pod<std::uint64_t>();
  r.column(s.list.i, pairs);
  r.column(s.list.j, pairs);
  for (auto* h : {&s.history.sx, &s.history.sy, &s.history.sz, &s.history.touching,
                  &s.history.plastic})
    r.column(*h, pairs);
  if (version >= '2')
    c.analysisState = r.text();
  if (!r.done())
    throw std::runtime_error(fmt::format("{}: corrupt checkpoint: trailing bytes", path));
  for (std::size_t k = 0; k < pairs; ++k)
    if (s.list.i[k] >= particles || s.list.j[k] >= particles)
      throw std::runtime_error(fmt::format("{}: corrupt checkpoint: pair {} names a missing slot", path, k));
  return c;
}

bool isCheckpointFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[7] = {};
  in.read(head, sizeof head);
  return in && std::memcmp(head, kMagic, sizeof head) == 0;
}

} // namespace chute
