// Strict parsers of the two dump formats; a frame is used only when it was read completely.
#include "io/SnapshotReader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <numeric>
#include <stdexcept>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "io/ContactDumpWriter.hpp"
#include "model/Units.hpp"

namespace chute {

namespace {
constexpr std::string_view kAtomsHeader = "ITEM: ATOMS id type x y z vx vy vz wx wy wz radius";

// Whitespace-separated fields of one line.
std::vector<std::string_view> split(const std::string& s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r'))
      ++i;
    const std::size_t j = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\r')
      ++i;
    if (i > j)
      out.emplace_back(s.data() + j, i - j);
  }
  return out;
}

template <class T> bool parse(std::string_view t, T& v) {
  auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if constexpr (std::is_floating_point_v<T>)
    return ec == std::errc() && p == t.data() + t.size() && std::isfinite(v);
  else
    return ec == std::errc() && p == t.data() + t.size();
}

std::string trimmed(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  const auto e = s.find_last_not_of(" \t\r");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

// The shortest lines of the two formats: 12 (atoms) or 15 (contacts) one-character fields with
// their separators and the newline. A count the rest of the file cannot hold is refused before
// anything is reserved for it.
constexpr std::uintmax_t kMinAtomLineBytes = 24;
constexpr std::uintmax_t kMinContactLineBytes = 30;
// Box sides beyond 2^21 d do not fit the cell list (21 bits a direction in its Morton codes).
constexpr double kMaxBoxSide = 2097152.0;
// Periodic coordinates outside the box are wrapped, as LAMMPS does, up to its image-flag range.
constexpr double kMaxImages = 512;

struct FrameHeader {
  std::int64_t step = 0;
  long long count = 0;
  PeriodicBox box;
  double xlo = 0, ylo = 0, zlo = 0, zhi = 0;
};

// The part of a frame both formats share: step, count, box. False at a clean end of file.
bool readHeader(DumpLines& in, const char* countItem, std::uintmax_t minLineBytes, FrameHeader& h) {
  std::string line;
  if (!in.next(line))
    return false;
  auto expect = [&](const std::string& want) {
    if (trimmed(line) != want)
      in.fail(fmt::format("expected '{}', found '{}'", want, trimmed(line)));
  };
  auto more = [&](const char* what) {
    if (!in.next(line))
      in.fail(fmt::format("file ends inside a frame header (expected {})", what));
  };
  expect("ITEM: TIMESTEP");
  more("the time step");
  if (!parse(trimmed(line), h.step) || h.step < 0)
    in.fail(fmt::format("expected a time step >= 0, found '{}'", trimmed(line)));
  more(countItem);
  expect(std::string("ITEM: ") + countItem);
  more("a count");
  if (!parse(trimmed(line), h.count) || h.count < 0)
    in.fail(fmt::format("expected a count, found '{}'", trimmed(line)));
  if (h.count > INT32_MAX)
    in.fail(fmt::format("count {}: expected at most {}", h.count, INT32_MAX));
  const std::uintmax_t room = in.bytesLeft() / minLineBytes;
  if (static_cast<std::uintmax_t>(h.count) > room)
    in.fail(fmt::format("count {}: the {} bytes left in the file hold at most {} lines of the "
                        "frame",
                        h.count, in.bytesLeft(), room));
  more("ITEM: BOX BOUNDS");
  if (trimmed(line).rfind("ITEM: BOX BOUNDS", 0) != 0)
    in.fail(fmt::format("expected 'ITEM: BOX BOUNDS', found '{}'", trimmed(line)));
  double lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    more("box bounds");
    const auto f = split(line);
    if (f.size() != 2 || !parse(f[0], lo[a]) || !parse(f[1], hi[a]) || !(hi[a] > lo[a]))
      in.fail("expected two box bounds 'lo hi' with hi > lo");
    if (a < 2 && hi[a] - lo[a] > kMaxBoxSide)
      in.fail(fmt::format("box side {} d: expected at most {} d", hi[a] - lo[a], kMaxBoxSide));
  }
  h.box.lx = hi[0] - lo[0];
  h.box.ly = hi[1] - lo[1];
  h.xlo = lo[0];
  h.ylo = lo[1];
  h.zlo = lo[2];
  h.zhi = hi[2];
  return true;
}

// A periodic coordinate, relative to the box's lower bound, folded into [0, L); false when it
// lies more than kMaxImages box lengths outside.
bool wrap(double v, double l, double& out) {
  const double images = std::floor(v / l);
  if (!(images >= -kMaxImages && images < kMaxImages))
    return false;
  out = PeriodicBox{l, l}.foldX(v);
  return true;
}
} // namespace

