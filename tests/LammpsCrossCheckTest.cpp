// Cross-check against LAMMPS (/usr/bin/lmp: pair gran/hertz/history or gran/hooke/history, fix
// nve/sphere, fix gravity chute, fix wall/gran for the plate, fix freeze or none): both codes run
// one chute state (a dense pile, or spheres at the plate) and must agree.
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

#include <fmt/format.h>

#include "OmpThreads.hpp"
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
// The install script installs LAMMPS, so a missing lmp is a broken set-up, not a reason to skip.
constexpr const char* kNoLammps =
    "/usr/bin/lmp not found: install Debian's lammps (bash tools/install-deps.sh)";
constexpr std::int64_t kSteps = 400; // 0.04 tau: about eight Hooke contact durations
constexpr std::int64_t kDumpEvery = 100;
// A skin five times smaller than production's, so that both codes rebuild their lists (and
// carry the shear history through the rebuild) several times within kSteps.
constexpr double kCheckSkin = 0.02;

// Tolerances, in units of d, sqrt(g d), sqrt(g/d) and of the mean contact force <F>. Both codes
// do the same operations on the same doubles except for one-ulp differences: LAMMPS's 1/rsq
// against chute's rinv^2, sin(156 deg) against sin(24 deg) in fix gravity chute, the inertia
// as dtf/0.4/(R^2 m) against dtf m/I, and above all the ghost coordinate x_j + L (rounded to
// an ulp of 6..12, 1.8e-15 d) against chute's nearest-image x_i - x_j - L. The last one enters
// the overlap and so the force as k_n * 1e-15 ~ 2e-10 mg on spheres with a contact across a
// periodic face; spheres without one agree to ~1e-14 mg at step 0 (kTolKernel checks that).
// Measured maxima over steps 100..400 (Hooke, the more chaotic law; Hertz is 10-100x smaller):
// |dx| 4.7e-14, |dv| 1.8e-11, |dw| 3.6e-11, |dF|/<F> 4.4e-10, growing by about e per 100 steps.
// The bounds leave 20-200x of room for other compilers, FMA contraction and thread counts; a
// factor 2 in k_n gives differences of order one, six or more decades above them.
constexpr double kTolX = 1e-11;
constexpr double kTolV = 1e-9;
constexpr double kTolW = 1e-9;
constexpr double kTolF = 1e-8;
constexpr double kTolKernel = 1e-13;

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
          throw std::runtime_error(
              fmt::format("{}: truncated snapshot of step {}", path.string(), step));
        snap[id] = d;
      }
    }
  }
  return out;
}

// "Neighbor list builds = N" of a LAMMPS log, or -1.
long long lammpsNeighbourBuilds(const fs::path& log) {
  std::ifstream in(log);
  std::string line;
  long long builds = -1;
  while (std::getline(in, line))
    if (line.rfind("Neighbor list builds = ", 0) == 0)
      builds = std::stoll(line.substr(23));
  return builds;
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

// Bed and 600 spheres with random velocities of order sqrt(g d), which melt the lattice, thrown
// down at 4 sqrt(g d): after 3 tau the pile has landed, compacted and flows densely. One state
// per law, since a Hertz-settled pile is far from rest under Hooke and vice versa.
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
  pile.initialSpeed = 1.0;
  buildPile(pile, p.box, bedTop, rng, store, static_cast<std::int32_t>(store.size() + 1));
  for (std::size_t k = 0; k < store.size(); ++k)
    if (store.isMobile(k))
      store.vz[k] -= 4.0;
  Simulation sim(p, std::move(store));
  sim.run(30000);
  return cache.emplace(model, sim.particles()).first->second;
}

struct Differences {
  double x = 0, v = 0, w = 0, f = 0; // largest |difference|; f relative to <F>
  double fInterior = 0;              // f over spheres with no contact across a periodic face
  double fBed = 0;                   // f over the bed's spheres, when LAMMPS has their forces
  std::size_t matched = 0;
  std::size_t bedInContact = 0; // bed spheres with a nonzero contact force in LAMMPS
  void include(const Differences& o) {
    x = std::max(x, o.x), v = std::max(v, o.v), w = std::max(w, o.w), f = std::max(f, o.f);
    fInterior = std::max(fInterior, o.fInterior);
    fBed = std::max(fBed, o.fBed);
    bedInContact = std::max(bedInContact, o.bedInContact);
  }
};

