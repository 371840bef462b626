// Reader and writer of LAMMPS atom_style sphere data files.
#include "io/LammpsData.hpp"

#include <algorithm>
#include <array>
#include <cmath>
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
struct Reader {
  std::string path;
  std::ifstream in;
  int line = 0;
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(fmt::format("{}:{}: {}", path, line, what));
  }
  bool next(std::string& s) {
    while (std::getline(in, s)) {
      ++line;
      const auto hash = s.find('#');
      if (hash != std::string::npos)
        s.erase(hash);
      if (s.find_first_not_of(" \t\r") != std::string::npos)
        return true;
    }
    return false;
  }
};

bool isSectionHeader(const std::string& s) {
  static const char* names[] = {"Atoms", "Velocities", "Masses", "Pair Coeffs", "Bonds"};
  for (const char* n : names)
    if (s.find(n) != std::string::npos && std::isalpha(static_cast<unsigned char>(s[s.find_first_not_of(" \t")])))
      return true;
  return false;
}
} // namespace

LammpsState readLammpsData(const std::string& path) {
  Reader r{path, std::ifstream(path)};
  if (!r.in)
    throw std::runtime_error(fmt::format("{}: cannot open LAMMPS data file", path));
  std::string s;
  if (!std::getline(r.in, s))
    r.fail("empty file, expected a LAMMPS data file");
  ++r.line;
  long long natoms = -1;
  double xlo = NAN, xhi = NAN, ylo = NAN, yhi = NAN;
  // Header: counts and box, up to the first section keyword.
  while (r.next(s)) {
    std::istringstream ls(s);
    if (s.find("atoms") != std::string::npos && !(s.find("atom types") != std::string::npos)) {
      if (!(ls >> natoms) || natoms < 0)
        r.fail("expected '<count> atoms'");
    } else if (s.find("xlo xhi") != std::string::npos) {
      if (!(ls >> xlo >> xhi) || !(xhi > xlo))
        r.fail("expected '<xlo> <xhi> xlo xhi' with xhi > xlo");
    } else if (s.find("ylo yhi") != std::string::npos) {
      if (!(ls >> ylo >> yhi) || !(yhi > ylo))
        r.fail("expected '<ylo> <yhi> ylo yhi' with yhi > ylo");
    } else if (s.find("xy xz yz") != std::string::npos) {
      r.fail("triclinic boxes are not supported");
    } else if (isSectionHeader(s)) {
      break;
    }
  }
  if (natoms < 0)
    r.fail("no '<count> atoms' line in the header");
  if (std::isnan(xlo) || std::isnan(ylo))
    r.fail("header lacks 'xlo xhi' or 'ylo yhi'");

  LammpsState st;
  st.box.lx = xhi - xlo;
  st.box.ly = yhi - ylo;
  std::map<long long, std::size_t> slotOf;
  std::vector<std::array<double, 6>> vel;
  std::vector<long long> velId;
  bool haveAtoms = false;
  do {
    std::string section = s.substr(s.find_first_not_of(" \t"));
    section = section.substr(0, section.find_last_not_of(" \t\r") + 1);
    if (section.rfind("Atoms", 0) == 0) {
      if (section.find("#") == std::string::npos && section != "Atoms" &&
          section.find("sphere") == std::string::npos)
        r.fail("Atoms section must be atom_style sphere");
      for (long long a = 0; a < natoms; ++a) {
        if (!r.next(s))
          r.fail(fmt::format("file ends after {} of {} atoms", a, natoms));
        std::istringstream ls(s);
        long long id, type;
        double diam, dens, x, y, z;
        if (!(ls >> id >> type >> diam >> dens >> x >> y >> z))
          r.fail("expected 'id type diameter density x y z' (atom_style sphere)");
        if (type != 1 && type != 2)
          r.fail(fmt::format("atom {} has type {}: expected 1 (mobile) or 2 (frozen bed)", id, type));
        if (std::fabs(diam - kDiameter) > 1e-9)
          r.fail(fmt::format("atom {} has diameter {}: chute models monodisperse spheres of d = 1", id, diam));
        const double mass = dens * kSphereVolume;
        // The bed's mass matters too: with bed_damping_mass = half it is m in the law.
        if (std::fabs(mass - kMass) > 1e-9)
          r.fail(fmt::format("atom {} has mass {}: expected density 6/pi (m = 1)", id, mass));
        if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
          r.fail(fmt::format("atom {} has a non-finite position", id));
        if (id < 1 || id > INT32_MAX || slotOf.count(id))
          r.fail(fmt::format("atom id {} is out of range or repeated", id));
        slotOf[id] = st.particles.size();
        st.particles.add(static_cast<std::int32_t>(id),
                         type == 1 ? ParticleType::Mobile : ParticleType::Bed, x - xlo, y - ylo, z);
      }
      haveAtoms = true;
    } else if (section.rfind("Velocities", 0) == 0) {
      for (long long a = 0; a < natoms; ++a) {
        if (!r.next(s))
          r.fail(fmt::format("file ends after {} of {} velocities", a, natoms));
        std::istringstream ls(s);
        long long id;
        std::array<double, 6> v{};
        if (!(ls >> id >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5]))
          r.fail("expected 'id vx vy vz wx wy wz' (atom_style sphere)");
        velId.push_back(id);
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
  for (std::size_t m = 0; m < vel.size(); ++m) {
    auto it = slotOf.find(velId[m]);
    if (it == slotOf.end())
      r.fail(fmt::format("Velocities names atom {} that is not in Atoms", velId[m]));
    auto& p = st.particles;
    const std::size_t k = it->second;
    if (!p.isMobile(k))
      continue; // the bed is frozen whatever the file says
    p.vx[k] = vel[m][0], p.vy[k] = vel[m][1], p.vz[k] = vel[m][2];
    p.wx[k] = vel[m][3], p.wy[k] = vel[m][4], p.wz[k] = vel[m][5];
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
