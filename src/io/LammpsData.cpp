// Reader and writer of LAMMPS atom_style sphere data files.
#include "io/LammpsData.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <fmt/format.h>

#include "io/AtomicFile.hpp"
#include "model/Units.hpp"

namespace chute {

namespace {
// A periodic coordinate may lie outside the box (LAMMPS remaps it); as in LAMMPS, whose image
// flags hold 10 bits, by at most 512 box lengths.
constexpr double kMaxImages = 512;
// The shortest Atoms line: 7 one-character fields, 6 separators and the newline.
constexpr std::uintmax_t kMinAtomLineBytes = 14;
// Box sides beyond 2^21 d do not fit the cell list (21 bits a direction in its Morton codes).
constexpr double kMaxBoxSide = 2097152.0;

struct Reader {
  std::string path;
  std::ifstream in;
  int line = 0;
  std::string comment; // the comment of the last line next() returned, '#' excluded
  [[noreturn]] void fail(const std::string& what) const { failAt(line, what); }
  [[noreturn]] void failAt(int at, const std::string& what) const {
    throw std::runtime_error(fmt::format("{}:{}: {}", path, at, what));
  }
  bool next(std::string& s) {
    while (std::getline(in, s)) {
      ++line;
      const auto hash = s.find('#');
      comment.clear();
      if (hash != std::string::npos) {
        comment = s.substr(hash + 1);
        s.erase(hash);
      }
      if (s.find_first_not_of(" \t\r") != std::string::npos)
        return true;
    }
    return false;
  }
};

bool isSectionHeader(const std::string& s) {
  static const char* names[] = {"Atoms", "Velocities", "Masses", "Pair Coeffs", "Bonds"};
  for (const char* n : names)
    if (s.find(n) != std::string::npos &&
        std::isalpha(static_cast<unsigned char>(s[s.find_first_not_of(" \t")])))
      return true;
  return false;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos)
    return {};
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

// "<lo> <hi> xlo xhi": finite bounds, lo < hi, and a side the cell list can hold.
void readBounds(Reader& r, const std::string& s, const char* axis, double& lo, double& hi) {
  if (!std::isnan(lo))
    r.fail(fmt::format("a second '{0}lo {0}hi' line", axis));
  std::istringstream ls(s);
  if (!(ls >> lo >> hi) || !std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo))
    r.fail(fmt::format("expected '<{0}lo> <{0}hi> {0}lo {0}hi' with finite {0}lo < {0}hi", axis));
  if (hi - lo > kMaxBoxSide)
    r.fail(fmt::format("box side {} = {} d, expected at most {} d", axis, hi - lo, kMaxBoxSide));
}

// x - lo folded into [0, L), refused more than kMaxImages box lengths out.
double wrapped(const Reader& r, long long id, const char* axis, double v, double lo, double l) {
  const double images = std::floor((v - lo) / l);
  if (!(images >= -kMaxImages && images < kMaxImages))
    r.fail(fmt::format("atom {} has {} = {}, more than {} periodic box lengths outside the box", id,
                       axis, v, kMaxImages));
  const PeriodicBox box{l, l};
  return box.foldX(v - lo);
}
} // namespace

