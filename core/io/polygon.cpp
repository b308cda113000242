#include "core/io/polygon.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace urbanvoro::io_detail {

namespace {
constexpr double kPi = 3.14159265358979323846;

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}
}  // namespace

std::string triangulate_convex_polygon(const std::vector<Vec3>& points, const std::uint32_t* idx,
                                       std::size_t n, std::vector<Triangle>& out) {
  if (n == 3) {
    out.push_back({idx[0], idx[1], idx[2]});
    return {};
  }
  // Work relative to the first corner: large (national grid) coordinates
  // would otherwise swamp the cross products.
  const Vec3 base = points[idx[0]];
  std::vector<Vec3> p(n);
  BoundingBox box;
  for (std::size_t i = 0; i < n; ++i) {
    p[i] = points[idx[i]] - base;
    box.add(p[i]);
  }
  const double diag = box.diagonal();
  // Newell's normal: robust for nearly degenerate and non-planar polygons.
  Vec3 normal;
  for (std::size_t i = 0; i < n; ++i) normal += cross(p[i], p[(i + 1) % n]);
  const double area2 = length(normal);
  if (!(area2 > 1e-300) || !(diag > 0))
    return "polygon with " + std::to_string(n) + " vertices has zero area";
  normal = normal / area2;
  // City4CFD writes 6 decimals: allow that much rounding off the plane.
  const double tol = 1e-6 * diag;
  for (std::size_t i = 0; i < n; ++i) {
    const double d = std::fabs(dot(p[i], normal));
    if (d > tol)
      return "polygon with " + std::to_string(n) + " vertices is not planar (vertex " +
             std::to_string(i + 1) + " lies " + fmt(d) +
             " off its plane); triangulate it before export";
  }
  // Turn at every corner, in the polygon's own plane. Convex = no turn the
  // wrong way and a total turn of exactly one revolution (a pentagram turns
  // the same way at every corner, but twice around).
  double total = 0;
  std::vector<char> strict(n);  // turns, as opposed to a straight stretch
  std::size_t strict_total = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 a = p[i] - p[(i + n - 1) % n];
    const Vec3 b = p[(i + 1) % n] - p[i];
    const double la = length(a), lb = length(b);
    if (!(la > 0) || !(lb > 0))
      return "polygon with " + std::to_string(n) + " vertices repeats vertex " +
             std::to_string(i + 1);
    const double s = dot(cross(a, b), normal) / (la * lb);
    const double c = dot(a, b) / (la * lb);
    if (s < -1e-9)
      return "polygon with " + std::to_string(n) + " vertices is not convex (at vertex " +
             std::to_string(i + 1) + "); triangulate it before export";
    strict[i] = s > 1e-9;
    strict_total += strict[i];
    total += std::atan2(s, c);
  }
  if (std::fabs(total - 2 * kPi) > 1e-6 || strict_total < 3)
    return "polygon with " + std::to_string(n) +
           " vertices is not convex (its boundary crosses itself); triangulate it before export";

  // A strip: triangle (s-1, s, s+1) at a corner s, then the diagonal (l, r)
  // walks to the far side, each step cutting (l, l+1, r) or (r-1, r, l).
  // Vertices on straight stretches (a neighbour's T-junction, or a triangle
  // with points along all three sides, where no fan works) must never end
  // up in a zero-area triangle. A cut is degenerate only if it leaves a
  // straight remainder behind or the remainder already is straight; so a
  // step is allowed only while the chain strictly inside (l, r) keeps a
  // turning vertex, and between allowed steps the better-shaped wins. For a
  // convex polygon an allowed, non-degenerate step always exists. O(n); the
  // polygon's orientation is kept.
  auto quality = [&](std::size_t a, std::size_t b, std::size_t c) {
    const double area = length(cross(p[b] - p[a], p[c] - p[a]));
    const double edges =
        squared_distance(p[a], p[b]) + squared_distance(p[b], p[c]) + squared_distance(p[c], p[a]);
    return edges > 0 ? area / edges : 0.0;
  };
  auto next = [n](std::size_t i) { return (i + 1) % n; };
  auto prev = [n](std::size_t i) { return (i + n - 1) % n; };
  std::size_t s = n;
  double best = -1;
  for (std::size_t i = 0; i < n; ++i) {
    if (!strict[i]) continue;
    const std::size_t inside = strict_total - 1 - strict[prev(i)] - strict[next(i)];
    if (n > 3 && inside == 0) continue;
    const double q = quality(prev(i), i, next(i));
    if (q > best) {
      best = q;
      s = i;
    }
  }
  if (s == n) return "polygon with " + std::to_string(n) + " vertices has zero area";
  std::size_t l = next(s), r = prev(s);
  std::size_t inside = strict_total - strict[s] - strict[l] - strict[r];
  out.push_back({idx[r], idx[s], idx[l]});
  for (std::size_t left = n - 3; left > 0; --left) {
    const std::size_t ln = next(l), rp = prev(r);
    bool go_left;
    if (left == 1) {
      go_left = true;  // the last triangle (l, ln = rp, r)
    } else {
      const bool left_ok = inside - strict[ln] > 0, right_ok = inside - strict[rp] > 0;
      go_left = left_ok && (!right_ok || quality(l, ln, r) >= quality(rp, r, l));
    }
    if (go_left) {
      out.push_back({idx[l], idx[ln], idx[r]});
      inside -= strict[ln];
      l = ln;
    } else {
      out.push_back({idx[rp], idx[r], idx[l]});
      inside -= strict[rp];
      r = rp;
    }
  }
  return {};
}

}  // namespace urbanvoro::io_detail
