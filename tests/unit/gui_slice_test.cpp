// Cross-sections of polyhedral meshes (core/voronoi/slice.h), the GUI's slice
// layer: the polygons must be the exact sections of the cells, on the plane,
// covering the mesh's own cross-section once.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "core/voronoi/build_voronoi.h"
#include "core/voronoi/slice.h"
#include "export_test_meshes.h"
#include "tests/unit/voronoi_fixtures.h"

namespace urbanvoro {
namespace {

double total_area(const MeshSlice& s) {
  double a = 0;
  for (std::size_t i = 0; i < s.size(); ++i) a += s.area(i);
  return a;
}

TEST(GuiSlice, AHexBlockCutThroughItsCellCentresGivesOneRectanglePerColumn) {
  const PolyMesh m = test::hex_block(4, 3, 5, {1.0, 2.0, 0.5});
  const MeshSlice s = slice_mesh(m, {{0, 0, 1}, 1.3});
  ASSERT_EQ(s.size(), 12u);
  std::set<std::uint32_t> cells(s.cell.begin(), s.cell.end());
  EXPECT_EQ(cells.size(), 12u);
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(s.offsets[i + 1] - s.offsets[i], 4u);
    EXPECT_NEAR(s.area(i), 2.0, 1e-12);
    EXPECT_EQ(s.cell[i] / 12, 2u);  // the third layer (z in [1, 1.5])
    for (std::uint32_t k = s.offsets[i]; k < s.offsets[i + 1]; ++k)
      EXPECT_NEAR(s.points[k].z, 1.3, 1e-12);
  }
}

TEST(GuiSlice, APlaneThroughGridPointsCutsOneLayerOnceNotTwice) {
  const PolyMesh m = test::hex_block(3, 3, 3);
  const MeshSlice s = slice_mesh(m, {{0, 0, 2}, 2.0});  // z = 1: a grid plane, normal not unit
  EXPECT_EQ(s.size(), 9u);
  EXPECT_NEAR(total_area(s), 9.0, 1e-12);
}

TEST(GuiSlice, ACellThatOnlyTouchesThePlaneAtACornerGivesNoPolygon) {
  const PolyMesh m = test::hex_block(1, 1, 1);
  EXPECT_EQ(slice_mesh(m, {{1, 1, 1}, 3.0}).size(), 0u);  // through corner (1,1,1) only
  EXPECT_EQ(slice_mesh(m, {{1, 1, 0}, 2.0}).size(), 0u);  // along the edge x = y = 1
  EXPECT_EQ(slice_mesh(m, {{1, 1, 1}, 2.9}).size(), 1u);  // just inside: a small triangle
}

TEST(GuiSlice, ATiltedPlaneCoversTheBlocksSectionAndWindsAlongTheNormal) {
  const PolyMesh m = test::hex_block(6, 6, 6);
  const double theta = 0.2;  // the plane stays between z = 2.0 and 3.2 across y
  const Vec3 n{0, std::sin(theta), std::cos(theta)};
  const MeshSlice s = slice_mesh(m, {n, std::cos(theta) * 2.0});
  // Section of [0,6]^3 by a plane tilted about x: 6 by 6 / cos(theta).
  EXPECT_NEAR(total_area(s), 36.0 / std::cos(theta), 1e-9);
  for (std::size_t i = 0; i < s.size(); ++i) {
    Vec3 w{0, 0, 0};
    for (std::uint32_t k = s.offsets[i]; k < s.offsets[i + 1]; ++k) {
      const Vec3 &p = s.points[k], &q = s.points[k + 1 < s.offsets[i + 1] ? k + 1 : s.offsets[i]];
      w += cross(p, q);
      EXPECT_NEAR(dot(n, p), std::cos(theta) * 2.0, 1e-12);
    }
    EXPECT_GT(dot(w, n), 0) << "polygon " << i << " winds against the normal";
  }
}

// Independent construction for convex cells: the section is the convex hull
// of the points where the plane cuts the cell's edges.
double hull_section_area(const PolyMesh& m, const std::vector<std::uint32_t>& faces, const Vec3& n,
                         double d, bool& cut) {
  std::vector<Vec3> pts;
  for (auto f : faces)
    for (std::uint32_t k = m.face_offsets[f]; k < m.face_offsets[f + 1]; ++k) {
      const Vec3& p = m.points[m.face_points[k]];
      const Vec3& q =
          m.points[m.face_points[k + 1 < m.face_offsets[f + 1] ? k + 1 : m.face_offsets[f]]];
      const double sp = dot(n, p) - d, sq = dot(n, q) - d;
      if ((sp >= 0) != (sq >= 0)) pts.push_back(p + (q - p) * (sp / (sp - sq)));
    }
  cut = !pts.empty();
  if (pts.size() < 3) return 0;
  // 2D coordinates in the plane, then Andrew's monotone chain.
  const Vec3 u = normalized(cross(n, std::abs(n.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0}));
  const Vec3 v = cross(n, u);
  std::vector<std::pair<double, double>> p2;
  for (const Vec3& p : pts) p2.emplace_back(dot(p, u), dot(p, v));
  std::sort(p2.begin(), p2.end());
  auto turn = [](auto o, auto a, auto b) {
    return (a.first - o.first) * (b.second - o.second) -
           (a.second - o.second) * (b.first - o.first);
  };
  std::vector<std::pair<double, double>> h(2 * p2.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p2.size(); ++i) {
    while (k >= 2 && turn(h[k - 2], h[k - 1], p2[i]) <= 0) --k;
    h[k++] = p2[i];
  }
  for (std::size_t i = p2.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && turn(h[k - 2], h[k - 1], p2[i]) <= 0) --k;
    h[k++] = p2[i];
  }
  h.resize(k - 1);
  double a = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const auto& p = h[i];
    const auto& q = h[(i + 1) % h.size()];
    a += p.first * q.second - q.first * p.second;
  }
  return 0.5 * std::abs(a);
}

