// An immutable copy of what the analysis needs from one configuration: spheres (by id) and the
// touching contacts with their forces split into normal and tangential parts.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "particles/ParticleStore.hpp"
#include "particles/PeriodicBox.hpp"

namespace chute {

class Simulation;

// One touching pair, oriented from the sphere with the smaller id (a) to the larger (b).
struct SnapshotContact {
  std::uint32_t a = 0, b = 0;       // indices into the snapshot's particle arrays, id[a] < id[b]
  double bx = 0, by = 0, bz = 0;    // branch vector r_a - r_b, nearest periodic image
  double fnx = 0, fny = 0, fnz = 0; // normal part of the force on a (along the branch vector)
  double ftx = 0, fty = 0, ftz = 0; // tangential part of the force on a
  double overlap = 0;               // d - |r_a - r_b| > 0
  bool plastic = false;             // the contact law's Coulomb flag at the last step

  double length() const { return std::sqrt(bx * bx + by * by + bz * bz); }
  // Signed normal force, positive when repulsive; viscous damping makes it negative while two
  // spheres separate quickly.
  double normalForce() const { return (fnx * bx + fny * by + fnz * bz) / length(); }
  double tangentialForce() const { return std::sqrt(ftx * ftx + fty * fty + ftz * ftz); }
};

// Particles in id order; x and y folded into [0, L). Contacts sorted by (id[a], id[b]).
struct Snapshot {
  std::int64_t step = 0;
  double time = 0;     // tau
  double thetaDeg = 0; // tilt of gravity towards +x
  double gravity = 1;  // |g|, units of g
  double mu = 0.5;     // friction coefficient of the contact law, for zeta = F_t / (mu F_n)
  PeriodicBox box;
  std::vector<std::int32_t> id;
  std::vector<ParticleType> type;
  std::vector<double> x, y, z, vx, vy, vz, wx, wy, wz;
  std::vector<SnapshotContact> contacts;

  std::size_t size() const { return id.size(); }
  bool isMobile(std::size_t k) const { return type[k] == ParticleType::Mobile; }
  std::size_t mobileCount() const;
  // Appends a sphere; the caller keeps ids ascending (hand-built test configurations).
  void addParticle(std::int32_t pid, ParticleType t, double px, double py, double pz);
  // Appends a contact between indices a and b with the given normal and tangential force on a,
  // computing the branch vector and overlap from the positions (hand-built configurations).
  void addContact(std::uint32_t a, std::uint32_t b, double fn, double ftx, double fty, double ftz,
                  bool plastic = false);
};

// Reads the state after a step: positions, velocities and spins from the store, and for every
// touching pair the force of the last evaluation from sim.pairForces(), split by projecting it
// on the branch vector. Nothing in sim is modified and the contact law is not called.
Snapshot takeSnapshot(const Simulation& sim);

} // namespace chute
