// Structure-of-arrays particle store: growth and reordering.
#include "particles/ParticleStore.hpp"

#include <algorithm>
#include <iterator>

#include <omp.h>

#include "model/Units.hpp"
#include "parallel/ThreadShare.hpp"

namespace chute {

namespace {
template <class V> void applyOrder(V& col, const std::vector<std::uint32_t>& order, V& scratch) {
  scratch.resize(col.size());
  for (std::size_t k = 0; k < order.size(); ++k)
    scratch[k] = col[order[k]];
  col.swap(scratch);
}
} // namespace

std::size_t ParticleStore::mobileCount() const {
  return static_cast<std::size_t>(
      std::count_if(invMass.begin(), invMass.end(), [](double im) { return im > 0.0; }));
}

void ParticleStore::reserve(std::size_t n) {
  for (auto* c : {&x, &y, &z, &vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz, &invMass})
    c->reserve(n);
  id.reserve(n);
  type.reserve(n);
}

void ParticleStore::add(std::int32_t pid, ParticleType t, double px, double py, double pz) {
  x.push_back(px);
  y.push_back(py);
  z.push_back(pz);
  for (auto* c : {&vx, &vy, &vz, &wx, &wy, &wz, &fx, &fy, &fz, &tx, &ty, &tz})
    c->push_back(0.0);
  invMass.push_back(t == ParticleType::Mobile ? 1.0 / kMass : 0.0);
  id.push_back(pid);
  type.push_back(t);
}

void ParticleStore::permute(const std::vector<std::uint32_t>& order) {
  // The 18 columns are independent gathers, shared out among the threads whole.
  AlignedVector<double>* const columns[] = {&x,  &y,  &z,  &vx, &vy, &vz, &wx, &wy,
                                            &wz, &fx, &fy, &fz, &tx, &ty, &tz, &invMass};
  constexpr std::ptrdiff_t kColumns = std::size(columns);
#pragma omp parallel
  {
    AlignedVector<double> scratch;
    const IndexRange share = threadShare(kColumns + 2, 1);
    for (std::ptrdiff_t c = share.begin; c < share.end; ++c)
      if (c < kColumns) {
        applyOrder(*columns[c], order, scratch);
      } else if (c == kColumns) {
        AlignedVector<std::int32_t> si;
        applyOrder(id, order, si);
      } else {
        std::vector<ParticleType> st;
        applyOrder(type, order, st);
      }
  }
}

} // namespace chute
