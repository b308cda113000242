#pragma once
// A heap whose addresses depend only on what was allocated inside it, for
// code whose result depends on the order of memory addresses.
//
// CGAL 5.5's corefinement breaks ties by address (its face and edge boxes
// carry ID_FROM_BOX_ADDRESS ids, Corefinement/intersection_impl.h; its
// containers of handles sort by pointer), so the Boolean result's
// triangulation follows the relative position of blocks that glibc's malloc
// hands out — which depends on everything the process allocated before,
// down to the length of the input file's path: `urbanvoro assemble
// Delft_lod12.obj` gave three different domains (by md5) for three spellings
// of the same file's path. In one thread and on a fresh heap of its own the
// sequence of allocations, and so every address relative to the heap's
// start, is the same on every run.
#include <cstddef>

namespace urbanvoro {

/// While an object of this class lives, `operator new` on the thread that
/// made it allocates from a private heap started fresh for it (a reserved
/// region; blocks in size classes, freed ones reused last-in first-out).
/// Blocks may be freed on any thread and after the scope has ended; the
/// region is returned to the system when its last block is freed. Scopes
/// nest (the inner one has a heap of its own). With a sanitizer, or where
/// the region cannot be reserved, the scope changes nothing.
class DeterministicHeapScope {
 public:
  DeterministicHeapScope();
  ~DeterministicHeapScope();
  DeterministicHeapScope(const DeterministicHeapScope&) = delete;
  DeterministicHeapScope& operator=(const DeterministicHeapScope&) = delete;

  /// Whether operator new on this thread allocates from such a heap now.
  static bool active();
  /// Blocks allocated in this scope's heap and not yet freed.
  std::size_t live_blocks() const;
  /// Private heaps reserved in the process now (a heap outlives its scope
  /// while blocks of it are still allocated).
  static int reserved_heaps();

 private:
  int region_;    // index into the process's table of regions; -1 = inactive
  int previous_;  // the thread's region before this scope
};

}  // namespace urbanvoro
