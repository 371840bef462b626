// Half Verlet list (each pair once) with a skin, stored as flat pair arrays in blocks, so that
// forces can be summed onto particles in parallel without atomics.
#pragma once

#include <cstdint>
#include <vector>

#include "neighbours/CellList.hpp"
#include "particles/AlignedVector.hpp"
#include "particles/ParticleStore.hpp"
#include "particles/PeriodicBox.hpp"

namespace chute {

struct VerletList {
  // Pair k joins slots i[k] < j[k]. Bed-bed pairs are left out: frozen spheres exert nothing on
  // each other that matters.
  AlignedVector<std::uint32_t> i, j;
  // The layout of the atomic-free parallel sum. Block b is slots [b blockSlots, (b+1)
  // blockSlots) and owns the pairs whose first member it holds, pairs [blockPairBegin[b],
  // blockPairBegin[b+1]); a thread that takes a block writes only that block's particles, so
  // blocks run in parallel. A pair whose second member lies in a later block (a cross pair)
  // leaves that member's share to the second member's block, in a second pass: the cross pairs
  // reaching into block b are crossPairs[crossBegin[b] .. crossBegin[b+1]), ascending.
  // Pairs are in canonical (i, j) order. The block size depends on the number of slots alone
  // (not on the thread count), so it fixes every summation order. Slots are in cell order, so a
  // block is a compact piece of the pile whose data stay in cache: whole rows of cells in row
  // order (about two cell layers in the 20 x 10 d box, a strip of rows in wider ones), a blob
  // along the Morton curve. Small systems get smaller blocks, so that there are at least 16 to
  // share between threads.
  static std::size_t blockSlotsFor(std::size_t n);
  std::size_t blockSlots = 512;
  std::vector<std::uint32_t> blockPairBegin, crossBegin, crossPairs;
  // The pairs whose first member is slot a: [firstBegin[a], firstBegin[a + 1]).
  std::vector<std::uint32_t> firstBegin;

  std::size_t size() const { return i.size(); }
  std::size_t bytes() const; // heap memory held, build scratch included
  std::size_t blocks() const { return blockPairBegin.empty() ? 0 : blockPairBegin.size() - 1; }

  // Rebuilds from a freshly sorted or binned cell list: every pair closer than cutoff (nearest
  // image), in canonical order. The result does not depend on the number of threads.
  void build(const ParticleStore& store, const PeriodicBox& box, const CellList& cells,
             double cutoff);
  // Sorts the pairs (for n slots) into canonical order and indexes their blocks. The result is a
  // function of the set of pairs alone, whatever their order on entry, so a list restored from
  // a checkpoint gets back exactly its order. Returns the permutation: pair k now was pair
  // from[k].
  std::vector<std::uint32_t> arrangeInBlocks(std::size_t n);

private:
  // Indexes the blocks and cross pairs of pairs already in canonical order (firstBegin set).
  void indexBlocks(std::size_t n);
  // Kept between builds, so that a rebuild allocates (and page-faults) nothing new but the
  // few dozen candidates of a cell.
  struct BuildScratch {
    std::vector<std::vector<std::uint32_t>> found; // per thread: partners of its spheres
    std::vector<std::uint32_t> partners;           // by slot: number of partners
    std::vector<std::uint32_t> where;   // by cell-list place: start of its partners in found
    std::vector<std::uint32_t> rowPart; // by row of cells: the thread part holding its partners
    // indexBlocks: per thread and destination block, where the thread's next cross pair goes
    std::vector<std::uint32_t> crossPlace;
  } scratch_;
};

} // namespace chute
