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
    total += std::atan2(s, c);
  }
  if (std::fabs(total - 2 * kPi) > 1e-6)
    return "polygon with " + std::to_string(n) +
           " vertices is not convex (its boundary crosses itself); triangulate it before export";

  // Ear clipping restricted to strictly convex corners: in a convex polygon
  // every such corner is an ear, and skipping straight corners (turn ~ 0)
  // keeps every triangle non-degenerate.
  std::vector<std::size_t> next(n), prev(n);
  for (std::size_t i = 0; i < n; ++i) {
    next[i] = (i + 1) % n;
    prev[i] = (i + n - 1) % n;
  }
  auto strict = [&](std::size_t i) {
    const Vec3 a = p[i] - p[prev[i]];
    const Vec3 b = p[next[i]] - p[i];
    return dot(cross(a, b), normal) > 1e-9 * length(a) * length(b);
  };
  std::size_t remaining = n, cur = 0;
  while (remaining > 3) {
    std::size_t tries = 0;
    while (!strict(cur) && tries < remaining) {
      cur = next[cur];
      ++tries;
    }
    // tries == remaining: the rest is collinear; nothing better exists.
    out.push_back({idx[prev[cur]], idx[cur], idx[next[cur]]});
    const std::size_t a = prev[cur], b = next[cur];
    next[a] = b;
    prev[b] = a;
    cur = b;
    --remaining;
  }
  out.push_back({idx[prev[cur]], idx[cur], idx[next[cur]]});
  return {};
}

}  // namespace urbanvoro::io_detail
