// The deterministic heap of deterministic_heap.h, and the program's global
// operator new/delete, which use it on a thread inside a
// DeterministicHeapScope and malloc/free everywhere else. This file is linked
// into every program that uses assembly (assemble() makes a scope, which
// pulls this object file out of the static library); replacing the global
// operators is how a C++ program changes where standard containers and
// CGAL's Compact_container allocate without touching their code.
#include "core/util/deterministic_heap.h"

#include <atomic>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

// A sanitizer's own allocator finds use-after-free and leaks; under it the
// scope changes nothing (the result may then depend on the heap's history,
// as it did before).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define URBANVORO_DETERMINISTIC_HEAP 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define URBANVORO_DETERMINISTIC_HEAP 0
#endif
#endif
#if !defined(URBANVORO_DETERMINISTIC_HEAP)
#if defined(__linux__)
#define URBANVORO_DETERMINISTIC_HEAP 1
#else
#define URBANVORO_DETERMINISTIC_HEAP 0
#endif
#endif

namespace urbanvoro {
namespace {

#if URBANVORO_DETERMINISTIC_HEAP
// Address space only: pages are made writable as the heap grows, and a
// PROT_NONE reservation counts against no memory limit.
constexpr std::size_t kReserve = std::size_t{64} << 30;
constexpr std::size_t kCommitStep = std::size_t{16} << 20;
constexpr int kMaxRegions = 16;
// Each block starts with a header holding its size class; 16 bytes keep the
// block aligned as malloc's (__STDCPP_DEFAULT_NEW_ALIGNMENT__ on x86-64).
constexpr std::size_t kHeader = 16;
constexpr int kSmallBins = 64;          // 16, 32, ..., 1024 bytes
constexpr int kBins = kSmallBins + 26;  // then 2 KiB, 4 KiB, ..., 2^36 bytes

int bin_of(std::size_t n) {
  if (n <= 1024) return n == 0 ? 0 : static_cast<int>((n + 15) / 16) - 1;
  const int ceil_log2 = 64 - __builtin_clzll(static_cast<unsigned long long>(n - 1));
  return kSmallBins + (ceil_log2 - 11);
}

std::size_t bin_bytes(int bin) {
  return bin < kSmallBins ? static_cast<std::size_t>(bin + 1) * 16
                          : std::size_t{1} << (bin - kSmallBins + 11);
}

// Everything here is constant-initialised, so operator new may run before
// any dynamic initialisation (other translation units allocate at start-up).
struct Region {
  std::atomic<std::uintptr_t> begin{0}, end{0};  // [begin, end) while reserved
  std::atomic<std::size_t> live{0};
  std::mutex mutex;   // frees may come from any thread
  bool open = false;  // a scope still allocates here
  char* bump = nullptr;
  char* committed = nullptr;
  void* free_list[kBins] = {};
};

Region g_regions[kMaxRegions];
std::atomic<int> g_reserved{0};  // regions reserved now (0: deletes skip the lookup)
std::mutex g_table;              // claiming a free slot
thread_local int t_region = -1;

// Caller holds r.mutex.
void release(Region& r) {
  const std::uintptr_t b = r.begin.load(std::memory_order_relaxed);
  if (b == 0) return;
  r.begin.store(0, std::memory_order_release);
  r.end.store(0, std::memory_order_release);
  munmap(reinterpret_cast<void*>(b), kReserve);
  r.bump = r.committed = nullptr;
  std::memset(r.free_list, 0, sizeof r.free_list);
  g_reserved.fetch_sub(1, std::memory_order_relaxed);
}

void* region_allocate(Region& r, std::size_t n) {
  const int bin = bin_of(n);
  if (bin >= kBins) return nullptr;
  std::lock_guard<std::mutex> lock(r.mutex);
  void* p = r.free_list[bin];
  if (p != nullptr) {
    r.free_list[bin] = *static_cast<void**>(p);
  } else {
    const std::size_t total = kHeader + bin_bytes(bin);
    char* const end = reinterpret_cast<char*>(r.end.load(std::memory_order_relaxed));
    if (total > static_cast<std::size_t>(end - r.bump)) return nullptr;
    if (total > static_cast<std::size_t>(r.committed - r.bump)) {
      std::size_t grow =
          (total - static_cast<std::size_t>(r.committed - r.bump) + kCommitStep - 1) / kCommitStep *
          kCommitStep;
      if (grow > static_cast<std::size_t>(end - r.committed))
        grow = static_cast<std::size_t>(end - r.committed);
      if (mprotect(r.committed, grow, PROT_READ | PROT_WRITE) != 0) return nullptr;
      r.committed += grow;
    }
    char* h = r.bump;
    r.bump += total;
    *reinterpret_cast<std::uint32_t*>(h) = static_cast<std::uint32_t>(bin);
    p = h + kHeader;
  }
  r.live.fetch_add(1, std::memory_order_relaxed);
  return p;
}

Region* region_of(const void* p) {
  if (g_reserved.load(std::memory_order_acquire) == 0) return nullptr;
  const auto a = reinterpret_cast<std::uintptr_t>(p);
  for (Region& r : g_regions) {
    const std::uintptr_t b = r.begin.load(std::memory_order_acquire);
    if (b != 0 && a >= b && a < r.end.load(std::memory_order_relaxed)) return &r;
  }
  return nullptr;
}

void region_free(Region& r, void* p) {
  const int bin =
      static_cast<int>(*reinterpret_cast<const std::uint32_t*>(static_cast<char*>(p) - kHeader));
  std::lock_guard<std::mutex> lock(r.mutex);
  *static_cast<void**>(p) = r.free_list[bin];
  r.free_list[bin] = p;
  if (r.live.fetch_sub(1, std::memory_order_relaxed) == 1 && !r.open) release(r);
}

void* allocate(std::size_t n) {
  if (t_region >= 0)
    if (void* p = region_allocate(g_regions[t_region], n)) return p;
  for (;;) {
    if (void* p = std::malloc(n != 0 ? n : 1)) return p;
    std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) throw std::bad_alloc();
    handler();
  }
}

void* allocate_aligned(std::size_t n, std::align_val_t al) {
  const auto a = static_cast<std::size_t>(al);
  if (a <= kHeader) return allocate(n);  // every block is aligned to kHeader
  const std::size_t rounded = (n + a - 1) / a * a;
  for (;;) {
    if (void* p = std::aligned_alloc(a, rounded != 0 ? rounded : a)) return p;
    std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) throw std::bad_alloc();
    handler();
  }
}

