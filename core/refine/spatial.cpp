#include "core/refine/spatial.h"

#include <numeric>

namespace urbanvoro::refine {

namespace {
constexpr std::uint32_t kLeafSize = 8;
constexpr int kMaxDepth = 48;  // keeps the explicit traversal stack (128) safe

int longest_axis(const BoundingBox& b) {
  const Vec3 e = b.extent();
  return e.x >= e.y && e.x >= e.z ? 0 : (e.y >= e.z ? 1 : 2);
}
}  // namespace

void PointTree::build(const std::vector<Vec3>& points) {
  points_ = &points;
  order_.resize(points.size());
  std::iota(order_.begin(), order_.end(), 0u);
  nodes_.clear();
  if (points.empty()) return;
  nodes_.reserve(2 * points.size() / kLeafSize + 2);
  build_rec(0, static_cast<std::uint32_t>(points.size()), 0);
}

std::int32_t PointTree::build_rec(std::uint32_t begin, std::uint32_t end, int depth) {
  const std::int32_t ni = static_cast<std::int32_t>(nodes_.size());
  nodes_.push_back({});
  BoundingBox box;
  for (std::uint32_t k = begin; k < end; ++k) box.add((*points_)[order_[k]]);
  nodes_[ni].box = box;
  nodes_[ni].begin = begin;
  nodes_[ni].end = end;
  if (end - begin <= kLeafSize || depth >= kMaxDepth) return ni;
  const int axis = longest_axis(box);
  const std::uint32_t mid = begin + (end - begin) / 2;
  const auto& pts = *points_;
  // Ties broken by index so the split does not depend on the library's nth_element.
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](std::uint32_t a, std::uint32_t b) {
                     const double pa = pts[a][axis], pb = pts[b][axis];
                     return pa < pb || (pa == pb && a < b);
                   });
  const std::int32_t l = build_rec(begin, mid, depth + 1);
  const std::int32_t r = build_rec(mid, end, depth + 1);
  nodes_[ni].left = l;
  nodes_[ni].right = r;
  return ni;
}

void PointTree::refit(const std::vector<double>& radius) {
  if (nodes_.empty()) return;
  double rmin;
  refit_rec(0, radius, rmin);
}

double PointTree::refit_rec(std::int32_t ni, const std::vector<double>& radius, double& rmin) {
  Node& n = nodes_[ni];
  if (n.left < 0) {
    double mx = 0, mn = std::numeric_limits<double>::infinity();
    for (std::uint32_t k = n.begin; k < n.end; ++k) {
      mx = std::max(mx, radius[order_[k]]);
      mn = std::min(mn, radius[order_[k]]);
    }
    n.rmax = mx;
    n.rmin = mn;
  } else {
    double lmin, rmn;
    const double lmax = refit_rec(n.left, radius, lmin);
    const double rmax = refit_rec(n.right, radius, rmn);
    nodes_[ni].rmax = std::max(lmax, rmax);
    nodes_[ni].rmin = std::min(lmin, rmn);
  }
  rmin = nodes_[ni].rmin;
  return nodes_[ni].rmax;
}

Vec3 closest_point_on_segment(const Vec3& p, const Vec3& a, const Vec3& b, double* t_out) {
  const Vec3 ab = b - a;
  const double l2 = squared_length(ab);
  double t = l2 > 0 ? dot(p - a, ab) / l2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  if (t_out) *t_out = t;
  return a + ab * t;
}

Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double den = d1 - d3;
    return den > 0 ? a + ab * (d1 / den) : a;
  }
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double den = d2 - d6;
    return den > 0 ? a + ac * (d2 / den) : a;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double den = (d4 - d3) + (d5 - d6);
    return den > 0 ? b + (c - b) * ((d4 - d3) / den) : b;
  }
  const double sum = va + vb + vc;
  if (!(sum > 0)) {  // degenerate (collinear) triangle: closest of its three edges
    Vec3 best = closest_point_on_segment(p, a, b);
    for (const Vec3& x : {closest_point_on_segment(p, b, c), closest_point_on_segment(p, a, c)})
      if (squared_distance(x, p) < squared_distance(best, p)) best = x;
    return best;
  }
  const double v = vb / sum, w = vc / sum;
  return a + ab * v + ac * w;
}

void TriangleTree::build(const std::vector<Vec3>& points,
                         const std::vector<std::array<std::uint32_t, 3>>& triangles) {
  points_ = &points;
  triangles_ = &triangles;
  order_.resize(triangles.size());
  std::iota(order_.begin(), order_.end(), 0u);
  centroid_.resize(triangles.size());
  for (std::size_t t = 0; t < triangles.size(); ++t)
    centroid_[t] =
        (points[triangles[t][0]] + points[triangles[t][1]] + points[triangles[t][2]]) / 3.0;
  nodes_.clear();
  if (triangles.empty()) return;
  build_rec(0, static_cast<std::uint32_t>(triangles.size()), 0);
}

std::int32_t TriangleTree::build_rec(std::uint32_t begin, std::uint32_t end, int depth) {
  const std::int32_t ni = static_cast<std::int32_t>(nodes_.size());
  nodes_.push_back({});
  BoundingBox box, cbox;
  for (std::uint32_t k = begin; k < end; ++k) {
    const auto& tri = (*triangles_)[order_[k]];
    for (int i = 0; i < 3; ++i) box.add((*points_)[tri[i]]);
    cbox.add(centroid_[order_[k]]);
  }
  nodes_[ni].box = box;
  nodes_[ni].begin = begin;
  nodes_[ni].end = end;
  if (end - begin <= kLeafSize || depth >= kMaxDepth) return ni;
  const int axis = longest_axis(cbox);
  const std::uint32_t mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](std::uint32_t a, std::uint32_t b) {
                     const double pa = centroid_[a][axis], pb = centroid_[b][axis];
                     return pa < pb || (pa == pb && a < b);
                   });
  const std::int32_t l = build_rec(begin, mid, depth + 1);
  const std::int32_t r = build_rec(mid, end, depth + 1);
  nodes_[ni].left = l;
  nodes_[ni].right = r;
  return ni;
}

}  // namespace urbanvoro::refine
