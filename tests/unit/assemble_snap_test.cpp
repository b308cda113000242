// The geometric tolerance of assembly (snap_to_tolerance, core/assemble/
// snap.cpp): details below it are snapped away so that they no longer pin the
// refinement's first spheres (thesis §3.2.3 C1, C4), the result stays a valid
// domain and every face keeps its patch.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>

#include "core/assemble/assemble.h"
#include "core/util/errors.h"
#include "domain_shapes.h"

namespace urbanvoro {
namespace {

using test::add_box;

std::map<std::string, std::size_t> faces_per_patch(const TriangleSoup& s) {
  std::map<std::string, std::size_t> n;
  for (auto p : s.triangle_patch) ++n[s.patch_names[p]];
  return n;
}

double closest_vertices(const TriangleSoup& s) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < s.points.size(); ++i)
    for (std::size_t j = i + 1; j < s.points.size(); ++j)
      best = std::min(best, distance(s.points[i], s.points[j]));
  return best;
}

/// Two unit boxes 2 cm apart as one domain of two solids (normals out of the
/// fluid, i.e. out of the boxes), each its own patch.
TriangleSoup two_boxes(double gap) {
  TriangleSoup s;
  add_box(s, {0, 0, 0}, {1, 1, 1}, "Left");
  add_box(s, {1 + gap, 0, 0}, {2 + gap, 1, 1}, "Right");
  return s;
}

TEST(AssembleSnap, TwoBoxesTwoCentimetresApartBecomeOneSolid) {
  const ValidationResult in = validate(two_boxes(0.02));
  ASSERT_TRUE(in.valid());
  ASSERT_EQ(in.domain.shell_count, 2u);
  ASSERT_NEAR(in.domain.enclosed_volume, 2.0, 1e-12);
  TriangleSoup s = in.domain.surface;
  ValidationResult out;
  const SnapReport r = snap_to_tolerance(s, 0.05, 30.0, {0, 0}, {}, &out);
  ASSERT_TRUE(r.applied) << r.note;
  EXPECT_FALSE(r.reverted);
  ASSERT_TRUE(out.valid());
  // The facing walls coincide once their corners merged and are removed as
  // a pair: one solid, with the gap's volume added to it.
  EXPECT_EQ(out.domain.shell_count, 1u);
  EXPECT_NEAR(out.domain.enclosed_volume, 2.02, 1e-9);
  EXPECT_NEAR(r.volume_before, 2.0, 1e-12);
  EXPECT_NEAR(r.volume_after, 2.02, 1e-9);
  EXPECT_EQ(r.vertices_merged, 4u);  // the four corners of one facing wall
  EXPECT_LE(r.max_displacement, 0.05);
  EXPECT_NEAR(r.max_displacement, 0.02, 1e-12);
  // The facing walls (2 faces each) are gone; every other face keeps its patch.
  EXPECT_EQ(s.triangles.size(), 24u - 4u);
  const auto n = faces_per_patch(s);
  EXPECT_EQ(n.at("Left"), 10u);
  EXPECT_EQ(n.at("Right"), 10u);
  // What it returns validates again as it stands.
  EXPECT_TRUE(validate(s).valid());
}

TEST(AssembleSnap, GapWiderThanTheToleranceStays) {
  TriangleSoup s = validate(two_boxes(0.1)).domain.surface;
  const TriangleSoup before = s;
  const SnapReport r = snap_to_tolerance(s, 0.05, 30.0, {0, 0}, {});
  EXPECT_FALSE(r.applied);
  EXPECT_EQ(r.vertices_merged + r.vertices_onto_edges, 0u);
  EXPECT_EQ(s.points, before.points);
  EXPECT_EQ(s.triangles, before.triangles);
}

/// Touching buildings of roof heights 1 and 1.01 (City4CFD writes their
/// bottoms on the terrain cells beneath): their union has a wall strip 1 cm
/// high along the shared wall line, the Delft LoD1.2 case that pins the
/// refinement's spheres at 1 cm.
TriangleSoup wall_jog(double step) {
  TriangleSoup s = test::city_box(false);
  add_box(s, {1, 1, 0}, {2, 2, 1}, "Buildings");
  add_box(s, {2, 1, 0}, {3, 2, 1 + step}, "Buildings");
  return s;
}

