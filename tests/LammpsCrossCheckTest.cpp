// Cross-check against LAMMPS (/usr/bin/lmp: pair gran/hertz/history or gran/hooke/history, fix
// nve/sphere, fix gravity chute, fix freeze): both codes run one dense chute state and must agree.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "io/LammpsData.hpp"
#include "io/LammpsDeck.hpp"
#include "model/Units.hpp"
#include "setup/PileBuilder.hpp"
#include "setup/Random.hpp"
#include "setup/RoughBed.hpp"
#include "sim/Simulation.hpp"

using namespace chute;
namespace fs = std::filesystem;

namespace {

constexpr const char* kLmp = "/usr/bin/lmp";
constexpr std::int64_t kSteps = 400; // 0.04 tau: about eight Hooke contact durations

// Tolerances, in units of d, sqrt(g d), sqrt(g/d) and the mean contact force. Both codes do the
// same operations on the same doubles except for a few one-ulp differences (LAMMPS's 1/rsq
// against chute's rinv^2, sin(156 deg) against sin(24 deg) in fix gravity chute, ghost images
// against nearest-image wrapping, dtf/0.4/(R^2 m) against dtf m/I). Measured after 400 steps
// of a pile with several thousand contacts: |dx| ~ 1e-15, |dv| ~ 1e-13, |dw| ~ 1e-12 and
// |dF|/<F> ~ 1e-12 at most (see the report printed by the tests). The bounds leave two to three
// decades of room for other compilers and thread counts; a wrong constant (a factor 2 in k_n)
// gives differences of order one, ten decades above them.
constexpr double kTolX = 1e-12;
constexpr double kTolV = 1e-10;
constexpr double kTolW = 1e-9;
constexpr double kTolF = 1e-9;

// One atom of a LAMMPS custom dump: id type x y z vx vy vz omegax omegay omegaz fx fy fz.
struct DumpAtom {
  int type = 0;
  double x[3], v[3], w[3], f[3];
};
using Snapshot = std::map<std::int32_t, DumpAtom>;

// Every snapshot of a dump, by time step.
std::map<long long, Snapshot> readDump(const fs::path& path) {
  std::ifstream in(path);
  std::map<long long, Snapshot> out;
  std::string line;
  long long step = -1, count = 0;
  while (std::getline(in, line)) {
    if (line.rfind("ITEM: TIMESTEP", 0) == 0) {
      in >> step;
    } else if (line.rfind("ITEM: NUMBER OF ATOMS", 0) == 0) {
      in >> count;
    } else if (line.rfind("ITEM: ATOMS", 0) == 0) {
      if (line != "ITEM: ATOMS id type x y z vx vy vz omegax omegay omegaz fx fy fz")
        throw std::runtime_error("unexpected dump columns: " + line);
      Snapshot& snap = out[step];
      for (long long a = 0; a < count; ++a) {
        std::int32_t id = 0;
        DumpAtom d;
        in >> id >> d.type;
        for (double* c : {d.x, d.v, d.w, d.f})
          in >> c[0] >> c[1] >> c[2];
        if (!in)
          throw std::runtime_error(fmt::format("{}: truncated snapshot of step {}", path.string(), step));
        snap[id] = d;
      }
    }
  }
  return out;
}

SimulationParams chuteParams(ContactModel model) {
  SimulationParams p;
  p.box.lx = 6.0;
  p.box.ly = 6.0;
  p.contact.model = model;
  p.contact.mu = 0.5;
  p.thetaDeg = 24.0;
  p.gravity = 1.0;
  p.dt = 1.0e-4;
  return p;
}

// Bed and 600 spheres thrown down at 2 sqrt(g d) so that the pile lands and compacts within
// about 1.5 tau; one state per law, since a Hertz-settled pile is not at rest under Hooke.
const ParticleStore& densePile(ContactModel model) {
  static std::map<ContactModel, ParticleStore> cache;
  auto it = cache.find(model);
  if (it != cache.end())
    return it->second;
  const SimulationParams p = chuteParams(model);
  Random rng(20240611);
  ParticleStore store;
  const double bedTop = buildRoughBed(RoughBedParams{}, p.box, rng, store, 1);
  PileParams pile;
  pile.count = 600;
  pile.initialSpeed = std::atof(std::getenv("IS") ? std::getenv("IS") : "0.1");
  buildPile(pile, p.box, bedTop, rng, store, static_cast<std::int32_t>(store.size() + 1));
  for (std::size_t k = 0; k < store.size(); ++k)
    if (store.isMobile(k))
      store.vz[k] -= std::atof(std::getenv("VZ") ? std::getenv("VZ") : "2");
  Simulation sim(p, std::move(store));
  for (int q = 0; q < std::atoi(std::getenv("NQ") ? std::getenv("NQ") : "20"); ++q) {
    sim.run(1000);
    std::size_t nc = 0;
    for (double t : sim.history().touching) nc += t > 0.0 ? 1 : 0;
    double ke = 0, zmax = 0;
    for (std::size_t k = 0; k < sim.particles().size(); ++k) {
      ke += 0.5 * (sim.particles().vx[k] * sim.particles().vx[k] + sim.particles().vz[k] * sim.particles().vz[k]);
      zmax = std::max(zmax, sim.particles().z[k]);
    }
    std::cout << "DBG t=" << sim.time() << " contacts " << nc << " ke " << ke << " zmax " << zmax << "\n";
  }
  return cache.emplace(model, sim.particles()).first->second;
}

struct Differences {
  double x = 0, v = 0, w = 0, f = 0; // largest |difference|; f relative to the mean contact force
  std::size_t matched = 0;
};

// chute's state against a LAMMPS snapshot, matched by id. Positions are compared modulo the
// box (LAMMPS remaps into the box at reneighbouring, chute at its own rebuilds); forces only for
// mobile spheres, since fix freeze zeroes the bed's while chute keeps the contact sum there.
Differences compare(const Snapshot& lmp, const ParticleStore& s, const PeriodicBox& box,
                    double forceScale) {
  Differences d;
  auto norm = [](double a, double b, double c) { return std::sqrt(a * a + b * b + c * c); };
  for (std::size_t k = 0; k < s.size(); ++k) {
    const auto it = lmp.find(s.id[k]);
    if (it == lmp.end())
      continue;
    const DumpAtom& a = it->second;
    ++d.matched;
    d.x = std::max(d.x, norm(box.wrapDx(a.x[0] - s.x[k]), box.wrapDy(a.x[1] - s.y[k]),
                             a.x[2] - s.z[k]));
    d.v = std::max(d.v, norm(a.v[0] - s.vx[k], a.v[1] - s.vy[k], a.v[2] - s.vz[k]));
    d.w = std::max(d.w, norm(a.w[0] - s.wx[k], a.w[1] - s.wy[k], a.w[2] - s.wz[k]));
    if (s.isMobile(k))
      d.f = std::max(d.f, norm(a.f[0] - s.fx[k], a.f[1] - s.fy[k], a.f[2] - s.fz[k]) / forceScale);
  }
  return d;
}

// Mean |F| over touching pairs: the force scale that "round-off" of a force is measured against.
double meanContactForce(const Simulation& sim) {
  const auto& h = sim.history();
  const auto& pf = sim.pairForces();
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < h.touching.size(); ++k)
    if (h.touching[k] > 0.0) {
      sum += std::sqrt(pf.fx[k] * pf.fx[k] + pf.fy[k] * pf.fy[k] + pf.fz[k] * pf.fz[k]);
      ++n;
    }
  return n > 0 ? sum / static_cast<double>(n) : 1.0;
}

