// Face-pair intersection test on an index soup (issue 2: self-intersections,
// overlapping faces, intersecting shells). CGAL 5.5's PMP::self_intersections
// needs a FaceGraph, which a non-manifold soup (City4CFD output) is not, so we
// run CGAL's box-intersection sweep ourselves and apply the same "strict"
// test: faces sharing an edge or a vertex intersect only when they overlap
// beyond it. EPICK predicates are exact, so the answer does not depend on
// rounding.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Intersections_3/Segment_3_Triangle_3.h>
#include <CGAL/Intersections_3/Triangle_3_Triangle_3.h>
#include <CGAL/box_intersection_d.h>
#include <tbb/concurrent_vector.h>

#include <algorithm>

#include "core/domain/geometry_tests.h"

namespace urbanvoro::detail {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Box =
    CGAL::Box_intersection_d::Box_with_info_d<double, 3, std::uint32_t,
                                              CGAL::Box_intersection_d::ID_FROM_BOX_ADDRESS>;

Point to_point(const Vec3& v) {
  return Point(v.x, v.y, v.z);
}

struct StrictIntersection {
  const std::vector<Point>* points;
  const std::vector<Triangle>* triangles;
  tbb::concurrent_vector<IntersectingPair>* out;

  void operator()(const Box* a, const Box* b) const {
    const std::uint32_t f = a->info(), g = b->info();
    const Triangle& tf = (*triangles)[f];
    const Triangle& tg = (*triangles)[g];
    const std::vector<Point>& P = *points;
    int shared = 0, fi = -1, gi = -1;  // fi/gi: a shared corner (shared == 1)
    bool f_shared[3] = {false, false, false}, g_shared[3] = {false, false, false};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (tf[i] == tg[j]) {
          ++shared;
          f_shared[i] = g_shared[j] = true;
          fi = i;
          gi = j;
        }
    if (shared >= 3) return;  // coincident faces: reported by the duplicate check
    const IntersectingPair pair{std::min(f, g), std::max(f, g), false};
    if (shared == 2) {
      // Sharing an edge: they intersect only if they fold onto each other,
      // i.e. the two apexes lie in one plane on the same side of the edge.
      int u = -1, v = -1, af = -1, ag = -1;
      for (int i = 0; i < 3; ++i) {
        if (!f_shared[i]) af = i;
        if (!g_shared[i]) ag = i;
      }
      u = (af + 1) % 3;
      v = (af + 2) % 3;
      const Point &pu = P[tf[u]], &pv = P[tf[v]], &pa = P[tf[af]], &pb = P[tg[ag]];
      if (CGAL::coplanar(pu, pv, pa, pb) &&
          CGAL::coplanar_orientation(pu, pv, pa, pb) == CGAL::POSITIVE)
        out->push_back({pair.first, pair.second, true});
      return;
    }
    const K::Triangle_3 t1(P[tf[0]], P[tf[1]], P[tf[2]]);
    const K::Triangle_3 t2(P[tg[0]], P[tg[1]], P[tg[2]]);
    bool hit = false;
    if (shared == 1) {
      // Sharing a vertex: they intersect beyond it iff the edge of one that
      // is opposite the shared vertex meets the other triangle.
      const K::Segment_3 s1(P[tf[(fi + 1) % 3]], P[tf[(fi + 2) % 3]]);
      const K::Segment_3 s2(P[tg[(gi + 1) % 3]], P[tg[(gi + 2) % 3]]);
      hit = CGAL::do_intersect(t1, s2) || CGAL::do_intersect(t2, s1);
    } else {
      hit = CGAL::do_intersect(t1, t2);
    }
    if (!hit) return;
    const bool coplanar = CGAL::coplanar(t1[0], t1[1], t1[2], t2[0]) &&
                          CGAL::coplanar(t1[0], t1[1], t1[2], t2[1]) &&
                          CGAL::coplanar(t1[0], t1[1], t1[2], t2[2]);
    out->push_back({pair.first, pair.second, coplanar});
  }
};

}  // namespace

bool exactly_collinear(const Vec3& a, const Vec3& b, const Vec3& c) {
  return CGAL::collinear(to_point(a), to_point(b), to_point(c));
}

std::vector<IntersectingPair> find_intersecting_pairs(const std::vector<Vec3>& points,
                                                      const std::vector<Triangle>& triangles,
                                                      bool parallel) {
  std::vector<Point> P;
  P.reserve(points.size());
  for (const Vec3& v : points) P.push_back(to_point(v));

  std::vector<Box> boxes;
  boxes.reserve(triangles.size());
  for (std::uint32_t t = 0; t < triangles.size(); ++t) {
    const Triangle& tr = triangles[t];
    if (tr[0] == tr[1] || tr[1] == tr[2] || tr[0] == tr[2]) continue;
    const Point &p = P[tr[0]], &q = P[tr[1]], &r = P[tr[2]];
    if (CGAL::collinear(p, q, r)) continue;  // Triangle_3 tests require non-degenerate input
    boxes.emplace_back(p.bbox() + q.bbox() + r.bbox(), t);
  }
  std::vector<const Box*> ptrs;
  ptrs.reserve(boxes.size());
  for (const Box& b : boxes) ptrs.push_back(&b);

  tbb::concurrent_vector<IntersectingPair> found;
  StrictIntersection callback{&P, &triangles, &found};
  const std::ptrdiff_t cutoff = 2000;
  if (parallel)
    CGAL::box_self_intersection_d<CGAL::Parallel_if_available_tag>(ptrs.begin(), ptrs.end(),
                                                                   callback, cutoff);
  else
    CGAL::box_self_intersection_d<CGAL::Sequential_tag>(ptrs.begin(), ptrs.end(), callback, cutoff);

  std::vector<IntersectingPair> result(found.begin(), found.end());
  std::sort(result.begin(), result.end(), [](const IntersectingPair& a, const IntersectingPair& b) {
    return a.first != b.first ? a.first < b.first : a.second < b.second;
  });
  result.erase(std::unique(result.begin(), result.end(),
                           [](const IntersectingPair& a, const IntersectingPair& b) {
                             return a.first == b.first && a.second == b.second;
                           }),
               result.end());
  return result;
}

}  // namespace urbanvoro::detail
