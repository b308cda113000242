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
#include <cmath>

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

// Most box-overlapping pairs of a fine triangulation are neighbours lying in
// one plane (a flat roof, a terrain patch, the sides of the domain box). There
// every exact predicate evaluates to zero, which the interval filter cannot
// certify, so EPICK falls back to exact arithmetic: ~10x slower. This float
// test proves the common case (disjoint but for the shared vertex or edge)
// with a conservative error bound and leaves everything else to the exact
// test. Both triangles are projected along the dominant axis of f's normal;
// if a line along one of their edges separates the projections (shared
// corners may lie on it), the projections meet only in shared corners, and
// since both projections are non-degenerate (injective), so do the triangles.
struct Projected {
  double x[3], y[3];
};

bool orient_certain(double px, double py, double qx, double qy, double wx, double wy, int& sign) {
  const double a = (qx - px) * (wy - py), b = (qy - py) * (wx - px);
  const double det = a - b;
  const double bound = 1e-10 * (std::fabs(a) + std::fabs(b));
  if (det > bound) return sign = 1, true;
  if (det < -bound) return sign = -1, true;
  return false;
}

// Sign of orient3d(a, b, c, d) when a float evaluation can certify it.
bool orient3d_certain(const Point& a, const Point& b, const Point& c, const Point& d, int& sign) {
  const double bx = b.x() - a.x(), by = b.y() - a.y(), bz = b.z() - a.z();
  const double cx = c.x() - a.x(), cy = c.y() - a.y(), cz = c.z() - a.z();
  const double dx = d.x() - a.x(), dy = d.y() - a.y(), dz = d.z() - a.z();
  const double m1 = cy * dz - cz * dy, m2 = cz * dx - cx * dz, m3 = cx * dy - cy * dx;
  const double det = bx * m1 + by * m2 + bz * m3;
  const double perm = std::fabs(bx) * (std::fabs(cy * dz) + std::fabs(cz * dy)) +
                      std::fabs(by) * (std::fabs(cz * dx) + std::fabs(cx * dz)) +
                      std::fabs(bz) * (std::fabs(cx * dy) + std::fabs(cy * dx));
  const double bound = 1e-12 * perm;
  if (det > bound) return sign = 1, true;
  if (det < -bound) return sign = -1, true;
  return false;
}

// The non-shared corners of `y` lie strictly on one side of the plane of `x`:
// then y meets that plane only in corners it shares with x.
bool plane_separates(const std::vector<Point>& P, const Triangle& x, const Triangle& y) {
  int side = 0;
  for (int k = 0; k < 3; ++k) {
    if (y[k] == x[0] || y[k] == x[1] || y[k] == x[2]) continue;
    int s;
    if (!orient3d_certain(P[x[0]], P[x[1]], P[x[2]], P[y[k]], s)) return false;
    if (side != 0 && s != side) return false;
    side = s;
  }
  return side != 0;
}

bool certainly_disjoint(const std::vector<Point>& P, const Triangle& tf, const Triangle& tg) {
  // Folded neighbours (a wall meeting the ground, the edges of the domain box).
  if (plane_separates(P, tf, tg) || plane_separates(P, tg, tf)) return true;
  const Point &f0 = P[tf[0]], &f1 = P[tf[1]], &f2 = P[tf[2]];
  const double ux = f1.x() - f0.x(), uy = f1.y() - f0.y(), uz = f1.z() - f0.z();
  const double vx = f2.x() - f0.x(), vy = f2.y() - f0.y(), vz = f2.z() - f0.z();
  const double nx = std::fabs(uy * vz - uz * vy), ny = std::fabs(uz * vx - ux * vz),
               nz = std::fabs(ux * vy - uy * vx);
  const int drop = (nx >= ny && nx >= nz) ? 0 : (ny >= nz ? 1 : 2);
  const int ax = (drop + 1) % 3, ay = (drop + 2) % 3;
  const Triangle* tri[2] = {&tf, &tg};
  Projected pr[2];
  for (int i = 0; i < 2; ++i)
    for (int k = 0; k < 3; ++k) {
      const Point& p = P[(*tri[i])[k]];
      pr[i].x[k] = p[ax];
      pr[i].y[k] = p[ay];
    }
  // Both projections must be clearly non-degenerate.
  for (int i = 0; i < 2; ++i) {
    int s;
    if (!orient_certain(pr[i].x[0], pr[i].y[0], pr[i].x[1], pr[i].y[1], pr[i].x[2], pr[i].y[2], s))
      return false;
  }
  for (int i = 0; i < 2; ++i) {
    const Projected &X = pr[i], &Y = pr[1 - i];
    const Triangle &tx = *tri[i], &ty = *tri[1 - i];
    for (int e = 0; e < 3; ++e) {
      const int p = e, q = (e + 1) % 3, r = (e + 2) % 3;
      int side;
      if (!orient_certain(X.x[p], X.y[p], X.x[q], X.y[q], X.x[r], X.y[r], side)) continue;
      bool separated = true;
      for (int k = 0; k < 3 && separated; ++k) {
        if (ty[k] == tx[p] || ty[k] == tx[q]) continue;  // a shared corner on the line
        int s;
        separated = orient_certain(X.x[p], X.y[p], X.x[q], X.y[q], Y.x[k], Y.y[k], s) && s == -side;
      }
      if (separated) return true;
    }
  }
  // Sharing one corner v, with the triangles in opposite directions from it
  // (e.g. diagonal neighbours of a grid): no edge line separates them, but
  // their angular sectors at v are disjoint when no boundary ray of either
  // lies in the other's (closed) sector.
  int fi = -1, gi = -1, shared = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (tf[i] == tg[j]) fi = i, gi = j, ++shared;
  if (shared != 1) return false;
  struct Sector {
    double vx, vy, x1, y1, x2, y2;  // apex and the two other corners, counter-clockwise
  };
  auto sector = [](const Projected& t, int apex, Sector& out) {
    out = {t.x[apex],           t.y[apex],           t.x[(apex + 1) % 3],
           t.y[(apex + 1) % 3], t.x[(apex + 2) % 3], t.y[(apex + 2) % 3]};
    int s;
    if (!orient_certain(out.vx, out.vy, out.x1, out.y1, out.x2, out.y2, s)) return false;
    if (s < 0) std::swap(out.x1, out.x2), std::swap(out.y1, out.y2);
    return true;
  };
  auto outside = [](const Sector& a, double x, double y) {
    int s1, s2;
    return (orient_certain(a.vx, a.vy, a.x1, a.y1, x, y, s1) && s1 < 0) ||
           (orient_certain(a.vx, a.vy, x, y, a.x2, a.y2, s2) && s2 < 0);
  };
  Sector a, b;
  if (!sector(pr[0], fi, a) || !sector(pr[1], gi, b)) return false;
  return outside(a, b.x1, b.y1) && outside(a, b.x2, b.y2) && outside(b, a.x1, a.y1) &&
         outside(b, a.x2, a.y2);
}

struct StrictIntersection {
  const std::vector<Point>* points;
  const std::vector<Triangle>* triangles;
  tbb::concurrent_vector<IntersectingPair>* out;
  bool float_certificates = true;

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
    if (float_certificates && certainly_disjoint(P, tf, tg)) return;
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
                                                      bool parallel, bool float_certificates) {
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
  StrictIntersection callback{&P, &triangles, &found, float_certificates};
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
