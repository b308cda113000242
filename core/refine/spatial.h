#pragma once
// Spatial indices for the refinement (thesis §4.1: "a k-d tree K ... accelerates
// spatial queries on vertices"; §5.1.1 range queries).
//
// Own small trees instead of CGAL's Kd_tree / AABB_tree because every query
// the refiner needs is a *filtered* or *weighted* one (closest point that is
// not co-smooth, spheres containing a point, the additively weighted
// Lipschitz envelope min_j r_j + L·d): these need per-node bounds on the
// radii (min/max) that CGAL's trees do not carry. Both trees are static,
// rebuilt per iteration in O(n log n), and deterministic (median splits on a
// fixed order), so results do not depend on the thread count.
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/geometry/vec3.h"

namespace urbanvoro::refine {

inline double box_sqdist(const BoundingBox& b, const Vec3& p) {
  double d = 0;
  for (int a = 0; a < 3; ++a) {
    const double lo = b.min[a] - p[a], hi = p[a] - b.max[a];
    const double e = lo > 0 ? lo : (hi > 0 ? hi : 0.0);
    d += e * e;
  }
  return d;
}

/// Static kd-tree over points (sphere centres) with per-node radius bounds.
class PointTree {
 public:
  struct Node {
    BoundingBox box;
    std::uint32_t begin = 0, end = 0;  // range in order_
    std::int32_t left = -1, right = -1;
    double rmin = 0, rmax = 0;  // bounds of the radii in the node (after refit)
  };

  void build(const std::vector<Vec3>& points);
  /// Recomputes the per-node radius bounds from `radius` (indexed like the points).
  void refit(const std::vector<double>& radius);
  /// Radii bound by the last refit may only decrease afterwards for the
  /// sphere queries to stay exact (shrinking only decreases radii).
  std::size_t size() const { return order_.size(); }

  /// Calls f(j, squared distance) for every point j with |p_j - c| < r.
  template <class F>
  void for_each_in_ball(const Vec3& c, double r, F&& f) const {
    if (nodes_.empty()) return;
    const double r2 = r * r;
    visit(
        0, [&](const Node& n) { return box_sqdist(n.box, c) < r2; },
        [&](std::uint32_t j) {
          const double d2 = squared_distance((*points_)[j], c);
          if (d2 < r2) f(j, d2);
        });
  }

  /// Calls f(j, squared distance) for every sphere j (radius from `radius`,
  /// bounded by the last refit) with |p_j - c| < r + r_j.
  template <class F>
  void for_each_sphere_near(const Vec3& c, double r, const std::vector<double>& radius,
                            F&& f) const {
    if (nodes_.empty()) return;
    visit(
        0,
        [&](const Node& n) {
          const double reach = r + n.rmax;
          return box_sqdist(n.box, c) < reach * reach;
        },
        [&](std::uint32_t j) {
          const double d2 = squared_distance((*points_)[j], c);
          const double reach = r + radius[j];
          if (d2 < reach * reach) f(j, d2);
        });
  }

  /// Nearest point j with accept(j); returns {index, squared distance} or
  /// {UINT32_MAX, inf} when none.
  template <class Pred>
  std::pair<std::uint32_t, double> nearest(const Vec3& q, Pred&& accept) const {
    std::pair<std::uint32_t, double> best{UINT32_MAX, std::numeric_limits<double>::infinity()};
    if (nodes_.empty()) return best;
    nearest_rec(0, q, accept, best);
    return best;
  }

  /// min over j != self of (radius[j] + L·|p_j - q|), starting from `bound`
  /// (branch and bound on the per-node minimum radius; exact).
  double lipschitz_envelope(const Vec3& q, std::uint32_t self, double L,
                            const std::vector<double>& radius, double bound) const {
    if (nodes_.empty()) return bound;
    envelope_rec(0, q, self, L, radius, bound);
    return bound;
  }
  /// As above with a slope per sphere: min over j != self of
  /// (radius[j] + slope(j)·|p_j - q|), every slope(j) >= L_min (the bound).
  template <class Slope>
  double lipschitz_envelope(const Vec3& q, std::uint32_t self, double L_min, Slope&& slope,
                            const std::vector<double>& radius, double bound) const {
    if (nodes_.empty()) return bound;
    envelope_slope_rec(0, q, self, L_min, slope, radius, bound);
    return bound;
  }