// chute's state against a LAMMPS snapshot, matched by id. Positions are compared modulo the
// box (LAMMPS remaps into the box at reneighbouring, chute at its own rebuilds). LAMMPS's f of
// a mobile sphere is the contact sum plus fix gravity's m g and fix wall/gran's plate force, as
// is chute's; that of a bed sphere is its contact sum alone, as is chute's, unless fix freeze
// (bed_damping_mass = mobile) has zeroed it: bedForces says whether LAMMPS still has them.
Differences compare(const Snapshot& lmp, const ParticleStore& s, const PeriodicBox& box,
                    double forceScale, bool bedForces) {
  Differences d;
  auto norm = [](double a, double b, double c) { return std::sqrt(a * a + b * b + c * c); };
  for (std::size_t k = 0; k < s.size(); ++k) {
    const auto it = lmp.find(s.id[k]);
    if (it == lmp.end())
      continue;
    const DumpAtom& a = it->second;
    ++d.matched;
    d.x = std::max(d.x,
                   norm(box.wrapDx(a.x[0] - s.x[k]), box.wrapDy(a.x[1] - s.y[k]), a.x[2] - s.z[k]));
    d.v = std::max(d.v, norm(a.v[0] - s.vx[k], a.v[1] - s.vy[k], a.v[2] - s.vz[k]));
    d.w = std::max(d.w, norm(a.w[0] - s.wx[k], a.w[1] - s.wy[k], a.w[2] - s.wz[k]));
    const double df = norm(a.f[0] - s.fx[k], a.f[1] - s.fy[k], a.f[2] - s.fz[k]) / forceScale;
    if (!s.isMobile(k)) {
      if (bedForces) {
        d.fBed = std::max(d.fBed, df);
        d.bedInContact += norm(a.f[0], a.f[1], a.f[2]) > 0.0 ? 1 : 0;
      }
      continue;
    }
    d.f = std::max(d.f, df);
    const double margin = kDiameter + kCheckSkin;
    if (s.x[k] > margin && s.x[k] < box.lx - margin && s.y[k] > margin && s.y[k] < box.ly - margin)
      d.fInterior = std::max(d.fInterior, df);
  }
  return d;
}

// Mean |F| over the pairs in contact (the only ones with a nonzero pair force): the scale that
// round-off of a force is measured against.
double meanContactForce(const Simulation& sim) {
  const auto& pf = sim.pairForces();
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < pf.flag.size(); ++k) {
    if (pf.flag[k] == 0)
      continue;
    const std::uint32_t e = pf.position[k];
    const double f = std::sqrt(pf.fx[e] * pf.fx[e] + pf.fy[e] * pf.fy[e] + pf.fz[e] * pf.fz[e]);
    if (f > 0.0) {
      sum += f;
      ++n;
    }
  }
  return n > 0 ? sum / static_cast<double>(n) : 1.0;
}

struct CrossCheck {
  Differences start; // at step 0: LAMMPS's setup forces against those of chute's constructor
  Differences worst; // over the snapshots after step 0
  bool matchedEverywhere = true; // every sphere found in every snapshot
  std::size_t atoms = 0, mobile = 0, contacts = 0, maxSliding = 0, slidContacts = 0;
  std::size_t plateLandings = 0; // mobile spheres that came down onto the plate during the run
  long long chuteRebuilds = 0, lammpsRebuilds = 0;
  double forceScale = 1.0;
  bool bedForces = false; // the bed's forces compared too
};

std::uint64_t pairKey(std::int32_t a, std::int32_t b) {
  return static_cast<std::uint64_t>(std::min(a, b)) << 32 |
         static_cast<std::uint32_t>(std::max(a, b));
}

