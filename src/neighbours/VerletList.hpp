// Half Verlet list (each pair once) with a skin, stored as flat pair arrays sorted by colour: no
// particle appears twice within a colour, so a colour's forces can be added without atomics.
#pragma once

#include <cstdint>
#include <vector>

#include "neighbours/MortonCellList.hpp"
#include "particles/AlignedVector.hpp"
#include "particles/ParticleStore.hpp"
#include "particles/PeriodicBox.hpp"

namespace chute {

struct VerletList {
  // Pair k joins slots i[k] < j[k]. Bed-bed pairs are left out: frozen spheres exert nothing on
  // each other that matters.
  AlignedVector<std::uint32_t> i, j;
  // Colour c is pairs [colourBegin[c], colourBegin[c+1]), sorted by i then j; within a colour
  // every slot occurs at most once.
  std::vector<std::uint32_t> colourBegin;

  std::size_t size() const { return i.size(); }
  std::size_t colours() const { return colourBegin.empty() ? 0 : colourBegin.size() - 1; }

  // Rebuilds from a freshly sorted cell list: every pair closer than cutoff (nearest image).
  // The result does not depend on the number of threads.
  void build(const ParticleStore& store, const PeriodicBox& box, const MortonCellList& cells,
             double cutoff);
  // Colours the pairs (for n slots) and sorts them by colour. The colouring is a function of the
  // set of pairs alone, whatever their order on entry, so a list restored from a checkpoint
  // gets back exactly its colours. Returns the permutation: pair k now was pair from[k].
  std::vector<std::uint32_t> colour(std::size_t n);
};

} // namespace chute
