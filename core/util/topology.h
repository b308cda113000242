#pragma once
// Small combinatorial helpers shared by validation, assembly, refinement and
// the Voronoi stage.
#include <cstdint>
#include <numeric>
#include <utility>
#include <vector>

namespace urbanvoro {

/// Disjoint sets with path halving. The smaller index becomes the root, so
/// the partition's representatives do not depend on the order of unions
/// (determinism whatever the traversal order).
struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) {
    std::iota(parent.begin(), parent.end(), std::uint32_t{0});
  }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  /// False when a and b were already in one set.
  bool unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    if (a < b) std::swap(a, b);
    parent[a] = b;
    return true;
  }
};

/// Key of the undirected edge {a, b}, independent of the order of a and b.
inline std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

}  // namespace urbanvoro
