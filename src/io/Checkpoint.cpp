// Binary checkpoint format, version 4 (little-endian, as written by x86-64):
//   "CHUTECK4" | u64 payload bytes | payload | u64 FNV-1a hash of the payload
// Version 2 added the analysis state at the end of the payload; version 3 the drifts across the
// averages in the protocol state's rows; version 4 holds the protocol state in binary records
// (protocol/TiltProtocolState.hpp) instead of hex text, and each pair's force of the last step
// (so that a state analysed before it steps sees its contacts). Each bump makes an older chute
// refuse the file by its version, not as corrupt. Files of versions 1 to 3 still load.
#include "io/Checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "io/AtomicFile.hpp"
#include "io/BinaryArchive.hpp"
#include "model/Units.hpp"

namespace chute {

namespace {
constexpr char kMagic[8] = {'C', 'H', 'U', 'T', 'E', 'C', 'K', '4'};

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

// Bytes a particle and a pair take in the payload: the counts are checked against what is left
// before any column is reserved.
constexpr std::uint64_t kParticleBytes =
    16 * sizeof(double) + sizeof(std::int32_t) + sizeof(ParticleType) + 3 * sizeof(double);
constexpr std::uint64_t kPairBytes = 2 * sizeof(std::uint32_t) + 5 * sizeof(double);

// What a Simulation may be built from: ids unique and in range, types known, the inverse mass
// of the type, every number finite, pairs i < j within the store and unrepeated, flags 0 or 1.
void checkState(const SimulationState& s, const std::string& path) {
  auto bad = [&](const std::string& what) {
    throw std::runtime_error(fmt::format("{}: corrupt checkpoint: {}", path, what));
  };
  const ParticleStore& p = s.particles;
  const std::size_t n = p.size();
  for (std::size_t k = 0; k < n; ++k) {
    const auto t = static_cast<int>(p.type[k]);
    if (t != 1 && t != 2)
      bad(fmt::format("slot {} has type {}, expected 1 (mobile) or 2 (frozen bed)", k, t));
    const double invMass = p.type[k] == ParticleType::Mobile ? 1.0 / kMass : 0.0;
    if (p.invMass[k] != invMass)
      bad(fmt::format("slot {} of type {} has inverse mass {}, expected {}", k, t, p.invMass[k],
                      invMass));
    if (p.id[k] < 1)
      bad(fmt::format("slot {} has id {}, expected 1 to {}", k, p.id[k], INT32_MAX));
  }
  static constexpr const char* names[] = {"x",  "y",  "z",  "vx", "vy", "vz", "wx", "wy",
                                          "wz", "fx", "fy", "fz", "tx", "ty", "tz", "invMass"};
  int c = 0;
  eachColumn(p, [&](const auto& col) {
    for (std::size_t k = 0; k < n; ++k)
      if (!std::isfinite(col[k]))
        bad(fmt::format("slot {} has {} = {}, expected a finite number", k, names[c], col[k]));
    ++c;
  });
  for (const auto& [col, name] :
       {std::pair{&s.x0, "x0"}, std::pair{&s.y0, "y0"}, std::pair{&s.z0, "z0"}})
    for (std::size_t k = 0; k < n; ++k)
      if (!std::isfinite((*col)[k]))
        bad(fmt::format("slot {} has {} = {}, expected a finite number", k, name, (*col)[k]));
  {
    std::vector<std::int32_t> ids(p.id.begin(), p.id.end());
    std::sort(ids.begin(), ids.end());
    if (const auto it = std::adjacent_find(ids.begin(), ids.end()); it != ids.end())
      bad(fmt::format("atom id {} is repeated", *it));
  }
  const std::size_t pairs = s.list.i.size();
  std::vector<std::uint64_t> keys(pairs);
  for (std::size_t k = 0; k < pairs; ++k) {
    const std::uint32_t i = s.list.i[k], j = s.list.j[k];
    if (!(i < j && j < n))
      bad(fmt::format("pair {} joins slots {} and {}, expected i < j < {}", k, i, j, n));
    keys[k] = std::uint64_t{i} << 32 | j;
    const ContactHistory& h = s.history;
    if (!std::isfinite(h.sx[k]) || !std::isfinite(h.sy[k]) || !std::isfinite(h.sz[k]))
      bad(fmt::format("pair {} has a non-finite tangential displacement", k));
    for (const auto* f : {&s.pairFx, &s.pairFy, &s.pairFz, &s.pairTx, &s.pairTy, &s.pairTz})
      if (!f->empty() && !std::isfinite((*f)[k]))
        bad(fmt::format("pair {} has a non-finite force of its last step", k));
    if ((h.touching[k] != 0.0 && h.touching[k] != 1.0) ||
        (h.plastic[k] != 0.0 && h.plastic[k] != 1.0))
      bad(fmt::format("pair {} has flags touching = {}, plastic = {}, expected 0 or 1", k,
                      h.touching[k], h.plastic[k]));
  }
  std::sort(keys.begin(), keys.end());
  if (const auto it = std::adjacent_find(keys.begin(), keys.end()); it != keys.end())
    bad(fmt::format("the pair of slots {} and {} is repeated", *it >> 32, *it & 0xffffffffu));
  if (s.step < 0 || s.rebuilds < 0)
    bad(fmt::format("step {} and rebuild count {}, expected both >= 0", s.step, s.rebuilds));
  if (!(s.thetaDeg >= 0 && s.thetaDeg <= 90))
    bad(fmt::format("tilt {} degrees, expected 0 to 90", s.thetaDeg));
  if (!(s.globalDamping >= 0 && std::isfinite(s.globalDamping)))
    bad(fmt::format("global damping {}, expected a finite number >= 0", s.globalDamping));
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
  for (const auto* h :
       {&s.history.sx, &s.history.sy, &s.history.sz, &s.history.touching, &s.history.plastic})
    w.column(*h);
  const bool pairForces = s.pairFx.size() == s.list.i.size() && !s.list.i.empty();
  w.pod<std::uint8_t>(pairForces ? 1 : 0);
  if (pairForces)
    for (const auto* f : {&s.pairFx, &s.pairFy, &s.pairFz, &s.pairTx, &s.pairTy, &s.pairTz})
      w.column(*f);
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
  if (version < '1' || version > '4')
    throw std::runtime_error(
        fmt::format("{}: checkpoint format version byte 0x{:02x}, this chute reads versions 1 to 4",
                    path, static_cast<unsigned char>(version)));
  std::uint64_t n = 0, hash = 0;
  std::memcpy(&n, file.data() + 8, sizeof n);
  if (n != file.size() - 24) // file.size() >= 24, checked above
    throw std::runtime_error(fmt::format("{}: truncated checkpoint: {} bytes, expected {}", path,
                                         file.size(), 8 + 8 + n + 8));
  const std::string payload = file.substr(16, n);
  std::memcpy(&hash, file.data() + 16 + n, sizeof hash);
  if (hash != fnv1a(payload))
    throw std::runtime_error(fmt::format("{}: corrupt checkpoint: checksum mismatch", path));

  BinaryReader r(payload, path);
  Checkpoint c;
  c.configToml = r.text();
  // Settings added after checkpoints were first written, with the value a checkpoint from before
  // each ran with (cells along the Morton curve; m_eff = m against the bed; no widening of the
  // stationarity fit; the trend test): its settings say so, so that it goes on bit for bit under
  // the newer defaults.
  for (const auto& [key, before] :
       {std::pair{"cell_order", "\"morton\""}, std::pair{"bed_damping_mass", "\"mobile\""},
        std::pair{"steady_max_blocks", "0"}, std::pair{"steady_test", "\"trend\""}})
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
  if (particles > r.remaining() / kParticleBytes || particles > UINT32_MAX)
    throw std::runtime_error(fmt::format(
        "{}: corrupt checkpoint: {} particles, expected at most {} in the {} bytes left", path,
        particles, std::min<std::uint64_t>(r.remaining() / kParticleBytes, UINT32_MAX),
        r.remaining()));
  eachColumn(s.particles, [&](auto& col) { r.column(col, particles); });
  r.column(s.particles.id, particles);
  r.column(s.particles.type, particles);
  r.column(s.x0, particles);
  r.column(s.y0, particles);
  r.column(s.z0, particles);
  const auto pairs = r.pod<std::uint64_t>();
  if (pairs > r.remaining() / kPairBytes || pairs > UINT32_MAX)
    throw std::runtime_error(fmt::format(
        "{}: corrupt checkpoint: {} pairs, expected at most {} in the {} bytes left", path, pairs,
        std::min<std::uint64_t>(r.remaining() / kPairBytes, UINT32_MAX), r.remaining()));
  r.column(s.list.i, pairs);
  r.column(s.list.j, pairs);
  for (auto* h :
       {&s.history.sx, &s.history.sy, &s.history.sz, &s.history.touching, &s.history.plastic})
    r.column(*h, pairs);
  if (version >= '4') {
    const auto pairForces = r.pod<std::uint8_t>();
    if (pairForces > 1)
      throw std::runtime_error(fmt::format(
          "{}: corrupt checkpoint: pair-force flag {}, expected 0 or 1", path, pairForces));
    if (pairForces)
      for (auto* f : {&s.pairFx, &s.pairFy, &s.pairFz, &s.pairTx, &s.pairTy, &s.pairTz})
        r.column(*f, pairs);
  }
  if (version >= '2')
    c.analysisState = r.text();
  if (!r.done())
    throw std::runtime_error(fmt::format("{}: corrupt checkpoint: trailing bytes", path));
  checkState(s, path);
  return c;
}

bool isCheckpointFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[7] = {};
  in.read(head, sizeof head);
  return in && std::memcmp(head, kMagic, sizeof head) == 0;
}

} // namespace chute