DumpLines::DumpLines(const std::string& path) : path_(path), in_(path) {
  if (!in_)
    throw std::runtime_error(fmt::format("{}: cannot open", path));
  std::error_code ec;
  bytes_ = std::filesystem::file_size(path, ec);
  if (ec)
    throw std::runtime_error(fmt::format("{}: cannot read its size", path));
}

bool DumpLines::next(std::string& line) {
  if (!std::getline(in_, line))
    return false;
  ++line_;
  read_ += line.size() + 1;
  return true;
}

std::uintmax_t DumpLines::bytesLeft() {
  // Measured again: a dump that a running simulation appends to grows while it is read.
  std::error_code ec;
  if (const auto now = std::filesystem::file_size(path_, ec); !ec)
    bytes_ = now;
  return read_ < bytes_ ? bytes_ - read_ : 0;
}

void DumpLines::fail(const std::string& what) const {
  throw std::runtime_error(fmt::format("{}:{}: {}", path_, line_, what));
}

SnapshotReader::SnapshotReader(const std::string& particlePath, const std::string& contactPath,
                               const SnapshotMeta& meta)
    : meta_(meta), particles_(particlePath), contacts_(contactPath) {}

bool SnapshotReader::readParticleFrame(Snapshot& s) {
  FrameHeader h;
  if (!readHeader(particles_, "NUMBER OF ATOMS", kMinAtomLineBytes, h))
    return false;
  s.step = h.step;
  s.box = h.box;
  const long long n = h.count;
  std::string line;
  if (!particles_.next(line) || trimmed(line) != kAtomsHeader)
    particles_.fail(fmt::format("expected '{}'", kAtomsHeader));
  s.id.clear();
  s.type.clear();
  for (auto* c : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.wx, &s.wy, &s.wz})
    c->clear();
  const auto count = static_cast<std::size_t>(n);
  s.id.reserve(count);
  s.type.reserve(count);
  for (auto* c : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.wx, &s.wy, &s.wz})
    c->reserve(count);
  std::vector<int> lines; // of each atom, for the messages on repeated ids
  lines.reserve(count);
  bool sorted = true;
  for (long long k = 0; k < n; ++k) {
    if (!particles_.next(line))
      particles_.fail(
          fmt::format("file ends inside the frame of step {} ({} of {} atoms read)", s.step, k, n));
    const auto f = split(line);
    std::int32_t id = 0;
    int type = 0;
    double v[10];
    bool ok = f.size() == 12 && parse(f[0], id) && parse(f[1], type) && (type == 1 || type == 2);
    for (int c = 0; ok && c < 10; ++c)
      ok = parse(f[static_cast<std::size_t>(c + 2)], v[c]);
    if (!ok)
      particles_.fail("expected 'id type x y z vx vy vz wx wy wz radius' (finite numbers) with "
                      "type 1 or 2");
    if (id < 1)
      particles_.fail(fmt::format("atom id {}: expected 1 to {}", id, INT32_MAX));
    if (v[9] != kRadius)
      particles_.fail(fmt::format("atom {} has radius {}: chute models monodisperse spheres of "
                                  "radius {}",
                                  id, v[9], kRadius));
    if (type == 1 && !(v[2] >= h.zlo && v[2] <= h.zhi))
      particles_.fail(fmt::format("mobile atom {} has z = {}: expected zlo {} <= z <= zhi {}", id,
                                  v[2], h.zlo, h.zhi));
    double x = 0, y = 0;
    if (!wrap(v[0] - h.xlo, s.box.lx, x) || !wrap(v[1] - h.ylo, s.box.ly, y))
      particles_.fail(fmt::format("atom {} lies more than {} periodic box lengths outside the box",
                                  id, kMaxImages));
    sorted = sorted && (s.id.empty() || id > s.id.back());
    s.id.push_back(id);
    s.type.push_back(type == 1 ? ParticleType::Mobile : ParticleType::Bed);
    s.x.push_back(x);
    s.y.push_back(y);
    s.z.push_back(v[2]);
    s.vx.push_back(v[3]);
    s.vy.push_back(v[4]);
    s.vz.push_back(v[5]);
    s.wx.push_back(v[6]);
    s.wy.push_back(v[7]);
    s.wz.push_back(v[8]);
    lines.push_back(particles_.line());
  }
  if (sorted)
    return true;
  // DumpWriter writes in id order; a file from elsewhere may not.
  std::vector<std::size_t> order(s.id.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](auto a, auto b) {
    return s.id[a] != s.id[b] ? s.id[a] < s.id[b] : lines[a] < lines[b];
  });
  auto apply = [&](auto& col) {
    auto copy = col;
    for (std::size_t k = 0; k < order.size(); ++k)
      col[k] = copy[order[k]];
  };
  apply(s.id);
  apply(s.type);
  apply(lines);
  for (auto* c : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.wx, &s.wy, &s.wz})
    apply(*c);
  if (const auto it = std::adjacent_find(s.id.begin(), s.id.end()); it != s.id.end()) {
    const auto k = static_cast<std::size_t>(it - s.id.begin());
    throw std::runtime_error(fmt::format("{}:{}: atom id {} is repeated (first on line {})",
                                         particles_.path(), lines[k + 1], *it, lines[k]));
  }
  return true;
}