 private:
  template <class Enter, class Leaf>
  void visit(std::int32_t ni, Enter&& enter, Leaf&& leaf) const {
    std::int32_t stack[128];
    int top = 0;
    stack[top++] = ni;
    while (top > 0) {
      const Node& n = nodes_[stack[--top]];
      if (!enter(n)) continue;
      if (n.left < 0) {
        for (std::uint32_t k = n.begin; k < n.end; ++k) leaf(order_[k]);
      } else {
        stack[top++] = n.left;
        stack[top++] = n.right;
      }
    }
  }
  template <class Pred>
  void nearest_rec(std::int32_t ni, const Vec3& q, Pred& accept,
                   std::pair<std::uint32_t, double>& best) const {
    const Node& n = nodes_[ni];
    if (box_sqdist(n.box, q) >= best.second) return;
    if (n.left < 0) {
      for (std::uint32_t k = n.begin; k < n.end; ++k) {
        const std::uint32_t j = order_[k];
        const double d2 = squared_distance((*points_)[j], q);
        if ((d2 < best.second || (d2 == best.second && j < best.first)) && accept(j))
          best = {j, d2};
      }
      return;
    }
    const double dl = box_sqdist(nodes_[n.left].box, q), dr = box_sqdist(nodes_[n.right].box, q);
    if (dl <= dr) {
      nearest_rec(n.left, q, accept, best);
      nearest_rec(n.right, q, accept, best);
    } else {
      nearest_rec(n.right, q, accept, best);
      nearest_rec(n.left, q, accept, best);
    }
  }
  void envelope_rec(std::int32_t ni, const Vec3& q, std::uint32_t self, double L,
                    const std::vector<double>& radius, double& best) const {
    const Node& n = nodes_[ni];
    if (n.rmin + L * std::sqrt(box_sqdist(n.box, q)) >= best) return;
    if (n.left < 0) {
      for (std::uint32_t k = n.begin; k < n.end; ++k) {
        const std::uint32_t j = order_[k];
        if (j == self) continue;
        const double v = radius[j] + L * distance((*points_)[j], q);
        if (v < best) best = v;
      }
      return;
    }
    envelope_rec(n.left, q, self, L, radius, best);
    envelope_rec(n.right, q, self, L, radius, best);
  }
  template <class Slope>
  void envelope_slope_rec(std::int32_t ni, const Vec3& q, std::uint32_t self, double L_min,
                          Slope& slope, const std::vector<double>& radius, double& best) const {
    const Node& n = nodes_[ni];
    if (n.rmin + L_min * std::sqrt(box_sqdist(n.box, q)) >= best) return;
    if (n.left < 0) {
      for (std::uint32_t k = n.begin; k < n.end; ++k) {
        const std::uint32_t j = order_[k];
        if (j == self) continue;
        const double v = radius[j] + slope(j) * distance((*points_)[j], q);
        if (v < best) best = v;
      }
      return;
    }
    envelope_slope_rec(n.left, q, self, L_min, slope, radius, best);
    envelope_slope_rec(n.right, q, self, L_min, slope, radius, best);
  }
  std::int32_t build_rec(std::uint32_t begin, std::uint32_t end, int depth);
  double refit_rec(std::int32_t ni, const std::vector<double>& radius, double& rmin);

  const std::vector<Vec3>* points_ = nullptr;
  std::vector<std::uint32_t> order_;
  std::vector<Node> nodes_;
};

/// Closest point on triangle (a, b, c) to p (Ericson, Real-Time Collision
/// Detection §5.1.5); robust for degenerate triangles.
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);
/// Closest point on segment [a, b] to p, and its parameter in [0, 1].
Vec3 closest_point_on_segment(const Vec3& p, const Vec3& a, const Vec3& b, double* t = nullptr);