// Writes `initial` to a data file, runs LAMMPS on it with the deck chute writes for p (with
// k_n scaled by lammpsKnFactor, 1 for the true deck), runs chute from the same file, compares.
CrossCheck crossCheck(const std::string& label, SimulationParams p, const ParticleStore& initial,
                      double lammpsKnFactor) {
  std::string templ = ::testing::TempDir() + "chute-lammps-XXXXXX";
  if (mkdtemp(templ.data()) == nullptr)
    throw std::runtime_error("mkdtemp failed for " + templ);
  const fs::path dir = templ;

  p.skin = kCheckSkin;
  writeLammpsData((dir / "state.data").string(), initial, p.box);
  // LAMMPS starts with zero shear history from the round-tripped doubles of the file: so must
  // chute, or the two would differ by the history of the settling run.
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
  o.dumpEvery = kDumpEvery;
  o.floorZ = sim.floorZ();
  {
    std::ofstream deck(dir / "in.chute");
    deck << lammpsDeck(deckParams, o);
  }
  const std::string cmd =
      fmt::format("cd '{}' && {} -in in.chute -log log.lammps -screen none", dir.string(), kLmp);
  if (std::system(cmd.c_str()) != 0)
    throw std::runtime_error("LAMMPS failed; see " + (dir / "log.lammps").string());
  const auto dump = readDump(dir / "final.dump");
  if (!dump.count(0))
    throw std::runtime_error("dump lacks step 0: " + (dir / "final.dump").string());

  CrossCheck c;
  c.atoms = sim.particles().size();
  c.mobile = sim.particles().mobileCount();
  c.lammpsRebuilds = lammpsNeighbourBuilds(dir / "log.lammps");
  c.forceScale = meanContactForce(sim);
  c.bedForces = p.contact.bedInvMass != 0.0; // the deck has no fix freeze
  c.start = compare(dump.at(0), sim.particles(), p.box, c.forceScale, c.bedForces);

  std::string growth;
  std::set<std::uint64_t> slid;
  const std::int64_t rebuildsBefore = sim.rebuildCount();
  std::map<std::int32_t, bool> onPlate; // by id: the slots follow the Morton order
  for (std::size_t k = 0; k < sim.particles().size(); ++k)
    onPlate[sim.particles().id[k]] = sim.particles().z[k] < sim.floorZ();
  for (std::int64_t s = 1; s <= kSteps; ++s) {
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
    const auto& q = sim.particles();
    for (std::size_t k = 0; k < q.size(); ++k) {
      const bool now = q.isMobile(k) && q.z[k] < sim.floorZ();
      c.plateLandings += now && !onPlate[q.id[k]] ? 1 : 0;
      onPlate[q.id[k]] = now;
    }
    if (s % kDumpEvery == 0) {
      const auto snap = dump.find(s);
      if (snap == dump.end())
        throw std::runtime_error(fmt::format("dump lacks step {}", s));
      const Differences d =
          compare(snap->second, sim.particles(), p.box, c.forceScale, c.bedForces);
      c.worst.include(d);
      c.matchedEverywhere = c.matchedEverywhere && d.matched == c.atoms;
      growth += fmt::format("[ lammps   ]   step {:3}: |dx| {:.1e} |dv| {:.1e} |dw| {:.1e} "
                            "|dF|/<F> {:.1e}, bed {:.1e}\n",
                            s, d.x, d.v, d.w, d.f, d.fBed);
    }
  }
  c.chuteRebuilds = sim.rebuildCount() - rebuildsBefore;
  c.slidContacts = slid.size();
  c.contacts = sim.pairForces().touchingPairs;

  std::cout << fmt::format(
      "[ lammps   ] {}: {} spheres, {} contacts at the end, <F> = {:.3g} mg, at most {} sliding "
      "at once, {} distinct contacts slid; list rebuilds: chute {}, LAMMPS {}\n"
      "[ lammps   ]   step   0: |dF|/<F> {:.1e} ({:.1e} away from the periodic faces), bed {:.1e} "
      "({} of its {} spheres touched)\n{}",
      label, c.atoms, c.contacts, c.forceScale, c.maxSliding, c.slidContacts, c.chuteRebuilds,
      c.lammpsRebuilds, c.start.f, c.start.fInterior, c.start.fBed, c.start.bedInContact,
      c.atoms - c.mobile, growth);
  fs::remove_all(dir);
  return c;
}

bool haveLammps() {
  return fs::exists(kLmp);
}

// Every sphere found in both codes at every snapshot, and their trajectories the same to
// round-off after step 0.
void expectSameTrajectories(const CrossCheck& c) {
  EXPECT_EQ(c.start.matched, c.atoms);
  EXPECT_TRUE(c.matchedEverywhere);
  EXPECT_LT(c.worst.x, kTolX);
  EXPECT_LT(c.worst.v, kTolV);
  EXPECT_LT(c.worst.w, kTolW);
  EXPECT_LT(c.worst.f, kTolF);
}

