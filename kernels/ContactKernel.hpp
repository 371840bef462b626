// The kernel boundary: what every contact-force kernel computes, the per-pair arrays it leaves
// for the analysis, and the one call that the simulation makes.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

#include "model/ExternalForce.hpp"
#include "model/HertzHistoryForce.hpp"
#include "neighbours/ContactHistory.hpp"
#include "neighbours/VerletList.hpp"
#include "particles/ParticleStore.hpp"
#include "particles/PeriodicBox.hpp"

namespace chute {

// The force on i[k] and the torque on each member of every touching pair k of the last
// evaluation, stored compactly: for every list pair k, flag[k] is 1 where the pair touches, and
// then entry position[k] of fx .. tz is its force and torque. `active` and `blockTouching` are a
// kernel's own scratch, kept between steps so that the hot path allocates nothing.
struct PairForceArrays {
  AlignedVector<double> fx, fy, fz, tx, ty, tz;
  AlignedVector<std::uint32_t> active, flag, position;
  std::vector<std::uint32_t> blockTouching;
  AlignedVector<double> records; // per-sphere records for the touching test and the staging
  std::size_t touchingPairs = 0;
  void resize(std::size_t pairs);
  std::size_t bytes() const {
    return heapBytes(fx, fy, fz, tx, ty, tz, active, flag, position, blockTouching, records);
  }
};

// The kernels behind the boundary. Every kernel meets the same contract (below) and is tested
// against the reference at every thread count (tests/ContactKernelTest.cpp).
enum class ContactKernel {
  Blocked,   // production: SIMD law per block of the list, atomic-free block sum
  Reference, // the test oracle: one plain serial loop over the list in pair order
};
std::string_view kernelName(ContactKernel k);
std::optional<ContactKernel> kernelNamed(std::string_view name);

// The contact forces of a step. For every pair of the list the law is evaluated on its history,
// which is advanced (unless law.advance is 0, the set-up pass) or reset where the pair no longer
// touches; each touching pair's force is stored in `pairs`, and store.f and store.t are
// overwritten with the sums over each particle's pairs. With `external`, each particle's
// external forces (gravity, damping, the plate: ExternalForce) are then added, so that store.f
// and store.t hold the total. Every kernel gives the same history and pair forces bit for bit;
// the sums may differ in the last bits between kernels (their order differs), but each kernel's
// are the same for any thread count.
void computeContactForces(ContactKernel kernel, const ContactLaw& law, ParticleStore& store,
                          const PeriodicBox& box, const VerletList& list, ContactHistory& history,
                          PairForceArrays& pairs, const ExternalForce* external = nullptr);

// The production kernel (kernels/BlockedKernel.cpp) with the law in precision Real: double for
// the program; float only in bench/ (the mixed-precision study).
template <class Real>
void blockedContactForces(const ContactLaw& law, ParticleStore& store, const PeriodicBox& box,
                          const VerletList& list, ContactHistory& history, PairForceArrays& pairs,
                          const ExternalForce* external);

// The reference kernel (kernels/ReferenceKernel.cpp).
void referenceContactForces(const ContactLaw& law, ParticleStore& store, const PeriodicBox& box,
                            const VerletList& list, ContactHistory& history, PairForceArrays& pairs,
                            const ExternalForce* external);

} // namespace chute
