#pragma once
// Small surfaces built in code for the validation tests and benchmark
// (tests/unit/domain_*_test.cpp, tests/bench/domain_bench.cpp).
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "core/io/triangle_soup.h"

namespace urbanvoro::test {

/// Appends a point and returns its index.
inline std::uint32_t add_point(TriangleSoup& s, Vec3 p) {
  s.points.push_back(p);
  return static_cast<std::uint32_t>(s.points.size() - 1);
}

/// Appends triangle (a, b, c) in patch `patch`, remembering "<memory>:line"
/// where line = the triangle's position + 1 (as a reader would).
inline void add_triangle(TriangleSoup& s, std::uint32_t a, std::uint32_t b, std::uint32_t c,
                         const std::string& patch = "default") {
  if (s.source_files.empty()) s.source_files.push_back("test.obj");
  s.triangles.push_back({a, b, c});
  s.triangle_patch.push_back(s.patch_index(patch));
  s.triangle_source.push_back(
      SourceLocation{0, static_cast<std::uint32_t>(s.triangles.size()) + 100, 0});
}

/// Axis-aligned box [lo, hi], each side split into n × n squares of two
/// triangles, normals pointing out of the box (or into it with `inward`).
/// Vertices are shared within the box; a box added next to another repeats
/// the shared coordinates exactly, which validation merges.
inline void add_box(TriangleSoup& s, Vec3 lo, Vec3 hi, const std::string& patch = "default",
                    bool inward = false, int n = 1) {
  std::map<std::tuple<int, int, int>, std::uint32_t> index;
  auto coord = [&](int a, int i) { return lo[a] + (hi[a] - lo[a]) * (double(i) / n); };
  auto vertex = [&](int i, int j, int k) {
    auto key = std::make_tuple(i, j, k);
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    const std::uint32_t v = add_point(s, {coord(0, i), coord(1, j), coord(2, k)});
    index.emplace(key, v);
    return v;
  };
  // For each axis a and side (0 = low, 1 = high): the other two axes (u, v)
  // such that u × v points along +a; on the low side the quad is reversed.
  for (int a = 0; a < 3; ++a) {
    const int u = (a + 1) % 3, v = (a + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      const bool outward_positive = (side == 1) != inward;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          auto at = [&](int di, int dj) {
            int c[3];
            c[a] = side * n;
            c[u] = i + di;
            c[v] = j + dj;
            return vertex(c[0], c[1], c[2]);
          };
          const std::uint32_t p00 = at(0, 0), p10 = at(1, 0), p11 = at(1, 1), p01 = at(0, 1);
          if (outward_positive) {
            add_triangle(s, p00, p10, p11, patch);
            add_triangle(s, p00, p11, p01, patch);
          } else {
            add_triangle(s, p00, p11, p10, patch);
            add_triangle(s, p00, p01, p11, patch);
          }
        }
    }
  }
}

inline TriangleSoup unit_cube(const std::string& patch = "default") {
  TriangleSoup s;
  add_box(s, {0, 0, 0}, {1, 1, 1}, patch);
  return s;
}

/// City4CFD-like raw domain [0,4]² × [0,3]: 4 × 4 cells per side, normals
/// into the fluid as City4CFD writes them, patches Terrain and Top and
/// either one per side (Side_1, Side_2, Front, Back) or all sides in "Sides".
inline TriangleSoup city_box(bool patch_per_side = true) {
  TriangleSoup s;
  add_box(s, {0, 0, 0}, {4, 4, 3}, "Box", /*inward=*/true, 4);
  TriangleSoup out = s;
  out.patch_names.clear();
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    Vec3 c{};
    for (auto v : s.triangles[t]) c += s.points[v] / 3.0;
    const std::string side = !patch_per_side ? "Sides"
                             : c.x == 0      ? "Side_1"
                             : c.x == 4      ? "Side_2"
                             : c.y == 0      ? "Front"
                                             : "Back";
    out.triangle_patch[t] = out.patch_index(c.z == 0 ? "Terrain" : c.z == 3 ? "Top" : side);
  }
  return out;
}

/// For each manifold edge (a, b) with a < b of a closed surface, calls
/// `visit(a, b, cos)` with the cosine between its two faces' unit normals
/// (1 on a flat surface, -1 where it folds back on itself).
template <class Visit>
void for_each_edge_dihedral(const TriangleSoup& s, Visit&& visit) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::size_t>> faces_of;
  for (std::size_t f = 0; f < s.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const auto a = s.triangles[f][k], b = s.triangles[f][(k + 1) % 3];
      faces_of[{std::min(a, b), std::max(a, b)}].push_back(f);
    }
  auto normal = [&](std::size_t f) {
    const auto& t = s.triangles[f];
    const Vec3 n = cross(s.points[t[1]] - s.points[t[0]], s.points[t[2]] - s.points[t[0]]);
    return n / length(n);
  };
  for (const auto& [e, fs] : faces_of)
    if (fs.size() == 2) visit(e.first, e.second, dot(normal(fs[0]), normal(fs[1])));
}

/// Edges of an oriented closed surface whose two faces close up to less than
/// `deg` degrees (180 on a flat surface, 0 where it folds back on itself):
/// refinement cannot converge at such a fold (C1, thesis §3.2.3), so
/// assembly must not make any.
inline std::size_t folds_sharper_than(const TriangleSoup& s, double deg) {
  const double limit = std::cos((180 - deg) * M_PI / 180);
  std::size_t n = 0;
  for_each_edge_dihedral(s, [&](std::uint32_t, std::uint32_t, double c) { n += c < limit; });
  return n;
}

}  // namespace urbanvoro::test
