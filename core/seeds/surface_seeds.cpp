#include "core/seeds/surface_seeds.h"

#include <algorithm>
#include <cmath>

namespace urbanvoro {

TripletIntersection intersect_triplet(const Vec3& p0, double r0, const Vec3& p1, double r1,
                                      const Vec3& p2, double r2) {
  TripletIntersection out;
  if (!is_finite(p0) || !is_finite(p1) || !is_finite(p2) || !std::isfinite(r0) ||
      !std::isfinite(r1) || !std::isfinite(r2))
    return out;
  const Vec3 a = p1 - p0, b = p2 - p0;
  const Vec3 n = cross(a, b);
  const double n2 = squared_length(n);
  const double scale2 = std::max(squared_length(a), squared_length(b));
  // Collinear (or coincident) centres: no plane, no pair of points. The
  // threshold is relative (sin² of the smallest angle ≈ 1e-24) so that only
  // triangles whose normal is pure rounding noise are rejected here; the
  // half-gap margin rejects the merely thin ones.
  if (!(n2 > 1e-24 * scale2 * scale2)) return out;
  const double A = squared_length(a) + r0 * r0 - r1 * r1;
  const double B = squared_length(b) + r0 * r0 - r2 * r2;
  const Vec3 c = (cross(b, n) * A + cross(n, a) * B) / (2.0 * n2);
  if (!is_finite(c)) return out;
  // Power from each vertex (equal in exact arithmetic); the mean damps the
  // rounding of the one whose distance is closest to its radius.
  const double w0 = squared_length(c) - r0 * r0;
  const double w1 = squared_length(c - a) - r1 * r1;
  const double w2 = squared_length(c - b) - r2 * r2;
  out.power = (w0 + w1 + w2) / 3.0;
  out.center = p0 + c;
  out.normal = n / std::sqrt(n2);
  out.valid = std::isfinite(out.power) && is_finite(out.center) && is_finite(out.normal);
  return out;
}

bool triangle_seed_pair(const Vec3& p0, double r0, const Vec3& p1, double r1, const Vec3& p2,
                        double r2, SeedPair& seeds, double min_half_gap_relative) {
  const TripletIntersection x = intersect_triplet(p0, r0, p1, r1, p2, r2);
  if (!x.meets()) return false;
  const double h = x.half_gap();
  if (!(h >= min_half_gap_relative * std::min({r0, r1, r2}))) return false;
  seeds.inside = x.center - x.normal * h;
  seeds.outside = x.center + x.normal * h;
  return is_finite(seeds.inside) && is_finite(seeds.outside);
}

std::vector<SeedPair> compute_seed_pairs(const RefinedSurface& s, double min_half_gap_relative) {
  std::vector<SeedPair> out;
  out.reserve(s.triangles.size());
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const auto& tri = s.triangles[t];
    SeedPair sp;
    if (triangle_seed_pair(s.vertices[tri[0]], s.radius[tri[0]], s.vertices[tri[1]],
                           s.radius[tri[1]], s.vertices[tri[2]], s.radius[tri[2]], sp,
                           min_half_gap_relative)) {
      sp.triangle = static_cast<std::uint32_t>(t);
      out.push_back(sp);
    }
  }
  return out;
}

}  // namespace urbanvoro