void expectAgreement(const CrossCheck& c) {
  // Every sphere present in both codes at every snapshot: none lost by LAMMPS, none renumbered.
  ASSERT_GE(c.mobile, 600u);
  expectSameTrajectories(c);
  // The state must exercise what is compared: a pile in contact (mean coordination above 1; the
  // exact value depends on the compiler's round-off in the chaotic settling), the
  // Coulomb branch taken often, and the history carried through list rebuilds in both codes.
  EXPECT_GT(2 * c.contacts, c.mobile);
  EXPECT_GT(c.maxSliding, 100u);
  EXPECT_GT(c.slidContacts, 300u);
  EXPECT_GE(c.chuteRebuilds, 2);
  EXPECT_GE(c.lammpsRebuilds, 2);
  EXPECT_EQ(c.start.x, 0.0); // both read the same doubles
  EXPECT_LT(c.start.fInterior, kTolKernel);
  EXPECT_LT(c.start.f, kTolF);
  // Without fix freeze LAMMPS keeps the bed's contact sums: the forces the pile puts on the
  // bed (its share of the stress, the bed contacts of P(f)) must agree as well, on a bed that
  // carries the pile (a fifth of its spheres or more touched).
  if (c.bedForces) {
    EXPECT_GT(5 * c.start.bedInContact, c.atoms - c.mobile);
    EXPECT_LT(c.start.fBed, kTolF);
    EXPECT_LT(c.worst.fBed, kTolF);
  }
}

} // namespace

// The comparison is of arithmetic, which chute makes independent of the thread count; one
// thread keeps the wall time independent of the machine's load (with both cores busy elsewhere,
// every OpenMP barrier waits for a time slice and a step costs milliseconds instead of ~60 us).

TEST(LammpsCrossCheck, HertzAgreesToRoundOff) {
  ASSERT_TRUE(haveLammps()) << kNoLammps;
  const test::OmpThreads one(1);
  expectAgreement(
      crossCheck("Hertz", chuteParams(ContactModel::Hertz), densePile(ContactModel::Hertz), 1.0));
}

TEST(LammpsCrossCheck, HookeAgreesToRoundOff) {
  ASSERT_TRUE(haveLammps()) << kNoLammps;
  const test::OmpThreads one(1);
  expectAgreement(
      crossCheck("Hooke", chuteParams(ContactModel::Hooke), densePile(ContactModel::Hooke), 1.0));
}

// gamma_t = 0 in the paper leaves the tangential damping and its term in the Coulomb rescaling
// unexercised; LAMMPS's default gamma_t = gamma_n / 2 covers them (and the deck's doubling of it).
TEST(LammpsCrossCheck, HertzWithTangentialDampingAgreesToRoundOff) {
  ASSERT_TRUE(haveLammps()) << kNoLammps;
  const test::OmpThreads one(1);
  SimulationParams p = chuteParams(ContactModel::Hertz);
  p.contact.gammaT = 0.5 * p.contact.gammaN;
  expectAgreement(crossCheck("Hertz, gamma_t = gamma_n/2", p, densePile(ContactModel::Hertz), 1.0));
}

// The bed as LAMMPS's fix freeze makes it (bed_damping_mass = mobile: m_eff = m against the bed)
// against the deck with fix freeze; the tests above have the paper's m/2 and a deck without it.
TEST(LammpsCrossCheck, HertzWithTheBedInfinitelyHeavyAgreesToRoundOff) {
  ASSERT_TRUE(haveLammps()) << kNoLammps;
  const test::OmpThreads one(1);
  SimulationParams p = chuteParams(ContactModel::Hertz);
  p.contact.bedInvMass = 0.0;
  expectAgreement(crossCheck("Hertz, fix freeze", p, densePile(ContactModel::Hertz), 1.0));
}

// Two layers of spheres at the plate under a sparse bed (its level the bed's centres, 0.25 d),
// thrown about. In the lower layer, half start in contact with the plate and half just above it,
// falling onto it; the first sits in a hole of the bed, touching two bed spheres and the plate,
// as a sphere that slipped through a thin bed does. The upper layer starts overlapping the lower
// one by 0.015 d, so the pairs push both layers apart from the start.
ParticleStore spheresOnThePlate() {
  ParticleStore store;
  std::int32_t id = 1;
  for (const double x : {0.0, 3.0})
    for (const double y : {0.0, 3.0})
      store.add(id++, ParticleType::Bed, x, y, 0.25);
  store.add(id++, ParticleType::Bed, 1.45, 0.0, 0.25);
  Random rng(20261218);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const bool inHole = i == 0 && j == 0; // 0.994 d from the bed spheres at x = 0 and 1.45
      const double x = inHole ? 0.725 : 0.75 + 1.5 * i, y = inHole ? 0.68 : 0.75 + 1.5 * j;
      const bool falling = (i + j) % 2 == 1;
      const double z = falling ? 0.27 : 0.245;
      for (const double zk : {z, z + 0.985}) {
        store.add(id++, ParticleType::Mobile, x, y, zk);
        const std::size_t k = store.size() - 1;
        store.vx[k] = 0.6 * (rng.uniform() - 0.5);
        store.vy[k] = 0.6 * (rng.uniform() - 0.5);
        store.vz[k] = falling ? -0.8 - 0.4 * rng.uniform() : -rng.uniform();
        store.wx[k] = 2.0 * (rng.uniform() - 0.5);
      }
    }
  return store;
}