struct CrossCheck {
  Differences start, end; // at step 0 (LAMMPS setup forces) and after kSteps
  std::size_t atoms = 0, contacts = 0, maxSliding = 0, slidContacts = 0;
  double forceScale = 1.0;
};

std::uint64_t pairKey(std::int32_t a, std::int32_t b) {
  return static_cast<std::uint64_t>(std::min(a, b)) << 32 | static_cast<std::uint32_t>(std::max(a, b));
}

// Writes the dense pile to a data file, runs LAMMPS on it with the deck chute writes (with k_n
// scaled by lammpsKnFactor, 1 for the true deck), runs chute from the same file, and compares.
CrossCheck crossCheck(ContactModel model, double lammpsKnFactor) {
  std::string templ = ::testing::TempDir() + "chute-lammps-XXXXXX";
  if (mkdtemp(templ.data()) == nullptr)
    throw std::runtime_error("mkdtemp failed for " + templ);
  const fs::path dir = templ;

  SimulationParams p = chuteParams(model);
  writeLammpsData((dir / "state.data").string(), densePile(model), p.box);
  // LAMMPS starts with zero shear history and reads the rounded-trip doubles: so does chute.
  LammpsState st = readLammpsData((dir / "state.data").string());
  p.box = st.box;
  Simulation sim(p, std::move(st.particles));

  SimulationParams deckParams = p;
  deckParams.contact.kn *= lammpsKnFactor;
  DeckOptions o;
  o.dataFile = "state.data";
  o.steps = kSteps;
  o.thermoEvery = kSteps;
  o.dumpFile = "final.dump";
  {
    std::ofstream deck(dir / "in.chute");
    deck << lammpsDeck(deckParams, o);
  }
  const std::string cmd =
      fmt::format("cd '{}' && {} -in in.chute -log log.lammps -screen none", dir.string(), kLmp);
  if (std::system(cmd.c_str()) != 0)
    throw std::runtime_error("LAMMPS failed; see " + (dir / "log.lammps").string());
  const auto dump = readDump(dir / "final.dump");
  if (!dump.count(0) || !dump.count(kSteps))
    throw std::runtime_error("dump lacks step 0 or the final step: " + (dir / "final.dump").string());

  CrossCheck c;
  c.forceScale = meanContactForce(sim);
  c.start = compare(dump.at(0), sim.particles(), p.box, c.forceScale);

  std::set<std::uint64_t> slid;
  for (std::int64_t s = 0; s < kSteps; ++s) {
    sim.step();
    const auto& h = sim.history();
    const auto& list = sim.pairs();
    const auto& ids = sim.particles().id;
    std::size_t sliding = 0;
    for (std::size_t k = 0; k < h.plastic.size(); ++k)
      if (h.plastic[k] > 0.0) {
        ++sliding;
        slid.insert(pairKey(ids[list.i[k]], ids[list.j[k]]));
      }
    c.maxSliding = std::max(c.maxSliding, sliding);
  }
  c.slidContacts = slid.size();
  for (double t : sim.history().touching)
    c.contacts += t > 0.0 ? 1 : 0;
  c.atoms = sim.particles().size();
  c.end = compare(dump.at(kSteps), sim.particles(), p.box, c.forceScale);

  std::cout << fmt::format(
      "[ lammps   ] {} kn x{}: {} spheres, {} contacts, <F> = {:.3g} mg, at most {} sliding at once, "
      "{} distinct contacts slid\n"
      "[ lammps   ] step 0: |dx| {:.2e} |dv| {:.2e} |dw| {:.2e} |dF|/<F> {:.2e}\n"
      "[ lammps   ] step {}: |dx| {:.2e} |dv| {:.2e} |dw| {:.2e} |dF|/<F> {:.2e}\n",
      model == ContactModel::Hertz ? "Hertz" : "Hooke", lammpsKnFactor, c.atoms, c.contacts,
      c.forceScale, c.maxSliding, c.slidContacts, c.start.x, c.start.v, c.start.w, c.start.f,
      kSteps, c.end.x, c.end.v, c.end.w, c.end.f);
  fs::remove_all(dir);
  return c;
}

