// The face-pair intersection test (core/domain/geometry_tests.h): neighbours
// that share an edge or a corner intersect only when they overlap beyond it,
// and the float fast path never hides an intersection the exact test finds.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "core/domain/geometry_tests.h"

namespace urbanvoro::detail {
namespace {

std::set<std::pair<std::uint32_t, std::uint32_t>> pairs_of(const std::vector<IntersectingPair>& v) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> s;
  for (const auto& p : v) s.insert({p.first, p.second});
  return s;
}

TEST(DomainIntersections, NeighboursAcrossAnEdgeDoNotIntersect) {
  const std::vector<Vec3> P = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0.5, -1, 0.3}};
  // Flat pair and folded pair across edge 0-1 / 1-2.
  EXPECT_TRUE(find_intersecting_pairs(P, {{0, 1, 2}, {1, 3, 2}}).empty());
  EXPECT_TRUE(find_intersecting_pairs(P, {{0, 1, 2}, {1, 0, 4}}).empty());
}

TEST(DomainIntersections, FaceFoldedOntoItsNeighbourIsACoplanarOverlap) {
  const std::vector<Vec3> P = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.8, 0.6, 0}};
  const auto r = find_intersecting_pairs(P, {{0, 1, 2}, {1, 0, 3}});
  ASSERT_EQ(r.size(), 1u);
  EXPECT_TRUE(r[0].coplanar_overlap);
}

TEST(DomainIntersections, CornerSharingTrianglesThatCrossIntersect) {
  // g shares corner 0 with f and its opposite edge pierces f.
  const std::vector<Vec3> P = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0.5, 0.5, -1}, {0.5, 0.5, 1}};
  const auto r = find_intersecting_pairs(P, {{0, 1, 2}, {0, 3, 4}});
  ASSERT_EQ(r.size(), 1u);
  EXPECT_FALSE(r[0].coplanar_overlap);
}

TEST(DomainIntersections, CornerSharingCoplanarTriangles) {
  const std::vector<Vec3> P = {{0, 0, 0},   {1, 0, 0},   {1, 1, 0},  {-1, 0, 0},
                               {-1, -1, 0}, {1, 0.5, 0}, {0.2, 1, 0}};
  // Opposite sectors at the shared corner (diagonal grid neighbours): disjoint.
  EXPECT_TRUE(find_intersecting_pairs(P, {{0, 1, 2}, {0, 3, 4}}).empty());
  // Overlapping sectors: the second triangle covers part of the first.
  const auto r = find_intersecting_pairs(P, {{0, 1, 2}, {0, 5, 6}});
  ASSERT_EQ(r.size(), 1u);
  EXPECT_TRUE(r[0].coplanar_overlap);
}

TEST(DomainIntersections, SeparateTrianglesTouchingAtAPointIntersect) {
  // A corner of g touches the interior of f's edge without sharing a vertex
  // (a T-junction): not a conforming surface.
  const std::vector<Vec3> P = {{0, 0, 0}, {2, 0, 0},  {0, 2, 0},
                               {1, 0, 0}, {1, -1, 0}, {2, -1, 0.5}};
  EXPECT_EQ(find_intersecting_pairs(P, {{0, 1, 2}, {3, 4, 5}}).size(), 1u);
}

TEST(DomainIntersections, FloatCertificatesAgreeWithExactPredicatesOnDegenerateSoups) {
  // Corners on a tiny integer lattice: most pairs are coplanar, collinear or
  // share corners, which is where a float shortcut could go wrong.
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> coord(0, 3);
  for (int round = 0; round < 150; ++round) {
    std::vector<Vec3> P;
    for (int i = 0; i < 20; ++i)
      P.push_back({double(coord(rng)), double(coord(rng)), 0.5 * coord(rng)});
    if (round % 3 == 1)  // a rotated copy: generic floating-point coordinates
      for (auto& p : P) p = {0.6 * p.x - 0.8 * p.y, 0.8 * p.x + 0.6 * p.y, p.z + 0.1 * p.x};
    std::uniform_int_distribution<std::uint32_t> pick(0, static_cast<std::uint32_t>(P.size() - 1));
    std::vector<Triangle> T;
    while (T.size() < 40) {
      Triangle t{pick(rng), pick(rng), pick(rng)};
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
      if (exactly_collinear(P[t[0]], P[t[1]], P[t[2]])) continue;
      T.push_back(t);
    }
    const auto fast = pairs_of(find_intersecting_pairs(P, T, false, true));
    const auto exact = pairs_of(find_intersecting_pairs(P, T, false, false));
    ASSERT_EQ(fast, exact) << "round " << round;
    const auto parallel = pairs_of(find_intersecting_pairs(P, T, true, true));
    ASSERT_EQ(parallel, exact) << "round " << round;
  }
}

}  // namespace
}  // namespace urbanvoro::detail
