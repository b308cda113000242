// The huge-page arena under the sequential Delaunay triangulation's cells and
// vertices (core/util/huge_pages.h, HugePageArena): pieces never overlap,
// keep their contents, are aligned, memory goes back when the last piece of
// a chunk is freed, and (where the kernel offers transparent huge pages on
// request) the pieces lie on huge pages.
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <list>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/util/huge_pages.h"

namespace urbanvoro {
namespace {

struct Piece {
  unsigned char* p;
  std::size_t bytes;
  unsigned char fill;
};

// Pieces of the sizes CGAL's Compact_container asks for (blocks growing by
// a constant) and a few odd ones, filled with distinct bytes, freed in a
// shuffled order: a wrong offset or an early unmap shows as a changed byte
// (or a crash).
TEST(VoronoiSpeedArena, PiecesAreDisjointAlignedAndKeepTheirContents) {
  HugePageArenaAllocator<unsigned char> alloc;
  std::vector<Piece> pieces;
  std::mt19937 rng(3);
  for (std::size_t i = 0; i < 400; ++i) {
    const std::size_t bytes = i % 7 == 0 ? 1 + rng() % 200 : (14 + 16 * i) * 88;
    Piece pc{alloc.allocate(bytes), bytes, static_cast<unsigned char>(i * 37 + 1)};
    ASSERT_EQ(reinterpret_cast<std::uintptr_t>(pc.p) % HugePageArena::kAlign, 0u);
    std::memset(pc.p, pc.fill, bytes);
    pieces.push_back(pc);
  }
  // One piece above a quarter chunk: a mapping of its own.
  const std::size_t big = HugePageArena::kChunk / 2 + 12345;
  Piece large{alloc.allocate(big), big, 0xab};
  std::memset(large.p, large.fill, big);
  pieces.push_back(large);

  std::vector<std::pair<std::uintptr_t, std::uintptr_t>> ranges;
  for (const Piece& pc : pieces)
    ranges.emplace_back(reinterpret_cast<std::uintptr_t>(pc.p),
                        reinterpret_cast<std::uintptr_t>(pc.p) + pc.bytes);
  std::sort(ranges.begin(), ranges.end());
  for (std::size_t i = 1; i < ranges.size(); ++i)
    EXPECT_LE(ranges[i - 1].second, ranges[i].first) << "pieces " << i - 1 << " and " << i;

  std::shuffle(pieces.begin(), pieces.end(), rng);
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    // Every piece not yet freed still holds its bytes.
    for (std::size_t j = i; j < pieces.size(); ++j) {
      const Piece& pc = pieces[j];
      ASSERT_EQ(pc.p[0], pc.fill);
      ASSERT_EQ(pc.p[pc.bytes / 2], pc.fill);
      ASSERT_EQ(pc.p[pc.bytes - 1], pc.fill);
    }
    alloc.deallocate(pieces[i].p, pieces[i].bytes);
  }
}

// When the last piece of a chunk is freed, the chunk goes back to the system,
// the one new pieces come from included: a freed triangulation's pages must
// not stay resident while the dual's arrays are filled (peak memory).
TEST(VoronoiSpeedArena, AnEmptyChunkIsUnmapped) {
  HugePageArenaAllocator<double> alloc;
  double* a = alloc.allocate(1000);
  double* b = alloc.allocate(1000);
  std::fill(a, a + 1000, 1.0);
  std::fill(b, b + 1000, 2.0);
  const long page = sysconf(_SC_PAGESIZE);
  auto mapped = [&](const void* p) {
    unsigned char v = 0;
    void* start = reinterpret_cast<void*>(reinterpret_cast<std::uintptr_t>(p) & ~(page - 1));
    return mincore(start, static_cast<std::size_t>(page), &v) == 0;
  };
  EXPECT_TRUE(mapped(a));
  alloc.deallocate(a, 1000);
  EXPECT_TRUE(mapped(b));  // b still lives in that chunk
  alloc.deallocate(b, 1000);
  EXPECT_FALSE(mapped(b));
  EXPECT_EQ(errno, ENOMEM);
}

// A node container on the allocator (rebinding, equality), as CGAL uses it.
TEST(VoronoiSpeedArena, WorksAsAContainerAllocator) {
  std::list<int, HugePageArenaAllocator<int>> l;
  for (int i = 0; i < 100000; ++i) l.push_back(i);
  long long sum = 0;
  for (int v : l) sum += v;
  EXPECT_EQ(sum, 100000LL * 99999 / 2);
  EXPECT_TRUE(HugePageArenaAllocator<int>() == HugePageArenaAllocator<double>());
}

// The AnonHugePages of the mapping that holds `p` (kB; -1 if not found).
long anon_huge_kb(const void* p) {
  std::ifstream smaps("/proc/self/smaps");
  const auto addr = reinterpret_cast<std::uintptr_t>(p);
  std::string line;
  bool in = false;
  while (std::getline(smaps, line)) {
    std::uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
      in = lo <= addr && addr < hi;
      continue;
    }
    if (in && line.rfind("AnonHugePages:", 0) == 0) return std::stol(line.substr(14));
  }
  return -1;
}

TEST(VoronoiSpeedArena, PiecesLieOnHugePagesWhereTheKernelOffersThem) {
  std::ifstream thp("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string mode;
  std::getline(thp, mode);
  if (mode.find("[never]") != std::string::npos || mode.empty())
    GTEST_SKIP() << "transparent huge pages are off here (" << mode << ")";
  HugePageArenaAllocator<char> alloc;
  // 16 MiB in Compact_container-sized blocks, touched as CGAL does.
  std::vector<char*> blocks;
  for (int i = 0; i < 16; ++i) {
    blocks.push_back(alloc.allocate(1 << 20));
    std::memset(blocks.back(), 1, 1 << 20);
  }
  const long kb = anon_huge_kb(blocks[8]);
  for (char* b : blocks) alloc.deallocate(b, 1 << 20);
  // Some of the 16 MiB: the kernel may fall back to small pages where it
  // finds no free 2 MiB frame, but not everywhere.
  EXPECT_GE(kb, 2048) << "THP mode: " << mode;
}

}  // namespace
}  // namespace urbanvoro
