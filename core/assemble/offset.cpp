// Tiny outward offset of a building solid (issue 5, Delft LoD2.2): CGAL's
// corefinement refuses a union or difference whose result would not be a
// 2-manifold, which is what two buildings touching along a wall line or a
// corner, or a building whose footprint meets the terrain's closed gap edge
// for edge, produce. Pushing every face of each touching building outward
// by a distance far below the data's accuracy (1 mm against LoD2.2's ~10 cm)
// turns touching into overlapping: the union and the difference are then
// 2-manifolds, and the bottom lies just below the terrain so walls cut the
// terrain transversally. No CGAL here; the self-intersection test is
// validation's (exact predicates).
#include <algorithm>
#include <cmath>

#include "core/assemble/boolean.h"
#include "core/domain/geometry_tests.h"

namespace urbanvoro::detail {
namespace {

/// Displacement (in units of the offset distance) of a vertex whose faces
/// lie in the planes with unit normals `n`: the least-squares solution of
/// n_i · x = 1 (every plane moves by one unit), exact for up to three
/// independent planes (a mitered corner). Near-parallel planes are merged
/// first so that a plane split into triangles counts once.
Vec3 miter(const std::vector<Vec3>& normals, const std::vector<double>& weights) {
  std::vector<Vec3> planes;
  std::vector<double> w;
  const double same = std::cos(0.5 * M_PI / 180.0);
  for (std::size_t i = 0; i < normals.size(); ++i) {
    bool merged = false;
    for (std::size_t k = 0; k < planes.size() && !merged; ++k)
      if (dot(planes[k] / length(planes[k]), normals[i]) > same) {
        planes[k] += weights[i] * normals[i];
        merged = true;
      }
    if (!merged) planes.push_back(weights[i] * normals[i]);
  }
  for (auto& p : planes) p = p / length(p);
  Vec3 sum{};
  for (const auto& p : planes) sum += p;
  const Vec3 pseudo = length(sum) > 0 ? sum / length(sum) : Vec3{0, 0, 0};
  if (planes.size() == 1) return planes[0];
  if (planes.size() == 2) {
    const double c = dot(planes[0], planes[1]);
    if (1 + c < 1e-3) return pseudo;  // a knife edge: no miter
    return (planes[0] + planes[1]) / (1 + c);
  }
  // Normal equations M x = b, M = Σ n nᵀ, b = Σ n.
  double M[3][3] = {};
  double b[3] = {};
  for (const auto& p : planes) {
    const double q[3] = {p.x, p.y, p.z};
    for (int r = 0; r < 3; ++r) {
      b[r] += q[r];
      for (int c = 0; c < 3; ++c) M[r][c] += q[r] * q[c];
    }
  }
  auto det3 = [](const double A[3][3]) {
    return A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) -
           A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
           A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
  };
  const double D = det3(M);
  if (std::abs(D) < 1e-6 * static_cast<double>(planes.size())) return pseudo;
  double x[3];
  for (int k = 0; k < 3; ++k) {
    double A[3][3];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) A[r][c] = c == k ? b[r] : M[r][c];
    x[k] = det3(A) / D;
  }
  return Vec3{x[0], x[1], x[2]};
}

bool self_intersects(const PatchedMesh& m) {
  return !find_intersecting_pairs(m.points, m.triangles, false).empty();
}

}  // namespace

OffsetOutcome offset_outward(PatchedMesh& solid, double distance) {
  OffsetOutcome out;
  if (distance <= 0 || solid.points.empty()) return out;
  const std::size_t n = solid.points.size();
  std::vector<std::vector<Vec3>> normals(n);
  std::vector<std::vector<double>> weights(n);
  for (const auto& t : solid.triangles) {
    const Vec3 a = solid.points[t[0]], b = solid.points[t[1]], c = solid.points[t[2]];
    const Vec3 fn = cross(b - a, c - a);
    const double l = length(fn);
    if (!(l > 0)) continue;
    for (auto v : t) {
      normals[v].push_back(fn / l);
      weights[v].push_back(l);
    }
  }
  // Mitered offset first: every plane moves by `distance`, so the shape
  // keeps its planes. Displacements are capped (a sharp reflex corner would
  // otherwise travel far) at a few times the distance.
  const double cap = 4.0;
  PatchedMesh moved = solid;
  for (std::size_t v = 0; v < n; ++v) {
    if (normals[v].empty()) continue;
    Vec3 x = miter(normals[v], weights[v]);
    const double l = length(x);
    if (l > cap) x = x * (cap / l);
    moved.points[v] = solid.points[v] + distance * x;
    out.max_displacement = std::max(out.max_displacement, distance * std::min(l, cap));
  }
  if (!self_intersects(moved)) {
    out.ok = true;
    out.method = "mitered";
    solid = std::move(moved);
    return out;
  }
  // A notch narrower than twice the distance closes up under the offset:
  // scale about the box centre instead (an affine image cannot intersect
  // itself), with the farthest point moving by `distance`.
  BoundingBox box;
  for (const auto& p : solid.points) box.add(p);
  const Vec3 c = box.center();
  double far = 0;
  for (const auto& p : solid.points) far = std::max(far, length(p - c));
  if (!(far > 0)) return out;
  const double s = distance / far;
  moved = solid;
  for (auto& p : moved.points) p = c + (1 + s) * (p - c);
  if (self_intersects(moved)) return out;
  out.ok = true;
  out.method = "scaled";
  out.max_displacement = distance;
  solid = std::move(moved);
  return out;
}

}  // namespace urbanvoro::detail
