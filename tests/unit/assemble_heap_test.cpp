// The private heap assembly runs on (core/util/deterministic_heap.h): the
// same allocations give the same addresses relative to each other whatever
// the process allocated before, which is what makes CGAL's address-ordered
// ties, and so the assembled domain, independent of the input file's path.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <list>
#include <map>
#include <memory>
#include <thread>
#include <vector>

#include "core/util/deterministic_heap.h"

namespace urbanvoro {
namespace {

// A mix of what assembly allocates: growing vectors, map and list nodes,
// blocks freed in between. Returns each block's address relative to the
// first one.
std::vector<std::intptr_t> relative_addresses_of_a_fixed_workload() {
  std::vector<std::intptr_t> at;
  std::vector<std::unique_ptr<std::vector<int>>> keep;
  std::map<int, std::vector<char>> nodes;
  std::list<double> chain;
  const auto first =
      reinterpret_cast<std::intptr_t>(keep.emplace_back(new std::vector<int>(7)).get());
  for (int i = 0; i < 400; ++i) {
    keep.emplace_back(new std::vector<int>(static_cast<std::size_t>(1 + (i * 37) % 300)));
    nodes[i].resize(static_cast<std::size_t>(16 + (i * 13) % 90));
    chain.push_back(i);
    if (i % 3 == 0) keep[static_cast<std::size_t>(i / 2)].reset();  // frees in between
    at.push_back(reinterpret_cast<std::intptr_t>(keep.back()->data()) - first);
    at.push_back(reinterpret_cast<std::intptr_t>(nodes[i].data()) - first);
    at.push_back(reinterpret_cast<std::intptr_t>(&chain.back()) - first);
  }
  return at;
}

// Leaves freed blocks of the workload's sizes scattered over malloc's heap,
// as a long input path or an earlier file read does.
std::vector<void*> scatter_the_heap(int seed) {
  std::vector<void*> live;
  std::srand(static_cast<unsigned>(seed));
  for (int i = 0; i < 3000; ++i) {
    void* p = std::malloc(static_cast<std::size_t>(8 + std::rand() % 1500));
    if (std::rand() % 2)
      live.push_back(p);
    else
      std::free(p);
  }
  return live;
}

TEST(DeterministicHeap, SameAllocationsGiveTheSameRelativeAddressesWhateverCameBefore) {
  if (!DeterministicHeapScope().active()) GTEST_SKIP() << "no private heap (sanitizer build)";
  std::vector<std::intptr_t> a, b, plain_a, plain_b;
  {
    std::vector<void*> history = scatter_the_heap(1);
    plain_a = relative_addresses_of_a_fixed_workload();
    DeterministicHeapScope heap;
    ASSERT_TRUE(DeterministicHeapScope::active());
    a = relative_addresses_of_a_fixed_workload();
    for (void* p : history) std::free(p);
  }
  {
    std::vector<void*> history = scatter_the_heap(2);
    plain_b = relative_addresses_of_a_fixed_workload();
    DeterministicHeapScope heap;
    b = relative_addresses_of_a_fixed_workload();
    for (void* p : history) std::free(p);
  }
  EXPECT_EQ(a, b);
  // The control: on malloc's heap the two histories do give the workload
  // different layouts, so the equality above is the private heap's doing.
  EXPECT_NE(plain_a, plain_b);
}

TEST(DeterministicHeap, BlocksFreedLaterOrOnAnotherThreadGoBackAndTheHeapIsReleased) {
  if (!DeterministicHeapScope().active()) GTEST_SKIP() << "no private heap (sanitizer build)";
  const int before = DeterministicHeapScope::reserved_heaps();
  std::vector<int>* survivor = nullptr;
  {
    DeterministicHeapScope heap;
    EXPECT_EQ(DeterministicHeapScope::reserved_heaps(), before + 1);
    survivor = new std::vector<int>(100000, 7);
    auto* temporary = new std::vector<int>(1000, 1);
    EXPECT_EQ(heap.live_blocks(), 4u);  // two vectors and their buffers
    delete temporary;
    EXPECT_EQ(heap.live_blocks(), 2u);
    // Another thread allocates on malloc's heap while the scope is open here.
    std::thread([] {
      EXPECT_FALSE(DeterministicHeapScope::active());
      delete new int(3);
    }).join();
  }
  EXPECT_FALSE(DeterministicHeapScope::active());
  // Still reserved: the survivor lives in it.
  EXPECT_EQ(DeterministicHeapScope::reserved_heaps(), before + 1);
  EXPECT_EQ((*survivor)[99999], 7);
  std::thread([&] { delete survivor; }).join();
  EXPECT_EQ(DeterministicHeapScope::reserved_heaps(), before);
}

TEST(DeterministicHeap, NestedScopesHaveHeapsOfTheirOwnAndLargeOrOveralignedBlocksWork) {
  if (!DeterministicHeapScope().active()) GTEST_SKIP() << "no private heap (sanitizer build)";
  DeterministicHeapScope outer;
  std::vector<double> big(std::size_t{3} << 20, 1.5);  // 24 MiB: more than one commit step
  EXPECT_EQ(big.back(), 1.5);
  {
    DeterministicHeapScope inner;
    EXPECT_EQ(inner.live_blocks(), 0u);
    std::vector<int> v(10);
    EXPECT_EQ(inner.live_blocks(), 1u);
    struct alignas(64) Line {
      char c[64];
    };
    std::unique_ptr<Line> line(new Line);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(line.get()) % 64, 0u);
    EXPECT_EQ(inner.live_blocks(), 1u);  // over-aligned blocks come from malloc
  }
  EXPECT_TRUE(DeterministicHeapScope::active());
  EXPECT_EQ(outer.live_blocks(), 1u);
  std::vector<char> empty_then_grown;
  empty_then_grown.reserve(0);
  delete[] new char[0];  // a zero-size block is a block
  EXPECT_EQ(outer.live_blocks(), 1u);
}

}  // namespace
}  // namespace urbanvoro
