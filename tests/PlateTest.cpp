// The plate under the bed (plateForce): a sphere that slipped below the bed's lowest centre
// meets a frictionless Hertz contact there, checked against the analytic elastic bounce and
// static load and against the damped contact's equation of motion integrated separately.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "TestSystems.hpp"

using namespace chute;

namespace {

// Two bed spheres set the plate at z = 0.25 (their lowest centre); one mobile sphere well away
// from them, at rest at height z0 above the plate.
Simulation sphereAbovePlate(const SimulationParams& p, double z0) {
  ParticleStore store;
  store.add(1, ParticleType::Bed, 1.0, 1.0, 0.25);
  store.add(2, ParticleType::Bed, 2.0, 1.0, 0.75);
  store.add(3, ParticleType::Mobile, 7.0, 7.0, 0.25 + z0);
  return Simulation(p, store);
}

// Slots follow the Morton order, so the mobile sphere is found by its id.
std::size_t slotOf(const Simulation& sim, int id) {
  const auto& q = sim.particles();
  return static_cast<std::size_t>(std::find(q.id.begin(), q.id.end(), id) - q.id.begin());
}

// The contact of a sphere that fell from h above the plate, as an ODE in the height u of the
// centre above the plate: u'' = -g + P(-u) (k_n (-u) - gamma_n u') for u < 0, P(x) = sqrt(2x).
// Classical RK4 at a step far below chute's from touchdown at sqrt(2 g h) until the sphere
// leaves the plate; the free flights before and after are exact. Returns the rebound height, or
// NaN if the sphere has not left the plate within a time unit (an overdamped contact).
double reboundHeightByRk4(double h, double g, double kn, double gammaN, double step) {
  const auto accel = [&](double u, double v) {
    const double x = std::max(-u, 0.0);
    return -g + (u < 0.0 ? std::sqrt(2.0 * x) * (kn * x - gammaN * v) : 0.0);
  };
  double u = 0.0, v = -std::sqrt(2.0 * g * h);
  for (long long n = 0; static_cast<double>(n) * step < 1.0; ++n) {
    const double k1u = v, k1v = accel(u, v);
    const double k2u = v + 0.5 * step * k1v, k2v = accel(u + 0.5 * step * k1u, k2u);
    const double k3u = v + 0.5 * step * k2v, k3v = accel(u + 0.5 * step * k2u, k3u);
    const double k4u = v + step * k3v, k4v = accel(u + step * k3u, k4u);
    u += step / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
    v += step / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    if (u > 0.0 && v > 0.0)
      return u + v * v / (2.0 * g);
  }
  return std::nan("");
}

} // namespace

// Without damping the plate is a conservative Hertz contact: a sphere dropped from 3 d above it
// sinks in by the overlap where its impact energy m g h is stored, (2/5) sqrt(2) k_n delta^(5/2)
// = m g (h + delta), and rises back to the height it fell from, instead of falling out of the
// pile.
TEST(Plate, AnUndampedBounceSinksInByTheHertzOverlapAndGivesBackItsHeight) {
  SimulationParams p = test::isolatedParams();
  p.gravity = 1.0;
  p.contact.gammaN = 0.0;
  Simulation sim = sphereAbovePlate(p, 3.0);
  ASSERT_EQ(sim.floorZ(), 0.25);
  const double h = 3.0, kn = p.contact.kn;
  double delta = std::pow(h / (0.4 * std::sqrt(2.0) * kn), 0.4);
  for (int it = 0; it < 50; ++it) // the m g delta of the sinking itself, by fixed point
    delta = std::pow((h + delta) / (0.4 * std::sqrt(2.0) * kn), 0.4);
  const double fall = std::sqrt(2.0 * h);
  double lowest = 1e9, highestAfter = -1e9;
  const auto steps = static_cast<std::int64_t>(std::llround(2.2 * fall / p.dt));
  for (std::int64_t s = 0; s < steps; ++s) {
    sim.step();
    const double z = sim.particles().z[slotOf(sim, 3)];
    lowest = std::min(lowest, z);
    if (sim.time() > 1.5 * fall)
      highestAfter = std::max(highestAfter, z);
  }
  EXPECT_NEAR(0.25 - lowest, delta, 0.01 * delta) << "the deepest overlap with the plate";
  EXPECT_NEAR(highestAfter, 0.25 + h, 1e-3) << "the bounce must give back the height it fell";
  EXPECT_EQ(sim.particles().z[slotOf(sim, 1)], 0.25) << "the bed stays put";
}

// With the paper's gamma_n the contact loses energy: the rebound height is that of the damped
// contact's equation of motion, integrated on its own at a step 1000 times smaller.
TEST(Plate, ADampedBounceRisesAsHighAsTheContactsEquationOfMotionSays) {
  SimulationParams p = test::isolatedParams();
  p.gravity = 1.0;
  Simulation sim = sphereAbovePlate(p, 3.0);
  const double expected = reboundHeightByRk4(3.0, 1.0, p.contact.kn, p.contact.gammaN, 1e-7);
  ASSERT_LT(expected, 0.95 * 3.0) << "the damping must take a visible share of the energy";
  ASSERT_GT(expected, 0.1 * 3.0);
  double highestAfter = -1e9;
  const double fall = std::sqrt(2.0 * 3.0);
  const auto steps = static_cast<std::int64_t>(std::llround(1.1 * fall / p.dt));
  sim.run(steps); // past the contact, rising
  for (int s = 0; s < static_cast<int>(1.2 * fall / p.dt); ++s) {
    sim.step();
    highestAfter = std::max(highestAfter, sim.particles().z[slotOf(sim, 3)] - 0.25);
  }
  EXPECT_NEAR(highestAfter, expected, 2e-3 * expected);
}

// A sphere that carries a load at the plate, as one at the bottom of a 35 d pile does (here its
// own weight at g = 40), comes to rest under the global damping at the static overlap
// sqrt(2 delta) k_n delta = m g. A plate that mirrored the sphere back above it gained energy at
// every bounce and kept this sphere at KE 0.011 m g d (0.15 sqrt(gd)) under the same damping.
TEST(Plate, ALoadedSphereComesToRestAtTheStaticOverlap) {
  SimulationParams p = test::isolatedParams();
  p.gravity = 40.0;
  p.globalDamping = 2.0;
  Simulation sim = sphereAbovePlate(p, 0.01);
  sim.run(static_cast<std::int64_t>(20.0 / p.dt));
  const std::size_t k = slotOf(sim, 3);
  const auto& q = sim.particles();
  const double ke = 0.5 * (q.vx[k] * q.vx[k] + q.vy[k] * q.vy[k] + q.vz[k] * q.vz[k]);
  const double delta = std::pow(40.0 / (std::sqrt(2.0) * p.contact.kn), 2.0 / 3.0);
  EXPECT_LT(ke, 1e-16) << "in units of m g d at g = 1";
  EXPECT_NEAR(0.25 - q.z[k], delta, 1e-9 * delta);
}