LammpsState readLammpsData(const std::string& path) {
  Reader r{path, std::ifstream(path), 0, {}};
  if (!r.in)
    throw std::runtime_error(fmt::format("{}: cannot open LAMMPS data file", path));
  std::error_code ec;
  const std::uintmax_t fileBytes = std::filesystem::file_size(path, ec);
  if (ec)
    throw std::runtime_error(fmt::format("{}: cannot read the size of the LAMMPS data file", path));
  std::string s;
  if (!std::getline(r.in, s))
    r.fail("empty file, expected a LAMMPS data file");
  ++r.line;
  long long natoms = -1;
  double xlo = NAN, xhi = NAN, ylo = NAN, yhi = NAN, zlo = NAN, zhi = NAN;
  bool inSection = false;
  // Header: counts and box, up to the first section keyword.
  while (r.next(s)) {
    std::istringstream ls(s);
    if (s.find("atoms") != std::string::npos && !(s.find("atom types") != std::string::npos)) {
      if (natoms >= 0)
        r.fail("a second '<count> atoms' line");
      if (!(ls >> natoms) || natoms < 0)
        r.fail("expected '<count> atoms'");
      // Each atom needs a line of its own: a count the file cannot hold is refused before
      // anything is reserved for it.
      if (natoms > INT32_MAX)
        r.fail(
            fmt::format("{} atoms: expected at most {} (atom ids are 32-bit)", natoms, INT32_MAX));
      const std::uintmax_t room = (fileBytes + 1) / kMinAtomLineBytes;
      if (static_cast<std::uintmax_t>(natoms) > room)
        r.fail(fmt::format("{} atoms: the file of {} bytes holds at most {} Atoms lines", natoms,
                           fileBytes, room));
    } else if (s.find("xlo xhi") != std::string::npos) {
      readBounds(r, s, "x", xlo, xhi);
    } else if (s.find("ylo yhi") != std::string::npos) {
      readBounds(r, s, "y", ylo, yhi);
    } else if (s.find("zlo zhi") != std::string::npos) {
      readBounds(r, s, "z", zlo, zhi);
    } else if (s.find("xy xz yz") != std::string::npos) {
      r.fail("triclinic boxes are not supported");
    } else if (isSectionHeader(s)) {
      inSection = true;
      break;
    }
  }
  if (natoms < 0)
    r.fail("no '<count> atoms' line in the header");
  if (std::isnan(xlo) || std::isnan(ylo) || std::isnan(zlo))
    r.fail("header lacks 'xlo xhi', 'ylo yhi' or 'zlo zhi'");
  if (!inSection)
    r.fail("no Atoms section");

  LammpsState st;
  st.box.lx = xhi - xlo;
  st.box.ly = yhi - ylo;
  std::map<long long, std::size_t> slotOf;
  struct Velocity {
    long long id;
    std::array<double, 6> v;
    int line;
  };
  std::vector<Velocity> vel;
  std::map<long long, int> velocityLine; // id -> line of its velocity
  bool haveAtoms = false, haveVelocities = false;
  do {
    const std::string section = trim(s);
    if (section.rfind("Atoms", 0) == 0) {
      if (haveAtoms)
        r.fail("a second Atoms section");
      // The comment names the atom style (LAMMPS's write_data writes 'Atoms # sphere').
      std::string style;
      std::istringstream(r.comment) >> style;
      if (section != "Atoms" || (!style.empty() && style != "sphere"))
        r.fail(fmt::format("expected 'Atoms' or 'Atoms # sphere' (atom_style sphere), found '{}'",
                           trim(s + (r.comment.empty() ? "" : "#" + r.comment))));
      st.particles.reserve(static_cast<std::size_t>(natoms));
      for (long long a = 0; a < natoms; ++a) {
        if (!r.next(s))
          r.fail(fmt::format("file ends after {} of {} atoms", a, natoms));
        std::istringstream ls(s);
        long long id, type;
        double diam, dens, x, y, z;
        if (!(ls >> id >> type >> diam >> dens >> x >> y >> z))
          r.fail("expected 'id type diameter density x y z' (finite numbers, atom_style sphere)");
        if (id < 1 || id > INT32_MAX)
          r.fail(fmt::format("atom id {}: expected 1 to {}", id, INT32_MAX));
        if (slotOf.count(id))
          r.fail(fmt::format("atom id {} is repeated", id));
        if (type != 1 && type != 2)
          r.fail(
              fmt::format("atom {} has type {}: expected 1 (mobile) or 2 (frozen bed)", id, type));
        if (!std::isfinite(diam) || std::fabs(diam - kDiameter) > 1e-9)
          r.fail(fmt::format("atom {} has diameter {}: chute models monodisperse spheres of d = 1",
                             id, diam));
        const double mass = dens * kSphereVolume;
        // The bed's mass matters too: with bed_damping_mass = half it is m in the law.
        if (!std::isfinite(mass) || std::fabs(mass - kMass) > 1e-9)
          r.fail(fmt::format("atom {} has mass {}: expected density 6/pi (m = 1)", id, mass));
        if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
          r.fail(fmt::format("atom {} has a non-finite position", id));
        // The box is open in z: a mobile sphere must start inside it (LAMMPS would lose it).
        if (type == 1 && !(z >= zlo && z <= zhi))
          r.fail(fmt::format("mobile atom {} has z = {}: expected zlo {} <= z <= zhi {}", id, z,
                             zlo, zhi));
        const double px = wrapped(r, id, "x", x, xlo, st.box.lx);
        const double py = wrapped(r, id, "y", y, ylo, st.box.ly);
        slotOf[id] = st.particles.size();
        st.particles.add(static_cast<std::int32_t>(id),
                         type == 1 ? ParticleType::Mobile : ParticleType::Bed, px, py, z);
      }
      haveAtoms = true;
    } else if (section.rfind("Velocities", 0) == 0) {
      if (haveVelocities)
        r.fail("a second Velocities section");
      haveVelocities = true;
      vel.reserve(static_cast<std::size_t>(natoms));
      for (long long a = 0; a < natoms; ++a) {
        if (!r.next(s))
          r.fail(fmt::format("file ends after {} of {} velocities", a, natoms));
        std::istringstream ls(s);
        Velocity v{0, {}, r.line};
        auto& w = v.v;
        if (!(ls >> v.id >> w[0] >> w[1] >> w[2] >> w[3] >> w[4] >> w[5]))
          r.fail("expected 'id vx vy vz wx wy wz' (finite numbers, atom_style sphere)");
        if (v.id < 1 || v.id > INT32_MAX)
          r.fail(fmt::format("atom id {}: expected 1 to {}", v.id, INT32_MAX));
        if (const auto it = velocityLine.find(v.id); it != velocityLine.end())
          r.fail(fmt::format("atom {} has a second velocity (the first on line {})", v.id,
                             it->second));
        velocityLine[v.id] = r.line;
        for (double c : w)
          if (!std::isfinite(c))
            r.fail(fmt::format("atom {} has a non-finite velocity", v.id));
        if (haveAtoms && !slotOf.count(v.id))
          r.fail(fmt::format("Velocities names atom {} that is not in Atoms", v.id));
        vel.push_back(v);
      }
    } else {
      // Sections chute has no use for (Masses, Pair Coeffs, ...): skip to the next keyword.
      bool found = false;
      while (r.next(s))
        if (isSectionHeader(s)) {
          found = true;
          break;
        }
      if (!found)
        break;
      continue;
    }
    if (!r.next(s))
      break;
    if (!isSectionHeader(s))
      r.fail("expected a section keyword (Atoms, Velocities) or the end of the file");
  } while (true);
  if (!haveAtoms)
    r.fail("no Atoms section");
  for (const Velocity& v : vel) {
    auto it = slotOf.find(v.id);
    if (it == slotOf.end())
      r.failAt(v.line, fmt::format("Velocities names atom {} that is not in Atoms", v.id));
    auto& p = st.particles;
    const std::size_t k = it->second;
    if (!p.isMobile(k))
      continue; // the bed is frozen whatever the file says
    p.vx[k] = v.v[0], p.vy[k] = v.v[1], p.vz[k] = v.v[2];
    p.wx[k] = v.v[3], p.wy[k] = v.v[4], p.wz[k] = v.v[5];
  }
  return st;
}

