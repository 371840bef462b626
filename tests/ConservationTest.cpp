// Conservation laws of the step: energy without dissipation, momentum and angular momentum of a
// free cluster, and the bookkeeping that frozen bed spheres never move.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "TestSystems.hpp"

using namespace chute;

namespace {
// Kinetic plus elastic energy; the elastic energy of a Hertz contact is (2/5) k_n
// delta^(5/2)/sqrt(d).
double totalEnergy(const Simulation& sim) {
  const auto& p = sim.particles();
  double e = 0;
  for (std::size_t k = 0; k < p.size(); ++k)
    e += 0.5 * kMass * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k] + p.vz[k] * p.vz[k]) +
         0.5 * kInertia * (p.wx[k] * p.wx[k] + p.wy[k] * p.wy[k] + p.wz[k] * p.wz[k]);
  const auto& l = sim.pairs();
  const auto& box = sim.params().box;
  for (std::size_t k = 0; k < l.size(); ++k) {
    const auto a = l.i[k], b = l.j[k];
    const double dx = box.wrapDx(p.x[a] - p.x[b]), dy = box.wrapDy(p.y[a] - p.y[b]),
                 dz = p.z[a] - p.z[b];
    const double delta = kDiameter - std::sqrt(dx * dx + dy * dy + dz * dz);
    if (delta > 0)
      e += 0.4 * sim.params().contact.kn * std::pow(delta, 2.5);
  }
  return e;
}

std::array<double, 6> momenta(const Simulation& sim) {
  const auto& p = sim.particles();
  std::array<double, 6> m{};
  for (std::size_t k = 0; k < p.size(); ++k) {
    m[0] += kMass * p.vx[k];
    m[1] += kMass * p.vy[k];
    m[2] += kMass * p.vz[k];
    m[3] += kMass * (p.y[k] * p.vz[k] - p.z[k] * p.vy[k]) + kInertia * p.wx[k];
    m[4] += kMass * (p.z[k] * p.vx[k] - p.x[k] * p.vz[k]) + kInertia * p.wy[k];
    m[5] += kMass * (p.x[k] * p.vy[k] - p.y[k] * p.vx[k]) + kInertia * p.wz[k];
  }
  return m;
}

SimulationParams freeParams() {
  SimulationParams p = test::isolatedParams();
  p.box.lx = p.box.ly = 60.0; // the cluster never reaches a periodic boundary
  return p;
}
} // namespace

TEST(Conservation, EnergyOfFrictionlessElasticHertzGasIsConserved) {
  SimulationParams p = freeParams();
  p.contact.gammaN = 0;
  p.contact.kt = 0;
  p.contact.mu = 0;
  Simulation sim(p, test::gasCluster(343, 7.6, 11, 2.0));
  const double e0 = totalEnergy(sim);
  double worst = 0;
  std::int64_t collisions = 0;
  for (int k = 0; k < 20; ++k) {
    sim.run(500);
    worst = std::max(worst, std::fabs(totalEnergy(sim) - e0) / e0);
    for (double t : sim.history().touching)
      collisions += t > 0;
  }
  EXPECT_GT(collisions, 100) << "the gas must collide";
  // Velocity Verlet keeps the energy error bounded, of order (dt / t_contact)^2.
  EXPECT_LT(worst, 1e-4);
}

TEST(Conservation, DampingDissipatesEnergy) {
  SimulationParams p = freeParams();
  Simulation sim(p, test::gasCluster(343, 7.6, 11, 2.0));
  const double e0 = totalEnergy(sim);
  sim.run(10000);
  EXPECT_LT(totalEnergy(sim), 0.9 * e0) << "gamma_n = 50 and friction must dissipate";
}

TEST(Conservation, LinearMomentumIsConservedWithFrictionAndDamping) {
  Simulation sim(freeParams(), test::gasCluster(343, 7.6, 5, 2.0));
  const auto m0 = momenta(sim);
  sim.run(10000);
  const auto m1 = momenta(sim);
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(m1[c], m0[c], 1e-10 * 343 * 2.0) << "component " << c;
}

TEST(Conservation, AngularMomentumOfFrictionlessClusterIsConserved) {
  SimulationParams p = freeParams();
  p.contact.kt = 0;
  p.contact.mu = 0;
  Simulation sim(p, test::gasCluster(343, 7.6, 5, 2.0));
  const auto m0 = momenta(sim);
  sim.run(10000);
  const auto m1 = momenta(sim);
  // |r| ~ 25 d, |v| ~ 2: |L| per sphere ~ 50; round-off only.
  for (int c = 3; c < 6; ++c)
    EXPECT_NEAR(m1[c], m0[c], 1e-9 * 343 * 50) << "component " << c;
}

TEST(Conservation, AngularMomentumWithFrictionDriftsOnlyByTheOverlapLever) {
  // LAMMPS applies the tangential force at one radius from each centre, not at r/2, so each
  // step changes L by -sum delta n x F_t dt: small (delta ~ 1e-3), not round-off.
  Simulation sim(freeParams(), test::gasCluster(343, 7.6, 5, 2.0));
  const auto m0 = momenta(sim);
  double spin = 0;
  for (std::size_t k = 0; k < sim.particles().size(); ++k)
    spin += kInertia * std::fabs(sim.particles().wx[k]);
  sim.run(10000);
  const auto m1 = momenta(sim);
  for (int c = 3; c < 6; ++c)
    EXPECT_NEAR(m1[c], m0[c], 1e-2 * spin) << "component " << c;
}

