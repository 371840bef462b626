// Strict parsers of the two dump formats; a frame is used only when it was read completely.
#include "io/SnapshotReader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "io/ContactDumpWriter.hpp"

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

// The part of a frame both formats share: step, count, box. False at a clean end of file.
bool readHeader(DumpLines& in, const char* countItem, std::int64_t& step, long long& count,
                PeriodicBox& box) {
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
  if (!parse(trimmed(line), step))
    in.fail(fmt::format("expected a time step, found '{}'", trimmed(line)));
  more(countItem);
  expect(std::string("ITEM: ") + countItem);
  more("a count");
  if (!parse(trimmed(line), count) || count < 0)
    in.fail(fmt::format("expected a count, found '{}'", trimmed(line)));
  more("ITEM: BOX BOUNDS");
  if (trimmed(line).rfind("ITEM: BOX BOUNDS", 0) != 0)
    in.fail(fmt::format("expected 'ITEM: BOX BOUNDS', found '{}'", trimmed(line)));
  double lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    more("box bounds");
    const auto f = split(line);
    if (f.size() != 2 || !parse(f[0], lo[a]) || !parse(f[1], hi[a]) || !(hi[a] > lo[a]))
      in.fail("expected two box bounds 'lo hi' with hi > lo");
  }
  box.lx = hi[0] - lo[0];
  box.ly = hi[1] - lo[1];
  return true;
}
} // namespace

DumpLines::DumpLines(const std::string& path) : path_(path), in_(path) {
  if (!in_)
    throw std::runtime_error(fmt::format("{}: cannot open", path));
}

bool DumpLines::next(std::string& line) {
  if (!std::getline(in_, line))
    return false;
  ++line_;
  return true;
}

void DumpLines::fail(const std::string& what) const {
  throw std::runtime_error(fmt::format("{}:{}: {}", path_, line_, what));
}

SnapshotReader::SnapshotReader(const std::string& particlePath, const std::string& contactPath,
                               const SnapshotMeta& meta)
    : meta_(meta), particles_(particlePath), contacts_(contactPath) {}

bool SnapshotReader::readParticleFrame(Snapshot& s) {
  long long n = 0;
  if (!readHeader(particles_, "NUMBER OF ATOMS", s.step, n, s.box))
    return false;
  std::string line;
  if (!particles_.next(line) || trimmed(line) != kAtomsHeader)
    particles_.fail(fmt::format("expected '{}'", kAtomsHeader));
  s.id.clear();
  s.type.clear();
  for (auto* c : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.wx, &s.wy, &s.wz})
    c->clear();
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
      particles_.fail("expected 'id type x y z vx vy vz wx wy wz radius' with type 1 or 2");
    s.id.push_back(id);
    s.type.push_back(type == 1 ? ParticleType::Mobile : ParticleType::Bed);
    s.x.push_back(s.box.foldX(v[0]));
    s.y.push_back(s.box.foldY(v[1]));
    s.z.push_back(v[2]);
    s.vx.push_back(v[3]);
    s.vy.push_back(v[4]);
    s.vz.push_back(v[5]);
    s.wx.push_back(v[6]);
    s.wy.push_back(v[7]);
    s.wz.push_back(v[8]);
  }
  // DumpWriter writes in id order; a file from elsewhere may not.
  if (!std::is_sorted(s.id.begin(), s.id.end())) {
    std::vector<std::size_t> order(s.id.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return s.id[a] < s.id[b]; });
    auto apply = [&](auto& col) {
      auto copy = col;
      for (std::size_t k = 0; k < order.size(); ++k)
        col[k] = copy[order[k]];
    };
    apply(s.id);
    apply(s.type);
    for (auto* c : {&s.x, &s.y, &s.z, &s.vx, &s.vy, &s.vz, &s.wx, &s.wy, &s.wz})
      apply(*c);
  }
  if (std::adjacent_find(s.id.begin(), s.id.end()) != s.id.end())
    particles_.fail(fmt::format("frame of step {} repeats an atom id", s.step));
  return true;
}

bool SnapshotReader::next(Snapshot& s) {
  std::int64_t step = 0;
  long long n = 0;
  PeriodicBox box;
  if (!readHeader(contacts_, "NUMBER OF ENTRIES", step, n, box))
    return false;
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
  std::vector<Row> rows(static_cast<std::size_t>(n));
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
      contacts_.fail(fmt::format("expected '{}' with id1 < id2 and plastic 0 or 1",
                                 ContactDumpWriter::columns()));
    r.line = contacts_.line();
  }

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