void writeLammpsData(const std::string& path, const ParticleStore& p, const PeriodicBox& box) {
  double zlo = 0.0, zhi = 1.0;
  if (p.size() > 0) {
    auto [lo, hi] = std::minmax_element(p.z.begin(), p.z.end());
    zlo = *lo - 1.0;
    zhi = *hi + 1.0;
  }
  std::vector<std::size_t> byId(p.size());
  for (std::size_t k = 0; k < p.size(); ++k)
    byId[k] = k;
  std::sort(byId.begin(), byId.end(), [&](auto a, auto b) { return p.id[a] < p.id[b]; });
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "LAMMPS data file written by chute (atom_style sphere; type 1 mobile, 2 frozen bed)\n\n";
    out << p.size() << " atoms\n2 atom types\n\n";
    out << fmt::format("0 {:.17g} xlo xhi\n0 {:.17g} ylo yhi\n{:.17g} {:.17g} zlo zhi\n\n", box.lx,
                       box.ly, zlo, zhi);
    out << "Atoms # sphere\n\n";
    const double density = kMass / kSphereVolume;
    for (std::size_t k : byId)
      out << fmt::format("{} {} {} {:.17g} {:.17g} {:.17g} {:.17g} 0 0 0\n", p.id[k],
                         static_cast<int>(p.type[k]), kDiameter, density, box.foldX(p.x[k]),
                         box.foldY(p.y[k]), p.z[k]);
    out << "\nVelocities\n\n";
    for (std::size_t k : byId)
      out << fmt::format("{} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n", p.id[k], p.vx[k],
                         p.vy[k], p.vz[k], p.wx[k], p.wy[k], p.wz[k]);
  });
}

} // namespace chute