TEST(GuiSlice, VoronoiCellsMatchTheConvexHullOfTheirEdgeCuts) {
  // Jittered lattice sites: inside in [0,4]^3, a ring of outside sites around it.
  const DualSites sites = test::lattice_sites(-2, 6, 0, 4, 1.0, 0.3, 7);
  const PolyMesh m = build_voronoi_dual(sites, {"outside"}, nullptr);
  ASSERT_EQ(m.cell_count, 125u);
  std::vector<std::vector<std::uint32_t>> cell_faces(m.cell_count);
  for (std::uint32_t f = 0; f < m.face_count(); ++f) {
    cell_faces[m.owner[f]].push_back(f);
    if (f < m.internal_face_count()) cell_faces[m.neighbour[f]].push_back(f);
  }
  const Vec3 n = normalized(Vec3{0.3, -0.5, 1.0});
  const double d = dot(n, Vec3{2.1, 1.9, 2.2});
  const MeshSlice s = slice_mesh(m, {n, d});
  std::size_t expected = 0;
  std::vector<double> area(m.cell_count, 0);
  for (std::size_t i = 0; i < s.size(); ++i) area[s.cell[i]] += s.area(i);
  for (std::size_t c = 0; c < m.cell_count; ++c) {
    bool cut = false;
    const double want = hull_section_area(m, cell_faces[c], n, d, cut);
    expected += cut;
    EXPECT_NEAR(area[c], want, 1e-9 * std::max(1.0, want)) << "cell " << c;
  }
  EXPECT_GT(expected, 15u);
  EXPECT_EQ(s.size(), expected);  // convex cells: one polygon each
}

void expect_same_slice(const MeshSlice& a, const MeshSlice& b) {
  ASSERT_EQ(a.cell, b.cell);
  ASSERT_EQ(a.offsets, b.offsets);
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) ASSERT_EQ(a.points[i], b.points[i]) << i;
}

TEST(GuiSlice, TheIndexGivesExactlyTheFullScansSlicesOnGridAndTiltedPlanes) {
  // Grid planes exercise the symbolic perturbation (points exactly on the
  // plane), where a face box touching the plane must not be pruned.
  const PolyMesh m = test::hex_block(7, 5, 6, {1.0, 2.0, 0.5});
  const SliceIndex index(m);
  const std::vector<SlicePlane> planes = {
      {{0, 0, 1}, 1.5},  {{0, 0, 2}, 2.0},     {{1, 0, 0}, 3.0}, {{0, 1, 0}, 4.0},
      {{1, 1, 1}, 6.0},  {{0.2, 0.3, 1}, 1.7}, {{0, 0, 1}, 0.0}, {{0, 0, 1}, 3.0},
      {{0, 0, 1}, -1.0}, {{-1, 0.5, 0}, -2.0}};
  for (const auto& p : planes) {
    SCOPED_TRACE(testing::Message() << "plane n=" << p.normal.x << "," << p.normal.y << ","
                                    << p.normal.z << " d=" << p.offset);
    expect_same_slice(index.slice(p), slice_mesh(m, p));
  }
}

TEST(GuiSlice, TheIndexVisitsAFractionOfTheFacesOfALargeVoronoiMesh) {
  const int n = 24;
  const DualSites sites = test::lattice_sites(-1, n, 0, n - 1, 1.0, 0.3, 11);
  const PolyMesh m = build_voronoi_dual(sites, {"outside"}, nullptr);
  const SliceIndex index(m);
  const SlicePlane plane{normalized(Vec3{0.2, 0.3, 1.0}), 0.5 * n};
  const MeshSlice fast = index.slice(plane);
  expect_same_slice(fast, slice_mesh(m, plane));
  EXPECT_GT(fast.size(), static_cast<std::size_t>(n * n / 2));
  // A plane through a 24^3 mesh crosses a few percent of its faces.
  EXPECT_LT(index.last_candidates(), m.face_count() / 5) << m.face_count();
}

}  // namespace
}  // namespace urbanvoro