bool haveLammps() { return fs::exists(kLmp); }

void expectAgreement(const CrossCheck& c) {
  // Every sphere must be present in both (none lost by LAMMPS, none renumbered by chute).
  EXPECT_EQ(c.end.matched, c.atoms);
  EXPECT_EQ(c.start.matched, c.atoms);
  // The state must exercise the law: many contacts, and the Coulomb branch taken often.
  EXPECT_GT(c.contacts, c.atoms);
  EXPECT_GT(c.maxSliding, 20u);
  EXPECT_GT(c.slidContacts, 100u);
  EXPECT_LT(c.start.f, kTolF);
  EXPECT_LT(c.end.x, kTolX);
  EXPECT_LT(c.end.v, kTolV);
  EXPECT_LT(c.end.w, kTolW);
  EXPECT_LT(c.end.f, kTolF);
}

} // namespace

TEST(LammpsCrossCheck, HertzAgreesToRoundOff) {
  if (!haveLammps())
    GTEST_SKIP() << "lmp not found: LAMMPS cross-check skipped";
  expectAgreement(crossCheck(ContactModel::Hertz, 1.0));
}

TEST(LammpsCrossCheck, HookeAgreesToRoundOff) {
  if (!haveLammps())
    GTEST_SKIP() << "lmp not found: LAMMPS cross-check skipped";
  expectAgreement(crossCheck(ContactModel::Hooke, 1.0));
}

// The check must be able to fail: LAMMPS given the paper's k_n without the Hertz factor 2
// (the deck's k_n halved) has to disagree by far more than the tolerances.
TEST(LammpsCrossCheck, UndoubledHertzStiffnessIsDetected) {
  if (!haveLammps())
    GTEST_SKIP() << "lmp not found: LAMMPS cross-check skipped";
  const CrossCheck c = crossCheck(ContactModel::Hertz, 0.5);
  EXPECT_GT(c.start.f, 1e6 * kTolF);
  EXPECT_GT(c.end.x, 1e3 * kTolX);
  EXPECT_GT(c.end.v, 1e3 * kTolV);
  EXPECT_GT(c.end.f, 1e6 * kTolF);
}
