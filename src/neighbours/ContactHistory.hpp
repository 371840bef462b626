// Per-contact state (elastic tangential displacement, touching and plastic flags), stored in
// arrays parallel to the Verlet list and carried across rebuilds and reorders.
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

// The touching contacts of a list, carried to the next list: recorded by the slots of their
// spheres (the shear oriented as for the force on the first), then found in the new list by the
// slots those spheres have after the rebuild's reorder, among the few partners of the smaller.
class HistoryCarry {
public:
  void collect(const VerletList& list, const ContactHistory& history);
  // Fills history for a new list: carried entries where a contact persists, zero elsewhere.
  // `order` is the reorder of the rebuild (new slot k held old slot order[k]), or null when the
  // slots did not move.
  void apply(const VerletList& list, const std::vector<std::uint32_t>* order,
             ContactHistory& history);
  std::size_t size() const { return a_.size(); }
  std::size_t bytes() const { return heapBytes(a_, b_, newSlot_, sx_, sy_, sz_, plastic_); }

private:
  std::vector<std::uint32_t> a_, b_, newSlot_;
  std::vector<double> sx_, sy_, sz_, plastic_;
};

} // namespace chute
