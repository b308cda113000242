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
#include <mutex>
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

/// Many small blocks on huge pages: CGAL's Compact_container (the Delaunay
/// triangulation's cells and vertices) allocates blocks that grow by a
/// constant number of items (~1.4 MB at a million cells), each from
/// operator new on small pages; their page faults and TLB misses were a
/// fifth of the insertion's CPU time (README, "Voronoi stage":
/// GLIBC_TUNABLES=glibc.malloc.hugetlb=1 took 22 to 17 s per million cells).
/// The arena hands out consecutive pieces of 32 MiB chunks that are
/// 32 MiB-aligned and advised for huge pages; a chunk is unmapped when the
/// last piece in it is freed (Compact_container frees its blocks all at
/// once, in clear() and its destructor), so the memory goes back to the
/// system at once. Pieces above a quarter chunk get a mapping of their own. Thread-safe
/// (one mutex; CGAL allocates a block per thousands of items).
class HugePageArena {
 public:
  static constexpr std::size_t kChunk = std::size_t{32} << 20, kAlign = 64;
  static constexpr std::size_t kLarge = kChunk / 4;
  /// The process's arena for `Tag` (never destroyed: blocks may outlive
  /// statics). Arrays freed at different times take different tags, so one
  /// kind's live pieces never hold a chunk of another kind's freed ones.
  template <class Tag = void>
  static HugePageArena& instance() {
    static HugePageArena* arena = new HugePageArena;
    return *arena;
  }
  void* allocate(std::size_t bytes) {
    bytes = round_up(bytes == 0 ? 1 : bytes, kAlign);
    if (bytes > kLarge) return map(round_up(bytes, kHuge), kHuge);
    std::lock_guard<std::mutex> lock(mutex_);
    if (!current_ || used_ + bytes > kChunk) {
      // A full chunk is left to its pieces: deallocate() unmaps it with the
      // last one (a chunk with none live is never current).
      current_ = static_cast<char*>(map(kChunk, kChunk));
      header(current_)->live = 0;
      used_ = kAlign;  // the chunk's header
    }
    void* p = current_ + used_;
    used_ += bytes;
    ++header(current_)->live;
    return p;
  }
  /// `bytes` as given to allocate().
  void deallocate(void* p, std::size_t bytes) noexcept {
    bytes = round_up(bytes == 0 ? 1 : bytes, kAlign);
    if (bytes > kLarge) {
      unmap(p, round_up(bytes, kHuge));
      return;
    }
    char* base = reinterpret_cast<char*>(reinterpret_cast<std::uintptr_t>(p) & ~(kChunk - 1));
    std::lock_guard<std::mutex> lock(mutex_);
    if (--header(base)->live != 0) return;
    // The current chunk too: its touched pages would stay resident (up to
    // 32 MiB that later arrays could not use).
    if (base == current_) current_ = nullptr;
    unmap(base, kChunk);
  }

 private:
  static constexpr std::size_t kHuge = std::size_t{2} << 20;
  struct Header {
    std::size_t live;  // pieces handed out and not yet freed
  };
  static_assert(sizeof(Header) <= kAlign);
  HugePageArena() = default;
  static std::size_t round_up(std::size_t n, std::size_t a) { return (n + a - 1) & ~(a - 1); }
  static Header* header(char* chunk) { return reinterpret_cast<Header*>(chunk); }
  /// `bytes` (a multiple of `align`, a power of two) at an `align` boundary.
  static void* map(std::size_t bytes, std::size_t align) {
#if defined(__linux__)
    if (bytes > static_cast<std::size_t>(-1) - align) throw std::bad_alloc();
    void* m =
        mmap(nullptr, bytes + align, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (m == MAP_FAILED) throw std::bad_alloc();
    // Trim to the aligned part (what a mapping of bytes + align always holds).
    const auto a = reinterpret_cast<std::uintptr_t>(m);
    const std::uintptr_t b = (a + align - 1) & ~(align - 1);
    if (b > a) munmap(m, b - a);
    if (align - (b - a) > 0) munmap(reinterpret_cast<void*>(b + bytes), align - (b - a));
    void* p = reinterpret_cast<void*>(b);
    advise_huge_pages(p, bytes);
    return p;
#else
    void* p = std::aligned_alloc(align, bytes);
    if (!p) throw std::bad_alloc();
    return p;
#endif
  }
  static void unmap(void* p, std::size_t bytes) noexcept {
#if defined(__linux__)
    munmap(p, bytes);
#else
    (void)bytes;
    std::free(p);
#endif
  }
  std::mutex mutex_;
  char* current_ = nullptr;  // the chunk new pieces come from
  std::size_t used_ = 0;     // bytes of it handed out (header included)
};

/// A stateless allocator on HugePageArena::instance<Tag>() (for containers
/// that allocate many small blocks: CGAL's Compact_container, the Voronoi
/// walk's per-block buffers).
template <class T, class Tag = void>
struct HugePageArenaAllocator {
  using value_type = T;
  template <class U>
  struct rebind {
    using other = HugePageArenaAllocator<U, Tag>;
  };
  HugePageArenaAllocator() = default;
  template <class U>
  HugePageArenaAllocator(const HugePageArenaAllocator<U, Tag>&) noexcept {}
  T* allocate(std::size_t n) {
    static_assert(alignof(T) <= HugePageArena::kAlign, "over-aligned type");
    if (n > static_cast<std::size_t>(-1) / (2 * sizeof(T))) throw std::bad_array_new_length();
    return static_cast<T*>(HugePageArena::instance<Tag>().allocate(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept {
    HugePageArena::instance<Tag>().deallocate(p, n * sizeof(T));
  }
  template <class U>
  bool operator==(const HugePageArenaAllocator<U, Tag>&) const noexcept {
    return true;
  }
  template <class U>
  bool operator!=(const HugePageArenaAllocator<U, Tag>&) const noexcept {
    return false;
  }
};

/// A vector on an arena of its own kind (HugePageArenaAllocator).
template <class T, class Tag>
using ArenaVector = std::vector<T, HugePageArenaAllocator<T, Tag>>;

/// A vector of n copies of `value` on huge pages (see reserve_huge_pages).
template <class T>
std::vector<T> huge_page_vector(std::size_t n, const T& value = T()) {
  std::vector<T> v;
  reserve_huge_pages(v, n);
  v.assign(n, value);
  return v;
}

}  // namespace urbanvoro