TEST(AssembleSnap, OneCentimetreWallJogDisappears) {
  AssembleOptions off;
  off.snap_tolerance = 0;
  const AssembleResult exact = assemble(wall_jog(0.01), off);
  ASSERT_TRUE(exact.valid());
  EXPECT_FALSE(exact.report.snap.applied);
  // Without a tolerance the strip is there: two vertices 1 cm apart.
  EXPECT_LT(closest_vertices(exact.validation.domain.surface), 0.0101);

  AssembleOptions on;
  on.snap_tolerance = 0.05;
  const AssembleResult snapped = assemble(wall_jog(0.01), on);
  ASSERT_TRUE(snapped.valid());
  const SnapReport& r = snapped.report.snap;
  EXPECT_TRUE(r.applied) << r.note;
  EXPECT_GE(r.vertices_merged, 2u);  // both ends of the strip
  EXPECT_LE(r.max_displacement, 0.05);
  const TriangleSoup& s = snapped.validation.domain.surface;
  EXPECT_GE(closest_vertices(s), 0.05);
  // The strip's volume is the most that changes (1 cm × 1 m × 1 m wedge halves).
  EXPECT_NEAR(snapped.report.volume_after, exact.report.volume_after, 0.01);
  EXPECT_NEAR(r.volume_before, exact.report.volume_after, 1e-9);
  EXPECT_NEAR(r.volume_after, snapped.report.volume_after, 1e-9);
  // Patches as read, each still with faces.
  const auto n = faces_per_patch(s);
  for (const char* p : {"Terrain", "Top", "Sides", "Buildings"}) EXPECT_GT(n.count(p), 0u) << p;
  EXPECT_EQ(n.at("Top"), 32u);
  EXPECT_EQ(n.at("Sides"), 4u * 32u);
  EXPECT_TRUE(validate(s).valid());
  // The report says it.
  bool said = false;
  for (const auto& note : snapped.report.notes) said |= note.find("snapped to tolerance") == 0;
  EXPECT_TRUE(said);
}

TEST(AssembleSnap, ToleranceZeroChangesNothing) {
  TriangleSoup s = validate(two_boxes(0.02)).domain.surface;
  const TriangleSoup before = s;
  const SnapReport r = snap_to_tolerance(s, 0.0, 30.0, {0, 0}, {});
  EXPECT_FALSE(r.applied);
  EXPECT_EQ(r.rounds, 0u);
  EXPECT_EQ(s.points, before.points);
  EXPECT_EQ(s.triangles, before.triangles);
  EXPECT_EQ(s.triangle_patch, before.triangle_patch);

  AssembleOptions off;
  off.snap_tolerance = 0;
  const AssembleResult a = assemble(wall_jog(0.01), off);
  EXPECT_EQ(a.report.snap.vertices_merged, 0u);
  EXPECT_EQ(a.report.snap.tolerance, 0.0);
}

TEST(AssembleSnap, AbsurdToleranceIsAClearError) {
  for (double bad : {-0.01, std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::infinity(), 10.0, 0.75}) {
    AssembleOptions o;
    o.snap_tolerance = bad;
    try {
      assemble(wall_jog(0.01), o);
      ADD_FAILURE() << "accepted snap_tolerance " << bad;
    } catch (const CaseError& e) {
      EXPECT_EQ(e.json_path(), "/assembly/snap_tolerance") << e.what();
      EXPECT_NE(std::string(e.what()).find("snap_tolerance"), std::string::npos) << e.what();
    }
  }
  // Below a quarter of the smallest side (3 m here) is accepted.
  AssembleOptions ok;
  ok.snap_tolerance = 0.5;
  EXPECT_NO_THROW(assemble(wall_jog(0.01), ok));
}

}  // namespace
}  // namespace urbanvoro