/// Static bounding-volume hierarchy over the input triangles (the PLC) for
/// filtered closest-point queries: condition C1 ("closest point that is not
/// co-smooth", §4.2.1) and projection back onto a smooth region (§4.2.4).
class TriangleTree {
 public:
  void build(const std::vector<Vec3>& points,
             const std::vector<std::array<std::uint32_t, 3>>& triangles);

  struct Hit {
    std::uint32_t triangle = UINT32_MAX;
    Vec3 point;
    double sqdist = std::numeric_limits<double>::infinity();
  };
  /// Closest point on a triangle t with accept(t); hit.triangle == UINT32_MAX when none.
  template <class Pred>
  Hit closest(const Vec3& q, Pred&& accept,
              double max_sqdist = std::numeric_limits<double>::infinity()) const {
    Hit best;
    best.sqdist = max_sqdist;
    if (!nodes_.empty()) closest_rec(0, q, accept, best);
    return best;
  }

  /// Calls f(t, squared distance) for every triangle t with accept(t) whose
  /// closest point lies closer to q than r (in a fixed order).
  template <class Pred, class F>
  void for_each_in_ball(const Vec3& q, double r, Pred&& accept, F&& f) const {
    if (nodes_.empty()) return;
    const double r2 = r * r;
    std::int32_t stack[128];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& n = nodes_[stack[--top]];
      if (!(box_sqdist(n.box, q) < r2)) continue;
      if (n.left >= 0) {
        stack[top++] = n.right;
        stack[top++] = n.left;
        continue;
      }
      for (std::uint32_t k = n.begin; k < n.end; ++k) {
        const std::uint32_t t = order_[k];
        if (!accept(t)) continue;
        const auto& tri = (*triangles_)[t];
        const double d2 =
            squared_distance(q, closest_point_on_triangle(q, (*points_)[tri[0]], (*points_)[tri[1]],
                                                          (*points_)[tri[2]]));
        if (d2 < r2) f(t, d2);
      }
    }
  }

 private:
  struct Node {
    BoundingBox box;
    std::uint32_t begin = 0, end = 0;
    std::int32_t left = -1, right = -1;
  };
  template <class Pred>
  void closest_rec(std::int32_t ni, const Vec3& q, Pred& accept, Hit& best) const {
    const Node& n = nodes_[ni];
    if (box_sqdist(n.box, q) >= best.sqdist) return;
    if (n.left < 0) {
      for (std::uint32_t k = n.begin; k < n.end; ++k) {
        const std::uint32_t t = order_[k];
        if (!accept(t)) continue;
        const auto& tri = (*triangles_)[t];
        const Vec3 x = closest_point_on_triangle(q, (*points_)[tri[0]], (*points_)[tri[1]],
                                                 (*points_)[tri[2]]);
        const double d2 = squared_distance(x, q);
        if (d2 < best.sqdist || (d2 == best.sqdist && t < best.triangle)) best = {t, x, d2};
      }
      return;
    }
    const double dl = box_sqdist(nodes_[n.left].box, q), dr = box_sqdist(nodes_[n.right].box, q);
    if (dl <= dr) {
      closest_rec(n.left, q, accept, best);
      closest_rec(n.right, q, accept, best);
    } else {
      closest_rec(n.right, q, accept, best);
      closest_rec(n.left, q, accept, best);
    }
  }
  std::int32_t build_rec(std::uint32_t begin, std::uint32_t end, int depth);

  const std::vector<Vec3>* points_ = nullptr;
  const std::vector<std::array<std::uint32_t, 3>>* triangles_ = nullptr;
  std::vector<std::uint32_t> order_;
  std::vector<Vec3> centroid_;
  std::vector<Node> nodes_;
};

}  // namespace urbanvoro::refine
