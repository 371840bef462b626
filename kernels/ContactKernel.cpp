// The one entry of the kernel boundary: names of the kernels and the dispatch to them.
#include "kernels/ContactKernel.hpp"

namespace chute {

void PairForceArrays::resize(std::size_t pairs) {
  for (auto* c : {&fx, &fy, &fz, &tx, &ty, &tz})
    resizeWithHeadroom(*c, pairs);
  resizeWithHeadroom(active, pairs);
  resizeWithHeadroom(flag, pairs);
  resizeWithHeadroom(position, pairs);
}

std::string_view kernelName(ContactKernel k) {
  return k == ContactKernel::Reference ? "reference" : "blocked";
}

std::optional<ContactKernel> kernelNamed(std::string_view name) {
  for (const ContactKernel k : {ContactKernel::Blocked, ContactKernel::Reference})
    if (kernelName(k) == name)
      return k;
  return std::nullopt;
}

void computeContactForces(ContactKernel kernel, const ContactLaw& law, ParticleStore& store,
                          const PeriodicBox& box, const VerletList& list, ContactHistory& history,
                          PairForceArrays& pairs, const ExternalForce* external) {
  pairs.resize(list.size());
  if (kernel == ContactKernel::Reference)
    referenceContactForces(law, store, box, list, history, pairs, external);
  else
    blockedContactForces<double>(law, store, box, list, history, pairs, external);
}

} // namespace chute
