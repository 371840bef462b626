// The heap memory a structure holds (capacities, not sizes), for the bytes-per-particle figures.
#pragma once

#include <cstddef>
#include <vector>

namespace chute {

template <class... C> std::size_t heapBytes(const C&... c) {
  return (std::size_t{0} + ... + (c.capacity() * sizeof(typename C::value_type)));
}

template <class T, class A> std::size_t heapBytes(const std::vector<std::vector<T>, A>& vv) {
  std::size_t b = vv.capacity() * sizeof(std::vector<T>);
  for (const auto& v : vv)
    b += heapBytes(v);
  return b;
}

} // namespace chute
