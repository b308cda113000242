#pragma once
// Large arrays that are filled once (the Voronoi stage's per-tet and
// per-face arrays): backed by transparent huge pages where the kernel
// offers them on request (Linux THP in "madvise" mode, Debian's default).
// First touching fresh memory costs one page fault per 4 KiB page; on the
// project's virtual machine those faults were a third of the dual's CPU
// time (README, "Voronoi stage"). Only a hint: without THP nothing changes,
// and the contents are the same either way.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace urbanvoro {

/// Asks for huge pages on the 2 MiB-aligned part of [p, p + bytes) that has
/// not been touched yet (already-faulted pages stay as they are).
inline void advise_huge_pages(void* p, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  if (bytes < 2 * kHuge) return;
  const auto a = reinterpret_cast<std::uintptr_t>(p);
  const std::uintptr_t b = (a + kHuge - 1) & ~(kHuge - 1), e = (a + bytes) & ~(kHuge - 1);
  if (e > b) madvise(reinterpret_cast<void*>(b), e - b, MADV_HUGEPAGE);
#else
  (void)p;
  (void)bytes;
#endif
}

/// v.reserve(n) with the new storage advised for huge pages before it is
/// first written; call on an empty vector, then resize/assign/push_back.
template <class T, class A>
void reserve_huge_pages(std::vector<T, A>& v, std::size_t n) {
  v.reserve(n);
  advise_huge_pages(v.data(), v.capacity() * sizeof(T));
}

/// For arrays the Voronoi stage owns: blocks of 4 MiB and more start on a
/// 2 MiB boundary and are advised as a whole (a std::vector's storage can
/// only be advised from its first boundary on, which leaves up to 2 MiB at
/// each end on small pages). Smaller blocks come from operator new.
template <class T>
struct HugePageAllocator {
  using value_type = T;
  static constexpr std::size_t kHuge = std::size_t{2} << 20, kThreshold = 2 * kHuge;
  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T) - kHuge) throw std::bad_array_new_length();
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kThreshold) return static_cast<T*>(::operator new(bytes));
    const std::size_t rounded = (bytes + kHuge - 1) & ~(kHuge - 1);
    void* p = std::aligned_alloc(kHuge, rounded);
    if (!p) throw std::bad_alloc();
    advise_huge_pages(p, rounded);
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    if (n * sizeof(T) < kThreshold)
      ::operator delete(p);
    else
      std::free(p);
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const noexcept {
    return true;
  }
  template <class U>
  bool operator!=(const HugePageAllocator<U>&) const noexcept {
    return false;
  }
};

/// A vector on huge pages from its first element (HugePageAllocator).
template <class T>
using HugePageVector = std::vector<T, HugePageAllocator<T>>;

/// A vector of n copies of `value` on huge pages (see reserve_huge_pages).
template <class T>
std::vector<T> huge_page_vector(std::size_t n, const T& value = T()) {
  std::vector<T> v;
  reserve_huge_pages(v, n);
  v.assign(n, value);
  return v;
}

}  // namespace urbanvoro