// The plate is LAMMPS's fix wall/gran with the pair's law and no friction (the deck's), for
// both laws: the same forces on spheres at rest on it, landing on it and leaving it, to
// round-off (measured: |dF|/<F> about 1e-14, like the pile's kTolKernel at step 0).
TEST(LammpsCrossCheck, ThePlateUnderTheBedAgreesToRoundOff) {
  ASSERT_TRUE(haveLammps()) << kNoLammps;
  const test::OmpThreads one(1);
  for (const ContactModel model : {ContactModel::Hertz, ContactModel::Hooke}) {
    SimulationParams p = chuteParams(model);
    p.thetaDeg = 0.0; // no sliding off along a frictionless plate
    const CrossCheck c = crossCheck(model == ContactModel::Hertz ? "plate, Hertz" : "plate, Hooke",
                                    p, spheresOnThePlate(), 1.0);
    expectSameTrajectories(c);
    EXPECT_EQ(c.plateLandings, 8u) << "the falling half of the lower layer must land";
    EXPECT_EQ(c.start.bedInContact, 2u) << "the sphere in the hole must touch two bed spheres";
    EXPECT_LT(c.start.f, kTolKernel);
    EXPECT_LT(c.start.fBed, kTolKernel);
    EXPECT_LT(c.worst.fBed, kTolF);
  }
}

// The check must be able to fail: LAMMPS given the paper's k_n without the Hertz factor 2
// (the deck's k_n halved) has to disagree by far more than the tolerances.
TEST(LammpsCrossCheck, UndoubledHertzStiffnessIsDetected) {
  ASSERT_TRUE(haveLammps()) << kNoLammps;
  const test::OmpThreads one(1);
  const CrossCheck c = crossCheck("Hertz, LAMMPS k_n not doubled", chuteParams(ContactModel::Hertz),
                                  densePile(ContactModel::Hertz), 0.5);
  EXPECT_GT(c.start.f, 1e6 * kTolF);
  EXPECT_GT(c.worst.x, 1e6 * kTolX);
  EXPECT_GT(c.worst.v, 1e6 * kTolV);
  EXPECT_GT(c.worst.f, 1e6 * kTolF);
  EXPECT_GT(c.worst.fBed, 1e6 * kTolF);
}

// Users take the deck to LAMMPS + MPI. The pile is dense at the bed and dilute at its top, so
// LAMMPS's default cut across the tallest side, z, would leave one rank most of the pairs; the
// deck asks for a grid over x and y. Run on 2 ranks (this pile is 6 x 6 d and taller than 6 d,
// so LAMMPS's own choice would be 1 by 1 by 2), LAMMPS must report one rank along z.
TEST(LammpsCrossCheck, TwoRanksSplitThePileOverXAndYNotZ) {
  ASSERT_TRUE(haveLammps()) << kNoLammps;
  std::string templ = ::testing::TempDir() + "chute-lammps-grid-XXXXXX";
  ASSERT_NE(mkdtemp(templ.data()), nullptr) << templ;
  const fs::path dir = templ;
  const SimulationParams p = chuteParams(ContactModel::Hertz);
  const ParticleStore& pile = densePile(ContactModel::Hertz);
  double top = 0;
  for (std::size_t k = 0; k < pile.size(); ++k)
    top = std::max(top, pile.z[k]);
  ASSERT_GT(top, p.box.lx) << "a pile no taller than wide would not tell the grids apart";
  writeLammpsData((dir / "state.data").string(), pile, p.box);
  DeckOptions o;
  o.dataFile = "state.data";
  o.steps = 10;
  o.thermoEvery = 10;
  std::ofstream(dir / "in.chute") << lammpsDeck(p, o);
  const std::string cmd = fmt::format("cd '{}' && OMP_NUM_THREADS=1 mpirun --allow-run-as-root "
                                      "--oversubscribe -np 2 {} -in in.chute -log log.lammps "
                                      "-screen none > mpirun.out 2>&1",
                                      dir.string(), kLmp);
  ASSERT_EQ(std::system(cmd.c_str()), 0) << "see " << dir;
  std::ifstream log(dir / "log.lammps");
  std::string grid;
  for (std::string line; std::getline(log, line);)
    if (line.find("MPI processor grid") != std::string::npos)
      grid = line;
  EXPECT_NE(grid.find("2 by 1 by 1"), std::string::npos) << "LAMMPS's grid: '" << grid << "'";
  fs::remove_all(dir);
}
