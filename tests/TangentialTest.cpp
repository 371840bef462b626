// The tangential part of the contact law on a single contact: elastic sticking, Coulomb
// sliding, the tangent-plane projection under rotation, and fresh history on new contacts.
#include <gtest/gtest.h>

#include <cmath>

#include "TestSystems.hpp"
#include "model/HertzHistoryForce.hpp"

using namespace chute;

namespace {
struct Contact {
  double sx = 0, sy = 0, sz = 0, touching = 0, plastic = 0;
};

// Sphere i above j along z with overlap delta, sliding along x at relative speed u (no spin).
ContactInput sliding(double delta, double u) {
  ContactInput in{};
  in.dz = kDiameter - delta;
  in.vx = u;
  in.meff = 0.5;
  return in;
}
} // namespace

TEST(Tangential, SticksElasticallyBelowTheCoulombLimit) {
  ContactParams p;
  const ContactLaw law = ContactLaw::from(p, 1e-4);
  const double delta = 1e-3, u = 1e-3;
  Contact c;
  ContactOutput out{};
  for (int k = 1; k <= 50; ++k) {
    evaluateContact(law, sliding(delta, u), c.sx, c.sy, c.sz, c.touching, c.plastic, out);
    // Closed form: Delta s = u t, F_t = -k_t sqrt(delta/d) Delta s while below mu F_n.
    const double s = u * k * law.dt;
    ASSERT_NEAR(c.sx, s, 1e-15);
    ASSERT_NEAR(out.fx, -p.kt * std::sqrt(delta) * s, 1e-12);
    ASSERT_EQ(c.plastic, 0.0);
    ASSERT_EQ(c.touching, 1.0);
  }
  // Normal force: k_n delta^(3/2) along +z on the upper sphere (no normal velocity).
  EXPECT_NEAR(out.fz, p.kn * delta * std::sqrt(delta), 1e-9);
  // Torque on both spheres: -R n x F_t, with n = +z and F_t along -x gives a torque along +y.
  EXPECT_NEAR(out.ty, -kRadius * (out.fx), 1e-12 * std::fabs(out.fx) + 1e-18);
}

TEST(Tangential, SlidesAtExactlyMuTimesNormalForce) {
  ContactParams p;
  const ContactLaw law = ContactLaw::from(p, 1e-4);
  const double delta = 1e-3, u = 0.45;
  Contact c;
  ContactOutput out{};
  int firstPlastic = -1;
  for (int k = 1; k <= 400; ++k) {
    evaluateContact(law, sliding(delta, u), c.sx, c.sy, c.sz, c.touching, c.plastic, out);
    if (c.plastic > 0 && firstPlastic < 0)
      firstPlastic = k;
  }
  ASSERT_GT(firstPlastic, 0) << "a steady slide must reach the Coulomb limit";
  // The spring needs mu F_n / (k_t sqrt(delta)) of displacement: the first step past it, at
  // speed u, is the first plastic one.
  const double fn = p.kn * delta * std::sqrt(delta);
  const double sLimit = p.mu * fn / (p.kt * std::sqrt(delta));
  EXPECT_EQ(firstPlastic, static_cast<int>(std::floor(sLimit / (u * law.dt))) + 1);
  const double ft = std::hypot(out.fx, out.fy);
  EXPECT_NEAR(ft, p.mu * fn, 1e-9 * fn);
  EXPECT_LT(out.fx, 0.0) << "friction opposes the sliding";
  EXPECT_NEAR(std::hypot(c.sx, c.sy), sLimit, 1e-12) << "the spring is truncated to the limit";
}

TEST(Tangential, ShearStaysInTheTangentPlaneAsThePairRotates) {
  ContactParams p;
  const ContactLaw law = ContactLaw::from(p, 1e-4);
  const double delta = 2e-3, r = kDiameter - delta;
  Contact c;
  ContactOutput out{};
  // The line of centres turns about y at rate omega while the surfaces also slide along y.
  const double omega = 2.0;
  double maxOff = 0;
  for (int k = 0; k < 3000; ++k) {
    const double a = omega * k * law.dt;
    ContactInput in{};
    in.dx = r * std::sin(a);
    in.dz = r * std::cos(a);
    in.vx = r * omega * std::cos(a);
    in.vz = -r * omega * std::sin(a);
    in.vy = 0.01;
    in.wiy = in.wjy = omega; // both spheres turn with the pair: rigid-body rotation
    in.meff = 0.5;
    evaluateContact(law, in, c.sx, c.sy, c.sz, c.touching, c.plastic, out);
    const double sn = (c.sx * in.dx + c.sy * in.dy + c.sz * in.dz) / r;
    maxOff = std::max(maxOff, std::fabs(sn) / std::hypot(c.sx, c.sy, c.sz));
  }
  EXPECT_LT(maxOff, 1e-12);
  EXPECT_GT(std::fabs(c.sy), 0.0);
}

TEST(Tangential, HistoryIsZeroWhenAContactOpensAndOnANewContact) {
  ContactParams p;
  const ContactLaw law = ContactLaw::from(p, 1e-4);
  Contact c{1.0, 2.0, 3.0, 1.0, 1.0}; // stale values that must not survive
  ContactOutput out{};
  evaluateContact(law, sliding(-1e-3, 0.1), c.sx, c.sy, c.sz, c.touching, c.plastic, out);
  EXPECT_EQ(c.sx, 0.0);
  EXPECT_EQ(c.sy, 0.0);
  EXPECT_EQ(c.sz, 0.0);
  EXPECT_EQ(c.touching, 0.0);
  EXPECT_EQ(c.plastic, 0.0);
  EXPECT_EQ(out.fx, 0.0);
  EXPECT_EQ(out.fz, 0.0);

  // In the engine: a sphere grazes another, leaves, and comes back: the second contact starts
  // with the displacement of one step only.
  SimulationParams sp = test::isolatedParams();
  ParticleStore s;
  s.add(1, ParticleType::Mobile, 5.0, 6.0, 6.0);
  s.add(2, ParticleType::Mobile, 5.0, 6.0, 6.0 + kDiameter - 1e-4);
  s.vx[1] = 0.2;  // sliding across the top
  s.vz[1] = 0.05; // and separating
  Simulation sim(sp, std::move(s));
  for (int k = 0; k < 200; ++k)
    sim.step();
  ASSERT_EQ(sim.history().touching[0], 0.0);
  ASSERT_EQ(sim.history().sx[0], 0.0);
  auto& q = sim.mutableParticles();
  const std::size_t b = test::slotOfId(q, 2), a = test::slotOfId(q, 1);
  q.x[b] = q.x[a];
  q.z[b] = q.z[a] + kDiameter - 1e-4;
  q.vz[b] = -0.01;
  for (std::size_t k : {a, b})
    q.wx[k] = q.wy[k] = q.wz[k] = 0.0;
  sim.refresh();
  sim.step();
  const auto& h = sim.history();
  ASSERT_EQ(h.touching[0], 1.0);
  // One step of tangential motion at v_x = 0.2 - v_x of sphere 1: |s| = |v_t| dt.
  const double vt = std::hypot(q.vx[b] - q.vx[a], q.vy[b] - q.vy[a]);
  EXPECT_NEAR(std::hypot(h.sx[0], h.sy[0], h.sz[0]), vt * sp.dt, 0.02 * vt * sp.dt);
}
