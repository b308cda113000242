#pragma once
// Test fixtures shared by the voronoi_* tests: a provably conforming sphere
// configuration (see voronoi_conforming_test.cpp for the argument).
#include <array>
#include <cmath>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "core/seeds/sites.h"
#include "core/voronoi/build_voronoi.h"

namespace urbanvoro::test {

inline RefinedSurface perturbed_icosphere(int subdivisions, double jitter, std::uint64_t seed) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> v = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<std::uint32_t, 3>> f = {
      {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (auto& p : v) p = normalized(p);
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back(normalized(v[a] + v[b]));
      return mid[key] = static_cast<std::uint32_t>(v.size() - 1);
    };
    std::vector<std::array<std::uint32_t, 3>> g;
    for (auto [a, b, c] : f) {
      const auto ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      g.push_back({a, ab, ca});
      g.push_back({b, bc, ab});
      g.push_back({c, ca, bc});
      g.push_back({ab, bc, ca});
    }
    f = g;
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  for (auto& p : v) p = normalized(p + Vec3{u(rng), u(rng), u(rng)});
  RefinedSurface s;
  s.vertices = v;
  s.patch_names = {"Terrain", "Top"};
  for (auto tri : f) {
    const Vec3 n = cross(v[tri[1]] - v[tri[0]], v[tri[2]] - v[tri[0]]);
    if (dot(n, v[tri[0]]) < 0) std::swap(tri[1], tri[2]);  // normals out of the fluid
    s.triangles.push_back(tri);
    const Vec3 c = (v[tri[0]] + v[tri[1]] + v[tri[2]]) / 3.0;
    s.triangle_patch.push_back(c.z < 0 ? 0 : 1);
  }
  return s;
}

inline Vec3 normal_of(const RefinedSurface& s, std::size_t t) {
  const auto& tri = s.triangles[t];
  return normalized(
      cross(s.vertices[tri[1]] - s.vertices[tri[0]], s.vertices[tri[2]] - s.vertices[tri[0]]));
}

// The two points on all three spheres (thesis appendix A); false if the
// triplet does not meet.
inline bool seed_pair(const RefinedSurface& s, std::size_t t, SeedPair& out) {
  const auto& tri = s.triangles[t];
  const Vec3 p0 = s.vertices[tri[0]], e1 = s.vertices[tri[1]] - p0, e2 = s.vertices[tri[2]] - p0;
  const double r0 = s.radius[tri[0]], r1 = s.radius[tri[1]], r2 = s.radius[tri[2]];
  // y·e_j = (|e_j|² + r0² − r_j²)/2 with y = α e1 + β e2.
  const double b1 = 0.5 * (dot(e1, e1) + r0 * r0 - r1 * r1),
               b2 = 0.5 * (dot(e2, e2) + r0 * r0 - r2 * r2);
  const double g11 = dot(e1, e1), g12 = dot(e1, e2), g22 = dot(e2, e2), det = g11 * g22 - g12 * g12;
  const double alpha = (b1 * g22 - b2 * g12) / det, beta = (g11 * b2 - g12 * b1) / det;
  const Vec3 y = alpha * e1 + beta * e2;
  const double h2 = r0 * r0 - dot(y, y);
  if (h2 <= 0) return false;
  const Vec3 n = normal_of(s, t);
  out.inside = p0 + y - std::sqrt(h2) * n;
  out.outside = p0 + y + std::sqrt(h2) * n;
  out.triangle = static_cast<std::uint32_t>(t);
  return true;
}

inline double max_circumradius(const RefinedSurface& s) {
  double m = 0;
  for (const auto& tri : s.triangles) {
    const Vec3 a = s.vertices[tri[0]], b = s.vertices[tri[1]], c = s.vertices[tri[2]];
    const double la = distance(b, c), lb = distance(a, c), lc = distance(a, b);
    m = std::max(m, la * lb * lc / (2.0 * length(cross(b - a, c - a))));
  }
  return m;
}

/// Seed pairs of every triangle (all triplets must meet).
inline std::vector<SeedPair> all_seed_pairs(const RefinedSurface& s) {
  std::vector<SeedPair> out;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    SeedPair p;
    if (seed_pair(s, t, p)) out.push_back(p);
  }
  return out;
}

/// The conforming icosphere: equal radii halfway between the largest
/// circumradius and 0.45 (< 1, so inner seeds stay on their side).
inline RefinedSurface conforming_icosphere(int subdivisions = 3, double scale = 1.0) {
  RefinedSurface s = perturbed_icosphere(subdivisions, 0.01, 42);
  const double r = 0.5 * (max_circumradius(s) + 0.45);
  for (auto& v : s.vertices) v = v * scale;
  s.radius.assign(s.vertices.size(), r * scale);
  return s;
}

/// Sites at h·(i, j, k) for i, j, k in [lo, hi], each moved by a uniform
/// offset in ±jitter·h per axis (drawn x, y, z in lattice order; none when
/// jitter is 0); the sites with all of i, j, k in [inside_lo, inside_hi] are
/// inside, the rest outside (no surface: triangle -1, patch 0).
inline DualSites lattice_sites(int lo, int hi, int inside_lo, int inside_hi, double h,
                               double jitter, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-jitter * h, jitter * h);
  auto in = [&](int x) { return x >= inside_lo && x <= inside_hi; };
  DualSites s;
  for (int i = lo; i <= hi; ++i)
    for (int j = lo; j <= hi; ++j)
      for (int k = lo; k <= hi; ++k) {
        Vec3 p{i * h, j * h, k * h};
        if (jitter > 0) p += Vec3{u(rng), u(rng), u(rng)};
        s.points.push_back(p);
        s.inside.push_back(in(i) && in(j) && in(k) ? 1 : 0);
        s.triangle.push_back(-1);
        s.patch.push_back(0);
      }
  return s;
}

}  // namespace urbanvoro::test
