// Two-sphere head-on impacts: restitution and contact time against an independent integration
// of the normal-contact ODE (Hertz) and the closed-form damped oscillator (Hooke).
#include <gtest/gtest.h>

#include <cmath>

#include "TestSystems.hpp"

using namespace chute;

namespace {

struct Impact {
  double restitution;
  double contactTime;
};

// m_eff delta'' = -f(delta)^(1/2)... integrated by classical RK4 at a step of t_c / 2e5, with
// the end of contact (delta = 0) located by linear interpolation. Independent of the engine: it
// uses only the paper's Eq. 2 with m_eff = m/2.
Impact referenceImpact(double v, const ContactParams& c) {
  const double meff = 0.5 * kMass;
  const bool hertz = c.model == ContactModel::Hertz;
  auto accel = [&](double d, double dd) {
    const double pre = hertz ? std::sqrt(std::max(d, 0.0)) : 1.0;
    return -pre * (c.kn * d + meff * c.gammaN * dd) / meff;
  };
  const double tEstimate =
      hertz ? 3.2 * std::pow(meff / c.kn, 0.4) * std::pow(v, -0.2) : 3.2 * std::sqrt(meff / c.kn);
  const double h = tEstimate / 2e5;
  double d = 0.0, dd = v, t = 0.0;
  while (true) {
    const double k1x = dd, k1v = accel(d, dd);
    const double k2x = dd + 0.5 * h * k1v, k2v = accel(d + 0.5 * h * k1x, dd + 0.5 * h * k1v);
    const double k3x = dd + 0.5 * h * k2v, k3v = accel(d + 0.5 * h * k2x, dd + 0.5 * h * k2v);
    const double k4x = dd + h * k3v, k4v = accel(d + h * k3x, dd + h * k3v);
    const double dn = d + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    const double ddn = dd + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    if (dn < 0.0 && t > 0.0) {
      const double f = d / (d - dn);
      return {-(dd + f * (ddn - dd)) / v, t + f * h};
    }
    d = dn, dd = ddn, t += h;
  }
}

// The engine's version: two free spheres approaching head-on along x at relative speed v.
Impact simulatedImpact(double v, const ContactParams& c, double dt) {
  SimulationParams p = test::isolatedParams(dt);
  p.contact = c;
  ParticleStore s;
  // Start just out of contact so the approach phase is one or two steps.
  const double gap = 0.5 * v * dt;
  s.add(1, ParticleType::Mobile, 5.0, 6.0, 6.0);
  s.add(2, ParticleType::Mobile, 5.0 + kDiameter + gap, 6.0, 6.0);
  s.vx[0] = 0.5 * v;
  s.vx[1] = -0.5 * v;
  Simulation sim(p, std::move(s));
  double tFirst = -1, tLast = -1;
  for (int k = 0; k < 10'000'000; ++k) {
    sim.step();
    const auto& t = sim.history().touching;
    const bool touching = !t.empty() && t[0] > 0.0;
    if (touching) {
      if (tFirst < 0)
        tFirst = sim.time();
      tLast = sim.time();
    } else if (tFirst >= 0) {
      break;
    }
  }
  const auto& q = sim.particles();
  const std::size_t a = test::slotOfId(q, 1), b = test::slotOfId(q, 2);
  const double vrel = q.vx[b] - q.vx[a];
  // The force acts on whole steps: contact time is known to one step.
  return {vrel / v, tLast - tFirst + dt};
}

} // namespace

class HertzImpact : public ::testing::TestWithParam<double> {};

TEST_P(HertzImpact, RestitutionAndContactTimeMatchIndependentOde) {
  const double v = GetParam();
  ContactParams c; // paper defaults: kn 2e5, gamma_n 50
  const Impact ref = referenceImpact(v, c);
  const Impact sim = simulatedImpact(v, c, 1e-4);
  // At dt = 1e-4 a contact spans 100-400 steps; the Verlet error in e is below 1e-3.
  EXPECT_NEAR(sim.restitution, ref.restitution, 2e-3) << "v = " << v;
  EXPECT_NEAR(sim.contactTime, ref.contactTime, 2.5e-4) << "v = " << v;
  // Ten times smaller steps must approach the reference: the agreement is convergence, not luck.
  const Impact fine = simulatedImpact(v, c, 1e-5);
  EXPECT_NEAR(fine.restitution, ref.restitution, 2e-4) << "v = " << v;
  EXPECT_NEAR(fine.contactTime, ref.contactTime, 2.5e-5) << "v = " << v;
}

INSTANTIATE_TEST_SUITE_P(Speeds, HertzImpact, ::testing::Values(0.01, 0.1, 1.0, 10.0));

TEST(HertzImpact, RestitutionRisesTowardsOneAsSpeedFalls) {
  ContactParams c;
  const double slow = simulatedImpact(0.01, c, 1e-4).restitution;
  const double fast = simulatedImpact(10.0, c, 1e-4).restitution;
  EXPECT_GT(slow, fast);
  // Damping over elasticity scales as (contact time)^-1 ~ v^(1/5), so for weak damping
  // 1 - e ~ v^(1/5): a thousandfold slower impact loses 1000^(-1/5) = 0.25 as much.
  EXPECT_NEAR((1.0 - slow) / (1.0 - fast), std::pow(1000.0, -0.2), 0.02);
}

TEST(HookeImpact, MatchesDampedOscillator) {
  ContactParams c;
  c.model = ContactModel::Hooke;
  const double meff = 0.5 * kMass;
  const double beta = 0.5 * c.gammaN;
  const double omega = std::sqrt(c.kn / meff - beta * beta);
  const double tc = kPi / omega;
  const double e = std::exp(-beta * tc);
  for (double v : {0.01, 1.0, 10.0}) {
    // Hooke's restitution does not depend on speed.
    const Impact sim = simulatedImpact(v, c, 1e-5);
    EXPECT_NEAR(sim.restitution, e, 1e-4) << "v = " << v;
    EXPECT_NEAR(sim.contactTime, tc, 2e-5) << "v = " << v;
  }
}
