// The failure kinds of Delft LoD2.2 (issue 5), each on a small domain built
// in code: buildings touching along an edge only (a non-manifold union that
// CGAL refuses until the buildings are offset by 1 mm), a crack in a
// building's bottom stitched by merging a point, a roof ridge written as two
// rims a few millimetres apart (repaired by merging close points), a fluid
// pocket sealed off under a building, and solids that must never reach
// CGAL's corefinement (self-intersecting).
#include <gtest/gtest.h>

#include <cmath>

#include "core/assemble/assemble.h"
#include "core/assemble/boolean.h"
#include "domain_shapes.h"

namespace urbanvoro {
namespace {

using test::add_box;
using test::add_point;
using test::add_triangle;

std::size_t faces_of(const Domain& d, const std::string& patch) {
  for (const auto& p : d.patches)
    if (p.name == patch) return p.faces;
  return 0;
}

std::string notes(const AssembleReport& r) {
  std::string s;
  for (const auto& n : r.notes) s += n + "\n";
  return s;
}

/// Quad (a, b, c, d) as two triangles facing along `out`.
void quad(TriangleSoup& s, Vec3 a, Vec3 b, Vec3 c, Vec3 d, Vec3 out,
          const std::string& patch = "Buildings") {
  if (dot(cross(b - a, c - a), out) < 0) std::swap(b, d);
  const auto ia = add_point(s, a), ib = add_point(s, b), ic = add_point(s, c), id = add_point(s, d);
  add_triangle(s, ia, ib, ic, patch);
  add_triangle(s, ia, ic, id, patch);
}

// Two buildings touching along one vertical edge only: their union is not a
// 2-manifold (four faces on one edge), which CGAL's corefinement refuses.
// Offset outward by 1 mm they overlap in a thin prism along that edge: the
// union is one solid, the domain valid and one shell.
TEST(AssembleBoolean, BuildingsTouchingAlongAnEdgeAreOffsetAndUnited) {
  TriangleSoup s = test::city_box();
  add_box(s, {1, 1, 0}, {2, 2, 1}, "Buildings");
  add_box(s, {2, 2, 0}, {3, 3, 1}, "Buildings");

  AssembleOptions no_offset;
  no_offset.touch_offset = 0;
  const AssembleResult r0 = assemble(s, no_offset);
  EXPECT_FALSE(r0.valid());

  const AssembleResult r = assemble(s);
  ASSERT_TRUE(r.valid()) << notes(r.report);
  const AssembleReport& rep = r.report;
  EXPECT_TRUE(rep.intersections_resolved);
  EXPECT_EQ(rep.solids_united, 2u);
  EXPECT_EQ(rep.buildings_skipped, 0u);
  EXPECT_EQ(rep.buildings_offset, 2u);
  EXPECT_EQ(rep.offset_groups, 1u);
  EXPECT_EQ(rep.buildings_offset_scaled, 0u);  // boxes: mitered, every plane moves 1 mm
  EXPECT_NEAR(rep.offset_max_displacement, 1e-3 * std::sqrt(3.0), 1e-12);
  EXPECT_EQ(rep.buildings_out, 1u);  // one solid now
  const Domain& d = r.validation.domain;
  EXPECT_EQ(d.shell_count, 1u);
  // Two unit boxes grown by 1 mm (below the terrain too, which cuts them),
  // minus their overlap: 48 - 2 - (area above ground × 1 mm), within 1e-4.
  const double grown = 2 * (1.002 * 1.002 * 1.001) - 0.002 * 0.002 * 1.001;
  EXPECT_NEAR(rep.volume_after, 48 - grown, 1e-9);
  EXPECT_GT(faces_of(d, "Buildings"), 0u);
  EXPECT_GT(faces_of(d, "Terrain"), 0u);
  EXPECT_EQ(faces_of(d, "Top"), 32u);
  bool said = false;
  for (const auto& n : rep.notes)
    said |= n.find("offset 2 buildings (1 groups) outward by 0.001") != std::string::npos;
  EXPECT_TRUE(said) << notes(rep);
}

// A building whose front wall has a point a hundredth of a micrometre off
// its bottom's edge, close to the corner (Delft LoD2.2 buildings 31, 69 and
// 111): the bottom leaves a 3-edge crack whose fill would fold. The crack
// is stitched by merging that point into the corner, which adds no face;
// the building must then be validated again (it used to be refused on its
// first validation).
TEST(AssembleBoolean, CrackInABuildingBottomIsStitched) {
  TriangleSoup s = test::city_box();
  // Not on the terrain's cells: its bottom duplicates no terrain triangle.
  const Vec3 lo{1.2, 1.2, 0}, hi{1.8, 1.8, 0.7};
  const Vec3 t{lo.x + 0.06, lo.y + 1e-8, 0};  // on the front wall's bottom edge, almost
  const Vec3 A{lo.x, lo.y, 0}, B{hi.x, lo.y, 0}, C{hi.x, hi.y, 0}, D{lo.x, hi.y, 0};
  const Vec3 A1{lo.x, lo.y, hi.z}, B1{hi.x, lo.y, hi.z}, C1{hi.x, hi.y, hi.z}, D1{lo.x, hi.y, hi.z};
  quad(s, A, B, C, D, {0, 0, -1});     // bottom, without t
  quad(s, A1, B1, C1, D1, {0, 0, 1});  // roof
  quad(s, B, C, C1, B1, {1, 0, 0});    // right
  quad(s, C, D, D1, C1, {0, 1, 0});    // back
  quad(s, D, A, A1, D1, {-1, 0, 0});   // left
  const auto ia = add_point(s, A), ib = add_point(s, B), it = add_point(s, t),
             ia1 = add_point(s, A1), ib1 = add_point(s, B1);
  add_triangle(s, ia, it, ia1, "Buildings");  // front wall through t
  add_triangle(s, it, ib1, ia1, "Buildings");
  add_triangle(s, it, ib, ib1, "Buildings");

  const AssembleResult r = assemble(s);
  ASSERT_TRUE(r.valid()) << notes(r.report);
  EXPECT_EQ(r.report.buildings_skipped, 0u);
  EXPECT_EQ(r.report.solids_united, 1u);
  bool stitched = false;
  for (const auto& h : r.report.holes)
    if (h.where == "building 0") {
      EXPECT_TRUE(h.closed) << h.what;
      EXPECT_EQ(h.edges, 3u);
      EXPECT_EQ(h.closed_as, "stitched crack");
      stitched = true;
    }
  EXPECT_TRUE(stitched);
  EXPECT_NEAR(r.report.volume_after, 48 - 0.6 * 0.6 * 0.7, 1e-3);
}

/// A box building [lo, hi] whose roof ridge point at the top's corner `hi`
/// is written twice, once `gap` off, in different faces (Delft LoD2.2
/// building 55: two rims of a ridge a few millimetres apart).
void add_box_with_split_corner(TriangleSoup& s, Vec3 lo, Vec3 hi, double gap) {
  TriangleSoup box;
  add_box(box, lo, hi, "Buildings");
  std::uint32_t corner = UINT32_MAX;
  for (std::uint32_t v = 0; v < box.points.size(); ++v)
    if (box.points[v] == hi) corner = v;
  const std::uint32_t twin = add_point(box, hi + Vec3{gap, 0, 0});
  // The faces on the right side (x = hi.x) get the twin.
  for (auto& t : box.triangles) {
    bool right = true;
    for (auto v : t) right &= box.points[v].x == hi.x || v == corner;
    if (right)
      for (auto& v : t)
        if (v == corner) v = twin;
  }
  const std::uint32_t base = static_cast<std::uint32_t>(s.points.size());
  for (const auto& p : box.points) s.points.push_back(p);
  for (std::size_t t = 0; t < box.triangles.size(); ++t) {
    const auto& tr = box.triangles[t];
    add_triangle(s, base + tr[0], base + tr[1], base + tr[2], "Buildings");
  }
}

TEST(AssembleBoolean, MergeClosePointsJoinsTheRimsOfACrack) {
  TriangleSoup b;
  add_box_with_split_corner(b, {0, 0, 0}, {1, 1, 1}, 3e-3);
  ASSERT_FALSE(validate(b).valid());
  TriangleSoup finer = b;
  EXPECT_EQ(merge_close_points(finer, 1e-3), 0u);  // the rims are 3 mm apart
  EXPECT_EQ(merge_close_points(b, 1e-2), 1u);
  const ValidationResult v = validate(b);
  ASSERT_TRUE(v.valid());
  EXPECT_NEAR(v.domain.enclosed_volume, 1.0, 1e-12);
}

TEST(AssembleBoolean, BuildingWithASplitRidgeIsRepairedAndKept) {
  TriangleSoup s = test::city_box();
  add_box_with_split_corner(s, {1.2, 1.2, 0}, {1.8, 1.8, 0.7}, 3e-3);
  AssembleOptions no_repair;
  no_repair.building_merge_tolerance = 0;
  EXPECT_FALSE(assemble(s, no_repair).valid());
  const AssembleResult r = assemble(s);
  ASSERT_TRUE(r.valid()) << notes(r.report);
  EXPECT_EQ(r.report.buildings_repaired, 1u);
  EXPECT_EQ(r.report.buildings_skipped, 0u);
  bool said = false;
  for (const auto& n : r.report.notes)
    said |= n.find("repaired building 0") != std::string::npos &&
            n.find("merged 1 points closer than 0.01") != std::string::npos;
  EXPECT_TRUE(said) << notes(r.report);
}

// An upside-down cup standing on the terrain: its cavity is fluid that no
// flow reaches, a shell of its own after the Boolean step. It is filled and
// reported; the domain stays one shell.
TEST(AssembleBoolean, SealedPocketUnderABuildingIsFilled) {
  TriangleSoup s = test::city_box();
  const double a = 1.2, b = 2.8, i0 = 1.6, i1 = 2.4, h = 1, c = 0.5;
  // Outside: roof and four walls.
  quad(s, {a, a, h}, {b, a, h}, {b, b, h}, {a, b, h}, {0, 0, 1});
  quad(s, {a, a, 0}, {b, a, 0}, {b, a, h}, {a, a, h}, {0, -1, 0});
  quad(s, {b, a, 0}, {b, b, 0}, {b, b, h}, {b, a, h}, {1, 0, 0});
  quad(s, {b, b, 0}, {a, b, 0}, {a, b, h}, {b, b, h}, {0, 1, 0});
  quad(s, {a, b, 0}, {a, a, 0}, {a, a, h}, {a, b, h}, {-1, 0, 0});
  // Bottom: the ring between the outer and the inner square.
  quad(s, {a, a, 0}, {b, a, 0}, {i1, i0, 0}, {i0, i0, 0}, {0, 0, -1});
  quad(s, {b, a, 0}, {b, b, 0}, {i1, i1, 0}, {i1, i0, 0}, {0, 0, -1});
  quad(s, {b, b, 0}, {a, b, 0}, {i0, i1, 0}, {i1, i1, 0}, {0, 0, -1});
  quad(s, {a, b, 0}, {a, a, 0}, {i0, i0, 0}, {i0, i1, 0}, {0, 0, -1});
  // The cavity: its walls face into it, its ceiling down.
  quad(s, {i0, i0, 0}, {i1, i0, 0}, {i1, i0, c}, {i0, i0, c}, {0, 1, 0});
  quad(s, {i1, i0, 0}, {i1, i1, 0}, {i1, i1, c}, {i1, i0, c}, {-1, 0, 0});
  quad(s, {i1, i1, 0}, {i0, i1, 0}, {i0, i1, c}, {i1, i1, c}, {0, -1, 0});
  quad(s, {i0, i1, 0}, {i0, i0, 0}, {i0, i0, c}, {i0, i1, c}, {1, 0, 0});
  quad(s, {i0, i0, c}, {i1, i0, c}, {i1, i1, c}, {i0, i1, c}, {0, 0, -1});

  const AssembleResult r = assemble(s);
  ASSERT_TRUE(r.valid()) << notes(r.report);
  EXPECT_EQ(r.report.sealed_pockets_filled, 1u);
  EXPECT_NEAR(r.report.sealed_pocket_volume, 0.8 * 0.8 * 0.5, 0.01);
  EXPECT_EQ(r.validation.domain.shell_count, 1u);
  // The cup and its cavity are both out of the fluid now.
  EXPECT_NEAR(r.report.volume_after, 48 - 1.6 * 1.6 * 1, 0.02);
}

// offset_outward on a box: every plane moves by the distance (a mitered
// corner moves √3 times as far); the topology and patches stay.
TEST(AssembleBoolean, OffsetOutwardMovesEveryPlaneOfABox) {
  TriangleSoup box;
  add_box(box, {0, 0, 0}, {1, 2, 3}, "Buildings", false, 2);
  detail::PatchedMesh m{box.points, box.triangles, box.triangle_patch};
  const detail::OffsetOutcome o = detail::offset_outward(m, 0.01);
  ASSERT_TRUE(o.ok);
  EXPECT_EQ(o.method, "mitered");
  EXPECT_NEAR(o.max_displacement, 0.01 * std::sqrt(3.0), 1e-12);
  EXPECT_EQ(m.triangles, box.triangles);
  TriangleSoup moved = box;
  moved.points = m.points;
  const ValidationResult v = validate(moved);
  ASSERT_TRUE(v.valid());
  EXPECT_NEAR(v.domain.enclosed_volume, 1.02 * 2.02 * 3.02, 1e-9);
  // Points on a side move with it; points inside a side stay in its plane.
  const Vec3 hi{1, 2, 3};
  for (std::size_t v = 0; v < m.points.size(); ++v)
    for (int a = 0; a < 3; ++a) {
      const double was = box.points[v][a];
      const double want = was == 0 ? -0.01 : was == hi[a] ? hi[a] + 0.01 : was;
      EXPECT_NEAR(m.points[v][a], want, 1e-12) << v << " " << a;
    }
}

// A notch narrower than twice the offset would close up under a mitered
// offset (its two walls cross): the solid is scaled about its centre instead.
TEST(AssembleBoolean, OffsetOutwardScalesWhereANotchWouldCloseUp) {
  // A U seen from the front: two posts 0.001 apart joined at the bottom,
  // extruded along y.
  const double g = 0.001;
  const std::vector<Vec3> outline = {{0, 0, 0},     {2 + g, 0, 0}, {2 + g, 0, 2}, {1 + g, 0, 2},
                                     {1 + g, 0, 1}, {1, 0, 1},     {1, 0, 2},     {0, 0, 2}};
  TriangleSoup u;
  const std::size_t n = outline.size();
  for (const auto& p : outline) add_point(u, p);
  for (const auto& p : outline) add_point(u, p + Vec3{0, 1, 0});
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint32_t j = (i + 1) % n;
    add_triangle(u, i, j, n + j, "Buildings");
    add_triangle(u, i, n + j, n + i, "Buildings");
  }
  // The front (y = 0) and back faces: the U as three convex pieces.
  const std::uint32_t caps[][4] = {{0, 1, 4, 5}, {0, 5, 6, 7}, {1, 2, 3, 4}};
  for (const auto& q : caps) {
    add_triangle(u, q[0], q[2], q[1], "Buildings");
    add_triangle(u, q[0], q[3], q[2], "Buildings");
    add_triangle(u, n + q[0], n + q[1], n + q[2], "Buildings");
    add_triangle(u, n + q[0], n + q[2], n + q[3], "Buildings");
  }
  const ValidationResult before = validate(u);
  ASSERT_TRUE(before.valid());
  detail::PatchedMesh m{before.domain.surface.points, before.domain.surface.triangles,
                        before.domain.surface.triangle_patch};
  const detail::OffsetOutcome o = detail::offset_outward(m, 0.001);
  ASSERT_TRUE(o.ok);
  EXPECT_EQ(o.method, "scaled");
  EXPECT_NEAR(o.max_displacement, 0.001, 1e-12);
  TriangleSoup moved = before.domain.surface;
  moved.points = m.points;
  EXPECT_TRUE(validate(moved).valid());
}

// Solids that break corefinement's preconditions never reach CGAL: a
// self-intersecting one is rejected by name, the others are subtracted.
TEST(AssembleBoolean, SelfIntersectingSolidNeverReachesCgal) {
  TriangleSoup domain;
  add_box(domain, {0, 0, 0}, {10, 10, 10}, "Box");
  TriangleSoup good, bad;
  add_box(good, {1, 1, 1}, {2, 2, 2}, "Buildings");
  add_box(bad, {5, 5, 5}, {7, 7, 7}, "Buildings");
  add_box(bad, {6, 6, 6}, {8, 8, 8}, "Buildings");  // one mesh, two crossing boxes
  auto patched = [](const TriangleSoup& s) {
    return detail::PatchedMesh{s.points, s.triangles, s.triangle_patch};
  };
  const detail::SubtractResult r =
      detail::subtract_solids(patched(domain), {patched(good), patched(bad)});
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.rejected_solids.size(), 1u);
  EXPECT_EQ(r.rejected_solids[0].first, 1u);
  EXPECT_EQ(r.rejected_solids[0].second, "intersects itself");
  TriangleSoup out;
  out.points = r.mesh.points;
  out.triangles = r.mesh.triangles;
  out.triangle_patch = r.mesh.patch;
  out.patch_names = {"Box"};
  const ValidationResult v = validate(out);
  ASSERT_TRUE(v.valid());
  EXPECT_NEAR(v.domain.enclosed_volume, 1000 - 1, 1e-9);
}

}  // namespace
}  // namespace urbanvoro