bool SnapshotReader::next(Snapshot& s) {
  FrameHeader h;
  if (!readHeader(contacts_, "NUMBER OF ENTRIES", kMinContactLineBytes, h))
    return false;
  const std::int64_t step = h.step;
  const long long n = h.count;
  std::string line;
  const std::string header = std::string("ITEM: ENTRIES ") + ContactDumpWriter::columns();
  if (!contacts_.next(line) || trimmed(line) != header)
    contacts_.fail(fmt::format("expected '{}'", header));
  struct Row {
    std::int32_t id1, id2;
    double v[12];
    int plastic;
    int line;
  };
  std::vector<Row> rows(static_cast<std::size_t>(n)); // n is bounded by the bytes left
  for (long long k = 0; k < n; ++k) {
    if (!contacts_.next(line))
      contacts_.fail(fmt::format("file ends inside the frame of step {} ({} of {} contacts read)",
                                 step, k, n));
    const auto f = split(line);
    Row& r = rows[static_cast<std::size_t>(k)];
    bool ok = f.size() == 15 && parse(f[0], r.id1) && parse(f[1], r.id2) && r.id1 < r.id2;
    for (int c = 0; ok && c < 12; ++c)
      ok = parse(f[static_cast<std::size_t>(c + 2)], r.v[c]);
    ok = ok && parse(f[14], r.plastic) && (r.plastic == 0 || r.plastic == 1);
    if (!ok)
      contacts_.fail(fmt::format("expected '{}' (finite numbers) with id1 < id2 and plastic 0 or 1",
                                 ContactDumpWriter::columns()));
    r.line = contacts_.line();
  }
  // Each pair once: in pair order (which is the order of the contacts' slots, below), a repeat
  // sits next to its first.
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    return a.id1 != b.id1 ? a.id1 < b.id1 : a.id2 != b.id2 ? a.id2 < b.id2 : a.line < b.line;
  });
  for (std::size_t k = 1; k < rows.size(); ++k)
    if (rows[k].id1 == rows[k - 1].id1 && rows[k].id2 == rows[k - 1].id2)
      throw std::runtime_error(fmt::format("{}:{}: the contact of atoms {} and {} is repeated "
                                           "(first on line {})",
                                           contacts_.path(), rows[k].line, rows[k].id1, rows[k].id2,
                                           rows[k - 1].line));

  // The particle frame of the same step; earlier particle frames have no contacts: skip them.
  do {
    if (!readParticleFrame(s))
      throw std::runtime_error(fmt::format("{}: ends before the frame of step {} that {} needs",
                                           particles_.path(), step, contacts_.path()));
    if (s.step > step)
      throw std::runtime_error(fmt::format("{}: has no frame of step {} (contact frame at {}:{})",
                                           particles_.path(), step, contacts_.path(),
                                           contacts_.line()));
  } while (s.step < step);

  s.time = static_cast<double>(s.step) * meta_.dt;
  s.thetaDeg = meta_.thetaDeg;
  s.mu = meta_.mu;
  s.gravity = meta_.gravity;
  s.contacts.clear();
  s.contacts.reserve(rows.size());
  auto indexOf = [&](std::int32_t id, int atLine) {
    const auto it = std::lower_bound(s.id.begin(), s.id.end(), id);
    if (it == s.id.end() || *it != id)
      throw std::runtime_error(fmt::format("{}:{}: contact names atom {}, which is not in the "
                                           "frame of step {} of {}",
                                           contacts_.path(), atLine, id, step, particles_.path()));
    return static_cast<std::uint32_t>(it - s.id.begin());
  };
  for (const Row& r : rows) {
    SnapshotContact c;
    c.a = indexOf(r.id1, r.line);
    c.b = indexOf(r.id2, r.line);
    c.bx = r.v[0];
    c.by = r.v[1];
    c.bz = r.v[2];
    c.fnx = r.v[3];
    c.fny = r.v[4];
    c.fnz = r.v[5];
    c.ftx = r.v[6];
    c.fty = r.v[7];
    c.ftz = r.v[8];
    c.overlap = r.v[11];
    c.plastic = r.plastic == 1;
    s.contacts.push_back(c);
  }
  std::sort(s.contacts.begin(), s.contacts.end(),
            [](const auto& u, const auto& v) { return u.a != v.a ? u.a < v.a : u.b < v.b; });
  return true;
}

} // namespace chute
