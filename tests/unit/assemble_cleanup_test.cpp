// Cleaning an assembled domain (issue 5, "Clean what is left"): short edges
// collapse where that moves no feature, and only there; the result is a
// valid domain with the same volume. Detection of raw City4CFD output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/assemble/assemble.h"
#include "domain_shapes.h"

namespace urbanvoro {
namespace {

using test::add_box;

/// Box [0,4]² × [0,3], 4 × 4 squares per side, outward; patches by side
/// (Terrain at z = 0, Top, Sides), validated.
TriangleSoup valid_box() {
  TriangleSoup s;
  add_box(s, {0, 0, 0}, {4, 4, 3}, "Box", false, 4);
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    Vec3 c{};
    for (auto v : s.triangles[t]) c += s.points[v] / 3.0;
    s.triangle_patch[t] = s.patch_index(c.z == 0 ? "Terrain" : c.z == 3 ? "Top" : "Sides");
  }
  ValidationResult v = validate(s);
  EXPECT_TRUE(v.valid());
  return v.domain.surface;
}

std::uint32_t point_at(const TriangleSoup& s, Vec3 p) {
  for (std::uint32_t i = 0; i < s.points.size(); ++i)
    if (s.points[i] == p) return i;
  return UINT32_MAX;
}

/// Splits every face with edge {a, b} at a new point q (on that edge or
/// beside it): a short edge a–q appears.
std::uint32_t split_edge(TriangleSoup& s, std::uint32_t a, std::uint32_t b, Vec3 q) {
  const std::uint32_t m = static_cast<std::uint32_t>(s.points.size());
  s.points.push_back(q);
  const std::size_t n = s.triangles.size();
  for (std::size_t t = 0; t < n; ++t) {
    Triangle tr = s.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t x = tr[k], y = tr[(k + 1) % 3], z = tr[(k + 2) % 3];
      if ((x == a && y == b) || (x == b && y == a)) {
        s.triangles[t] = {x, m, z};
        s.triangles.push_back({m, y, z});
        s.triangle_patch.push_back(s.triangle_patch[t]);
        if (!s.triangle_source.empty()) s.triangle_source.push_back(s.triangle_source[t]);
        break;
      }
    }
  }
  return m;
}

double volume(const TriangleSoup& s) {
  double v = 0;
  for (const auto& t : s.triangles)
    v += dot(s.points[t[0]], cross(s.points[t[1]], s.points[t[2]])) / 6.0;
  return v;
}

TEST(AssembleCleanup, NeedleInAFlatPatchCollapses) {
  TriangleSoup s = valid_box();
  const std::size_t faces = s.triangles.size();
  // A point 1e-4 from a terrain grid point, inside the terrain: needles.
  const std::uint32_t a = point_at(s, {1, 1, 0}), b = point_at(s, {2, 1, 0});
  ASSERT_NE(a, UINT32_MAX);
  ASSERT_NE(b, UINT32_MAX);
  split_edge(s, a, b, {1.0001, 1, 0});
  ASSERT_TRUE(validate(s).valid());
  ASSERT_EQ(s.triangles.size(), faces + 2);
  const double diag = std::sqrt(4 * 4 + 4 * 4 + 3 * 3);
  const CollapseReport r = collapse_short_edges(s, 1e-4 * diag, 30, {});
  EXPECT_EQ(r.collapsed, 1u);
  EXPECT_FALSE(r.reverted);
  EXPECT_EQ(s.triangles.size(), faces);
  EXPECT_NEAR(r.shortest_edge_before, 1e-4, 1e-12);
  EXPECT_NEAR(r.shortest_edge_after, 0.75, 1e-12);  // the grid again (3 / 4 on the sides)
  EXPECT_NEAR(volume(s), 48, 1e-12);
  EXPECT_NEAR(r.volume_change, 0, 1e-12);
  // The grid point stayed where it was.
  EXPECT_NE(point_at(s, {1, 1, 0}), UINT32_MAX);
  EXPECT_EQ(point_at(s, {1.0001, 1, 0}), UINT32_MAX);
  ASSERT_TRUE(validate(s).valid());
}

TEST(AssembleCleanup, PointOnAStraightFeatureLineSlidesAlongIt) {
  TriangleSoup s = valid_box();
  const std::size_t faces = s.triangles.size();
  // On the box's bottom edge y = 0, z = 0 (a sharp edge and the boundary
  // between Terrain and Sides), 1e-4 from the grid point (1, 0, 0).
  const std::uint32_t a = point_at(s, {1, 0, 0}), b = point_at(s, {2, 0, 0});
  split_edge(s, a, b, {1.0001, 0, 0});
  ASSERT_TRUE(validate(s).valid());
  const CollapseReport r = collapse_short_edges(s, 1e-3, 30, {});
  EXPECT_EQ(r.collapsed, 1u);
  EXPECT_EQ(s.triangles.size(), faces);
  EXPECT_NEAR(volume(s), 48, 1e-12);
  EXPECT_NE(point_at(s, {1, 0, 0}), UINT32_MAX);
}

TEST(AssembleCleanup, PointThatWouldMoveAFeatureOrCornerStays) {
  TriangleSoup s = valid_box();
  // Beside the bottom edge (the Terrain–Sides boundary bends there), next
  // to the box corner (0, 0, 0): neither end may move.
  const std::uint32_t a = point_at(s, {0, 0, 0}), b = point_at(s, {1, 0, 0});
  split_edge(s, a, b, {1e-4, 0, 1e-5});
  ASSERT_TRUE(validate(s).valid());
  const TriangleSoup before = s;
  const CollapseReport r = collapse_short_edges(s, 1e-3, 30, {});
  EXPECT_EQ(r.collapsed, 0u);
  EXPECT_GE(r.kept_feature, 1u);
  EXPECT_EQ(s.triangles.size(), before.triangles.size());
  EXPECT_NE(point_at(s, {1e-4, 0, 1e-5}), UINT32_MAX);
  EXPECT_NE(point_at(s, {0, 0, 0}), UINT32_MAX);
}

TEST(AssembleCleanup, DetectsRawCity4cfdOutputByCoincidentFaces) {
  TriangleSoup s = valid_box();
  EXPECT_FALSE(detect_raw_city4cfd(s).raw());
  // A building standing on the terrain, written with its bottom, as
  // City4CFD does: its two bottom triangles repeat terrain triangles'
  // coordinates (with their own point indices).
  TriangleSoup raw;
  add_box(raw, {0, 0, 0}, {4, 4, 3}, "Box", true, 4);
  add_box(raw, {1, 1, 0}, {2, 2, 1}, "Buildings");
  const RawInputSigns signs = detect_raw_city4cfd(raw);
  EXPECT_TRUE(signs.raw());
  EXPECT_EQ(signs.coincident_faces, 4u);
}

}  // namespace
}  // namespace urbanvoro
