// Per-contact state (elastic tangential displacement, touching and plastic flags), stored in
// arrays parallel to the Verlet list and carried across rebuilds by persistent particle ids.
#pragma once

#include <cstdint>
#include <vector>

#include "neighbours/VerletList.hpp"
#include "particles/ParticleStore.hpp"

namespace chute {

struct ContactHistory {
  AlignedVector<double> sx, sy, sz; // Delta s_t of pair k, oriented as for the force on i[k]
  AlignedVector<double> touching;   // 1 while the spheres overlap, else 0
  AlignedVector<double> plastic;    // 1 while the contact sits on the Coulomb limit, else 0

  void resize(std::size_t pairs);
  std::size_t bytes() const { return heapBytes(sx, sy, sz, touching, plastic); }
  // Entry k becomes old entry from[k] (after the list was reordered the same way).
  void reorder(const std::vector<std::uint32_t>& from);
};

// The touching contacts of a list, keyed by (smaller id, larger id) with the shear oriented
// from the smaller id to the larger one, so the key survives any reordering of the slots.
class HistoryCarry {
public:
  void collect(const VerletList& list, const ContactHistory& history, const ParticleStore& store);
  // Fills history for a new list: carried entries where a pair persists, zero elsewhere.
  void apply(const VerletList& list, const ParticleStore& store, ContactHistory& history) const;
  std::size_t size() const { return key_.size(); }
  std::size_t bytes() const { return heapBytes(key_, sx_, sy_, sz_, plastic_); }

private:
  std::vector<std::uint64_t> key_;
  std::vector<double> sx_, sy_, sz_, plastic_;
};

} // namespace chute
