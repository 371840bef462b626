// std::vector with 64-byte aligned storage: every column starts on a cache line and on an
// AVX-512 vector boundary, so SIMD loops over particles and pairs begin with aligned loads.
#pragma once

#include <cstddef>
#include <new>
#include <vector>

namespace chute {

template <class T, std::size_t Alignment = 64> struct AlignedAllocator {
  using value_type = T;
  AlignedAllocator() noexcept = default;
  template <class U> AlignedAllocator(const AlignedAllocator<U, Alignment>&) noexcept {}
  template <class U> struct rebind { using other = AlignedAllocator<U, Alignment>; };
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new (n * sizeof(T), std::align_val_t{Alignment}));
  }
  void deallocate(T* p, std::size_t) noexcept {
    ::operator delete (p, std::align_val_t{Alignment});
  }
  template <class U> bool operator==(const AlignedAllocator<U, Alignment>&) const noexcept {
    return true;
  }
};

template <class T> using AlignedVector = std::vector<T, AlignedAllocator<T>>;

// Resizes v to n; when it must grow past an earlier allocation, to an eighth more than n rather
// than to twice its capacity, as std::vector grows: an array as long as the pair list, whose
// length wanders by a few pairs from rebuild to rebuild, would otherwise keep up to twice what
// it uses. The first allocation is exact.
template <class V> void resizeWithHeadroom(V& v, std::size_t n) {
  if (n > v.capacity())
    v.reserve(v.capacity() == 0 ? n : n + n / 8);
  v.resize(n);
}

} // namespace chute