TEST(FrozenBed, BedSpheresNeverMoveAndFeelTheirMassInTheLaw) {
  Simulation sim = test::densePile();
  std::map<int, std::array<double, 3>> bed;
  const auto& p = sim.particles();
  for (std::size_t k = 0; k < p.size(); ++k)
    if (!p.isMobile(k))
      bed[p.id[k]] = {sim.params().box.foldX(p.x[k]), sim.params().box.foldY(p.y[k]), p.z[k]};
  ASSERT_GT(bed.size(), 20u);
  sim.run(5000);
  std::size_t bedContacts = 0;
  for (std::size_t k = 0; k < sim.pairs().size(); ++k)
    bedContacts += sim.history().touching[k] > 0 &&
                   (!p.isMobile(sim.pairs().i[k]) || !p.isMobile(sim.pairs().j[k]));
  EXPECT_GT(bedContacts, 10u) << "the pile must rest on the bed";
  for (std::size_t k = 0; k < p.size(); ++k)
    if (!p.isMobile(k)) {
      const auto& b = bed.at(p.id[k]);
      EXPECT_EQ(sim.params().box.foldX(p.x[k]), b[0]);
      EXPECT_EQ(sim.params().box.foldY(p.y[k]), b[1]);
      EXPECT_EQ(p.z[k], b[2]);
      EXPECT_EQ(p.vx[k], 0.0);
      EXPECT_EQ(p.wz[k], 0.0);
    }
}

TEST(FrozenBed, ImpactOnABedSphereIsDampedWithTheMassItsSettingSays) {
  // A mobile sphere hitting a frozen one is a one-body problem, m z'' = -k_n z - m_eff gamma_n z':
  // its Hooke contact lasts pi / sqrt(k_n / m - beta^2) with beta = gamma_n m_eff / (2 m), and it
  // leaves at exp(-beta t_c) of its speed. The paper's m_eff = m/2 (bed_damping_mass = half, the
  // default) gives beta = gamma_n / 4; LAMMPS's fix freeze (mobile) m_eff = m, beta = gamma_n / 2.
  // The exit speed tells the two apart (0.916 against 0.839); t_c, 8e-6 tau apart, does not.
  for (const double bedInvMass : {1.0, 0.0}) {
    SCOPED_TRACE(bedInvMass);
    SimulationParams p = test::isolatedParams(1e-5);
    p.contact.model = ContactModel::Hooke;
    p.contact.bedInvMass = bedInvMass;
    ParticleStore s;
    s.add(1, ParticleType::Bed, 5.0, 6.0, 6.0);
    s.add(2, ParticleType::Mobile, 5.0, 6.0, 6.0 + kDiameter + 1e-6);
    s.vz[1] = -1.0;
    Simulation sim(p, std::move(s));
    int steps = 0;
    bool started = false;
    for (int k = 0; k < 100000; ++k) {
      sim.step();
      const bool t = sim.history().touching[0] > 0;
      started = started || t;
      if (started && !t)
        break;
      steps += t;
    }
    const double meff = bedInvMass > 0 ? 0.5 * kMass : kMass;
    const double beta = 0.5 * p.contact.gammaN * meff / kMass;
    const double tc = kPi / std::sqrt(p.contact.kn / kMass - beta * beta);
    EXPECT_NEAR(steps * p.dt, tc, 2e-5);
    const std::size_t m = test::slotOfId(sim.particles(), 2);
    EXPECT_NEAR(sim.particles().vz[m], std::exp(-beta * tc), 1e-3);
  }
}

TEST(Periodic, PairsAcrossTheXAndYBoundariesInteract) {
  SimulationParams p = test::isolatedParams();
  for (int axis = 0; axis < 2; ++axis) {
    ParticleStore s;
    const double lo = 0.2, hi = (axis == 0 ? p.box.lx : p.box.ly) - 0.7; // 0.9 apart via the image
    if (axis == 0) {
      s.add(1, ParticleType::Mobile, lo, 6.0, 6.0);
      s.add(2, ParticleType::Mobile, hi, 6.0, 6.0);
    } else {
      s.add(1, ParticleType::Mobile, 6.0, lo, 6.0);
      s.add(2, ParticleType::Mobile, 6.0, hi, 6.0);
    }
    Simulation sim(p, std::move(s));
    const auto& q = sim.particles();
    const std::size_t a = test::slotOfId(q, 1), b = test::slotOfId(q, 2);
    const double fa = axis == 0 ? q.fx[a] : q.fy[a];
    const double fb = axis == 0 ? q.fx[b] : q.fy[b];
    const double expected = p.contact.kn * 0.1 * std::sqrt(0.1);
    EXPECT_NEAR(fa, expected, 1e-9 * expected) << "axis " << axis << ": pushed away from the image";
    EXPECT_NEAR(fb, -expected, 1e-9 * expected) << "axis " << axis;
  }
}
