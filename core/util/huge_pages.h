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

/// A vector of n copies of `value` on huge pages (see reserve_huge_pages).
template <class T>
std::vector<T> huge_page_vector(std::size_t n, const T& value = T()) {
  std::vector<T> v;
  reserve_huge_pages(v, n);
  v.assign(n, value);
  return v;
}

}  // namespace urbanvoro
