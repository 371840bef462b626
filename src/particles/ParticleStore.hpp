// Structure-of-arrays store of all spheres, mobile and frozen bed, with persistent ids.
#pragma once

#include <cstdint>
#include <vector>

#include "particles/AlignedVector.hpp"
#include "particles/HeapBytes.hpp"

namespace chute {

enum class ParticleType : std::uint8_t { Mobile = 1, Bed = 2 }; // LAMMPS atom types

// Columns are indexed by array slot; the slot order changes at every Morton reorder, the id
// never does. Frozen bed spheres carry invMass = 0, which keeps them immobile in the integrator
// without a branch; in the contact law they count as mass m or as infinitely heavy, as
// ContactLaw::bedInvMass says.
struct ParticleStore {
  AlignedVector<double> x, y, z;
  AlignedVector<double> vx, vy, vz;
  AlignedVector<double> wx, wy, wz; // angular velocity
  AlignedVector<double> fx, fy, fz;
  AlignedVector<double> tx, ty, tz; // torque
  AlignedVector<double> invMass;
  AlignedVector<std::int32_t> id;
  std::vector<ParticleType> type;

  std::size_t size() const { return id.size(); }
  std::size_t mobileCount() const;

  // Appends a sphere at rest. Ids are assigned by the caller and must be unique.
  void add(std::int32_t pid, ParticleType t, double px, double py, double pz);
  void reserve(std::size_t n);
  // Reorders every column so that new slot k holds what old slot order[k] held.
  void permute(const std::vector<std::uint32_t>& order);
  bool isMobile(std::size_t k) const { return invMass[k] > 0.0; }
  std::size_t bytes() const {
    return heapBytes(x, y, z, vx, vy, vz, wx, wy, wz, fx, fy, fz, tx, ty, tz, invMass, id, type);
  }
};

} // namespace chute
