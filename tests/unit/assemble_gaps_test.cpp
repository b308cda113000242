// Gap closing between building solids before the Boolean step (gaps.cpp;
// issue 3's Delft LoD1.2 divergence): walls of two buildings standing less
// than the geometric tolerance apart must not leave a slot of fluid (nor,
// once snapped, a wedge of a fraction of a degree: thesis §3.2.3 C1/C2 then
// force the spheres to zero), and wider gaps must stay as they are.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "assemble_fixtures.h"
#include "core/assemble/assemble.h"
#include "core/assemble/boolean.h"
#include "domain_shapes.h"

namespace urbanvoro {
namespace {

using test::add_box;
using test::add_point;
using test::add_triangle;
using test::notes;
using test::prism;

/// The narrowest fluid gap between building faces that face each other:
/// from points of every building face (centroid and towards the corners),
/// the distance along its fluid-side normal to the first building face
/// crossed that shares no vertex with it (the thickness of a slot there).
/// The assembled surface is oriented out of the fluid, so the fluid side is
/// against the normal. Brute force: test domains only.
double narrowest_building_gap(const Domain& d) {
  const TriangleSoup& s = d.surface;
  auto building = [&](std::size_t t) {
    return s.patch_names[s.triangle_patch[t]].rfind("Buildings", 0) == 0;
  };
  double best = INFINITY;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    if (!building(t)) continue;
    const auto& T = s.triangles[t];
    const Vec3 a = s.points[T[0]], b = s.points[T[1]], c = s.points[T[2]];
    Vec3 n = cross(b - a, c - a);
    n = n / length(n);
    const Vec3 dir = -1.0 * n;  // into the fluid
    for (const Vec3 w : {Vec3{1. / 3, 1. / 3, 1. / 3}, Vec3{0.8, 0.1, 0.1}, Vec3{0.1, 0.8, 0.1},
                         Vec3{0.1, 0.1, 0.8}}) {
      const Vec3 o = w.x * a + w.y * b + w.z * c;
      for (std::size_t u = 0; u < s.triangles.size(); ++u) {
        if (u == t || !building(u)) continue;
        const auto& U = s.triangles[u];
        bool adjacent = false;
        for (auto x : T)
          for (auto y : U) adjacent |= x == y;
        if (adjacent) continue;
        // Möller–Trumbore.
        const Vec3 p0 = s.points[U[0]], e1 = s.points[U[1]] - p0, e2 = s.points[U[2]] - p0;
        const Vec3 pv = cross(dir, e2);
        const double det = dot(e1, pv);
        if (std::abs(det) < 1e-14) continue;
        const Vec3 tv = o - p0;
        const double uu = dot(tv, pv) / det;
        const Vec3 qv = cross(tv, e1);
        const double vv = dot(dir, qv) / det;
        const double tt = dot(e2, qv) / det;
        if (uu >= 0 && vv >= 0 && uu + vv <= 1 && tt > 0) best = std::min(best, tt);
      }
    }
  }
  return best;
}

// The two buildings of the tests: A over [1.2, 2] × [1.25, 2.75], roof 1;
// B to its right, its wall facing A's at x = 2 + gap (by its two ends),
// roof 0.7, the other walls clear of the terrain's grid lines by more than
// the tolerance (so snapping has nothing else to do).
const double kA = 0.8 * 1.5 * 1.0;
void building_a(TriangleSoup& s) {
  prism(s, {1.2, 1.25, 0}, {2.0, 1.25, 0}, {2.0, 2.75, 0}, {1.2, 2.75, 0}, 1.0);
}
void building_b(TriangleSoup& s, double gap0, double gap1, double y0 = 1.4, double y1 = 2.6) {
  prism(s, {2.0 + gap0, y0, 0}, {2.8, y0, 0}, {2.8, y1, 0}, {2.0 + gap1, y1, 0}, 0.7);
}
double volume_b(double gap0, double gap1, double y0 = 1.4, double y1 = 2.6) {
  return (0.8 - 0.5 * (gap0 + gap1)) * (y1 - y0) * 0.7;
}

AssembleOptions exact() {
  AssembleOptions o;
  o.close_gaps = false;
  o.snap_tolerance = 0;
  return o;
}

// Two buildings whose facing walls stand 2 cm apart, parallel (the Delft
// LoD1.2 slot at (-13.9, 53.3): 2–2.6 cm). The lower one's wall moves onto
// the taller one's and 1 mm inside: after the Boolean step one building
// solid, no slot, and the fluid lost is the slot's volume.
TEST(AssembleGaps, ParallelWallsTwoCentimetresApartAreClosed) {
  const double gap = 0.02;
  TriangleSoup s = test::city_box(false);
  // Not on the terrain cells (bottoms on no terrain triangle) and of
  // different depths, so no face of one lies in a plane of the other.
  building_a(s);
  building_b(s, gap, gap);

  const AssembleResult open = assemble(s, exact());
  ASSERT_TRUE(open.valid()) << notes(open.report);
  EXPECT_EQ(open.report.buildings_out, 2u);
  EXPECT_NEAR(open.report.volume_after, 48 - kA - volume_b(gap, gap), 1e-9);
  EXPECT_NEAR(narrowest_building_gap(open.validation.domain), gap, 1e-9);

  const AssembleResult r = assemble(s);
  ASSERT_TRUE(r.valid()) << notes(r.report);
  const AssembleReport& rep = r.report;
  EXPECT_EQ(rep.buildings_skipped, 0u);
  EXPECT_EQ(rep.buildings_out, 1u) << notes(rep);
  const GapReport& g = rep.gaps;
  EXPECT_DOUBLE_EQ(g.tolerance, 0.1);
  EXPECT_DOUBLE_EQ(g.margin, 1e-3);
  EXPECT_EQ(g.buildings_changed, 1u);
  ASSERT_EQ(g.building_ids.size(), 1u);
  EXPECT_EQ(g.vertices_moved, 4u);  // B's facing wall
  EXPECT_EQ(g.vertices_lowered, 2u);
  EXPECT_TRUE(g.reverted.empty());
  // Bottom corners go down by as much as they move sideways, plus 1 mm.
  EXPECT_NEAR(g.max_displacement, std::hypot(gap + 1e-3, gap + 2e-3), 1e-9);
  // No building faces face each other across the fluid closer than the
  // tolerance any more (the terrain is not a building face).
  EXPECT_GT(narrowest_building_gap(r.validation.domain), 0.1);
  // The fluid lost is the slot: gap × B's wall height × its length.
  const double slot = gap * 0.7 * 1.2;
  EXPECT_NEAR(rep.volume_after, open.report.volume_after - slot, 1e-9);
  bool said = false;
  for (const auto& n : rep.notes)
    said |= n.find(
                "closed gaps narrower than 0.1 between buildings: moved 4 vertices of 1 "
                "buildings") == 0;
  EXPECT_TRUE(said) << notes(rep);
}

// The walls 1 cm apart at one end and 5 cm at the other (a wedge of 2.3°,
// as snapping leaves of a slot whose near end it merged): every vertex of
// the facing wall moves by its own gap, so the wedge closes.
TEST(AssembleGaps, WedgeShapedGapIsClosed) {
  const double near_gap = 0.01, far_gap = 0.05;
  TriangleSoup s = test::city_box(false);
  building_a(s);
  building_b(s, near_gap, far_gap);

  const AssembleResult open = assemble(s, exact());
  ASSERT_TRUE(open.valid()) << notes(open.report);
  EXPECT_NEAR(open.report.volume_after, 48 - kA - volume_b(near_gap, far_gap), 1e-9);
  EXPECT_LT(narrowest_building_gap(open.validation.domain), far_gap);

  const AssembleResult r = assemble(s);
  ASSERT_TRUE(r.valid()) << notes(r.report);
  const AssembleReport& rep = r.report;
  EXPECT_EQ(rep.buildings_out, 1u) << notes(rep);
  EXPECT_EQ(rep.gaps.buildings_changed, 1u);
  EXPECT_EQ(rep.gaps.vertices_moved, 4u);
  EXPECT_GT(narrowest_building_gap(r.validation.domain), 0.1);
  // The wedge's volume: mean gap × height × length.
  const double wedge = 0.5 * (near_gap + far_gap) * 0.7 * 1.2;
  EXPECT_NEAR(rep.volume_after, open.report.volume_after - wedge, 1e-9);
}

// A wall 3.6 cm in front of its neighbour's corner that runs on past it
// (Delft LoD1.2 at (-10.6, 55.6): 1.2 m past building 34's corner): moving
// only its near end onto A would tilt it into a wedge of under a degree
// against A's wall, so it keeps its place; the parallel slot stays, and no
// edge of the domain folds sharper than 20 degrees.
TEST(AssembleGaps, WallRunningPastTheNeighboursCornerDoesNotTiltIntoAWedge) {
  const double gap = 0.036;
  TriangleSoup s = test::city_box(false);
  building_a(s);                      // its corner at y = 2.75
  building_b(s, gap, gap, 2.2, 3.4);  // facing wall y in [2.2, 3.4]
  const AssembleResult r = assemble(s);
  ASSERT_TRUE(r.valid()) << notes(r.report);
  const GapReport& g = r.report.gaps;
  EXPECT_EQ(g.vertices_moved, 0u) << notes(r.report);
  EXPECT_GT(g.vertices_kept_tilting, 0u);
  EXPECT_EQ(r.report.buildings_out, 2u);
  EXPECT_EQ(test::folds_sharper_than(r.validation.domain.surface, 20), 0u);
  EXPECT_NEAR(narrowest_building_gap(r.validation.domain), gap, 1e-9);
  EXPECT_NEAR(r.report.volume_after, 48 - kA - volume_b(gap, gap, 2.2, 3.4), 1e-9);
}

// Walls 15 cm apart (wider than the 10 cm tolerance): nothing moves, two
// building solids, the gap as built.
TEST(AssembleGaps, GapWiderThanTheToleranceStaysOpen) {
  const double gap = 0.15;
  TriangleSoup s = test::city_box(false);
  building_a(s);
  building_b(s, gap, gap);
  const AssembleResult r = assemble(s);
  ASSERT_TRUE(r.valid()) << notes(r.report);
  const GapReport& g = r.report.gaps;
  EXPECT_DOUBLE_EQ(g.tolerance, 0.1);
  EXPECT_EQ(g.buildings_changed, 0u);
  EXPECT_EQ(g.vertices_moved, 0u);
  EXPECT_EQ(g.max_displacement, 0.0);
  EXPECT_EQ(r.report.buildings_out, 2u);
  EXPECT_NEAR(narrowest_building_gap(r.validation.domain), gap, 1e-9);
  EXPECT_NEAR(r.report.volume_after, 48 - kA - volume_b(gap, gap), 1e-9);
}

// Walls of the same depth side by side, 3 cm apart: the moving wall's
// corners approach A along the planes of its front and back, so they end up
// in those planes (one margin past A's wall) and the fronts continue each
// other without a step.
TEST(AssembleGaps, AlignedBuildingsBecomeOneWithFlushFronts) {
  const double gap = 0.03;
  TriangleSoup s = test::city_box(false);
  building_a(s);
  building_b(s, gap, gap, 1.25, 2.75);
  const AssembleResult r = assemble(s);
  ASSERT_TRUE(r.valid()) << notes(r.report);
  EXPECT_EQ(r.report.buildings_out, 1u) << notes(r.report);
  EXPECT_EQ(r.report.gaps.vertices_moved, 4u);
  EXPECT_GT(narrowest_building_gap(r.validation.domain), 0.1);
  for (const auto& p : r.validation.domain.surface.points) {
    if (p.x < 1.15 || p.x > 2.85 || p.z < 1e-9) continue;
    for (double y : {1.25, 2.75})
      if (std::abs(p.y - y) < 0.1) {
        EXPECT_NEAR(p.y, y, 1e-12) << p.x << " " << p.z;
      }
  }
  const double slot = gap * 0.7 * 1.5;
  EXPECT_NEAR(r.report.volume_after, 48 - kA - volume_b(gap, gap, 1.25, 2.75) - slot, 1e-9);
}

// Touching buildings whose roofs differ by 2 cm: the taller one's roof
// corners lie within the tolerance of the lower one's roof edge, but no
// fluid lies between (the way runs down their shared wall): a step, left
// to snapping, not a gap.
TEST(AssembleGaps, RoofStepOfTouchingBuildingsIsNoGap) {
  TriangleSoup a, b;
  add_box(a, {0, 0, 0}, {1, 1, 1});
  add_box(b, {1, 0, 0}, {2, 1, 1.02});
  std::vector<detail::PatchedMesh> solids{{a.points, a.triangles, a.triangle_patch},
                                          {b.points, b.triangles, b.triangle_patch}};
  const auto before = solids;
  const detail::GapOutcome o = detail::close_gaps_between_solids(solids, 0.1, 1e-3);
  EXPECT_EQ(o.vertices_moved, 0u);
  EXPECT_EQ(o.vertices_in_contact, 2u);  // b's roof corners on the shared wall
  EXPECT_TRUE(o.changed.empty());
  EXPECT_EQ(solids[0].points, before[0].points);
  EXPECT_EQ(solids[1].points, before[1].points);
}

}  // namespace
}  // namespace urbanvoro
