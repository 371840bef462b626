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

} // namespace chute