void deallocate(void* p) noexcept {
  if (p == nullptr) return;
  if (Region* r = region_of(p)) {
    region_free(*r, p);
    return;
  }
  std::free(p);
}
#endif

}  // namespace

DeterministicHeapScope::DeterministicHeapScope() : region_(-1), previous_(-1) {
#if URBANVORO_DETERMINISTIC_HEAP
  previous_ = t_region;
  std::lock_guard<std::mutex> table(g_table);
  for (int i = 0; i < kMaxRegions; ++i) {
    Region& r = g_regions[i];
    std::lock_guard<std::mutex> lock(r.mutex);
    if (r.open || r.begin.load(std::memory_order_relaxed) != 0) continue;
    void* base =
        mmap(nullptr, kReserve, PROT_NONE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    if (base == MAP_FAILED) return;  // no address space: allocate as before
    r.bump = r.committed = static_cast<char*>(base);
    std::memset(r.free_list, 0, sizeof r.free_list);
    r.live.store(0, std::memory_order_relaxed);
    r.open = true;
    r.end.store(reinterpret_cast<std::uintptr_t>(base) + kReserve, std::memory_order_relaxed);
    r.begin.store(reinterpret_cast<std::uintptr_t>(base), std::memory_order_release);
    g_reserved.fetch_add(1, std::memory_order_release);
    region_ = i;
    t_region = i;
    return;
  }
#endif
}

DeterministicHeapScope::~DeterministicHeapScope() {
#if URBANVORO_DETERMINISTIC_HEAP
  t_region = previous_;
  if (region_ < 0) return;
  Region& r = g_regions[region_];
  std::lock_guard<std::mutex> lock(r.mutex);
  r.open = false;
  if (r.live.load(std::memory_order_relaxed) == 0) release(r);
#endif
}

bool DeterministicHeapScope::active() {
#if URBANVORO_DETERMINISTIC_HEAP
  return t_region >= 0;
#else
  return false;
#endif
}

int DeterministicHeapScope::reserved_heaps() {
#if URBANVORO_DETERMINISTIC_HEAP
  return g_reserved.load(std::memory_order_acquire);
#else
  return 0;
#endif
}

std::size_t DeterministicHeapScope::live_blocks() const {
#if URBANVORO_DETERMINISTIC_HEAP
  if (region_ >= 0) return g_regions[region_].live.load(std::memory_order_relaxed);
#endif
  return 0;
}

}  // namespace urbanvoro

#if URBANVORO_DETERMINISTIC_HEAP
// The global allocation functions ([new.delete]); every form, so that a
// block always goes back to the allocator it came from.
void* operator new(std::size_t n) {
  return urbanvoro::allocate(n);
}
void* operator new[](std::size_t n) {
  return urbanvoro::allocate(n);
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return urbanvoro::allocate(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return urbanvoro::allocate(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t n, std::align_val_t a) {
  return urbanvoro::allocate_aligned(n, a);
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return urbanvoro::allocate_aligned(n, a);
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  try {
    return urbanvoro::allocate_aligned(n, a);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  try {
    return urbanvoro::allocate_aligned(n, a);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept {
  urbanvoro::deallocate(p);
}
void operator delete[](void* p) noexcept {
  urbanvoro::deallocate(p);
}
void operator delete(void* p, std::size_t) noexcept {
  urbanvoro::deallocate(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  urbanvoro::deallocate(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  urbanvoro::deallocate(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  urbanvoro::deallocate(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  urbanvoro::deallocate(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  urbanvoro::deallocate(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  urbanvoro::deallocate(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  urbanvoro::deallocate(p);
}
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  urbanvoro::deallocate(p);
}
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  urbanvoro::deallocate(p);
}
#endif
