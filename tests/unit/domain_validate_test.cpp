// One test per row of issue 2's validation table, on small surfaces built in
// code (tests/unit/domain_shapes.h).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>

#include "core/domain/domain.h"
#include "tests/unit/domain_shapes.h"

namespace urbanvoro {
namespace {

using test::add_box;
using test::add_point;
using test::add_triangle;
using test::unit_cube;

const Diagnostic* find(const ValidationResult& r, const std::string& kind) {
  return r.diagnostics.find(kind);
}

std::string dump(const ValidationResult& r) {
  std::string s;
  for (const auto& d : r.diagnostics.items)
    s += std::string(to_string(d.severity)) + " " + d.kind + " (" + std::to_string(d.count) +
         "): " + d.message + "\n";
  return s;
}

/// Every edge of a closed, consistently oriented surface is run once in each direction.
bool consistently_oriented(const TriangleSoup& s) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const auto& t : s.triangles)
    for (int k = 0; k < 3; ++k) ++directed[{t[k], t[(k + 1) % 3]}];
  for (const auto& [e, count] : directed) {
    if (count != 1) return false;
    auto it = directed.find({e.second, e.first});
    if (it == directed.end() || it->second != 1) return false;
  }
  return true;
}

double signed_volume(const TriangleSoup& s) {
  double v = 0;
  for (const auto& t : s.triangles)
    v += dot(s.points[t[0]], cross(s.points[t[1]], s.points[t[2]])) / 6.0;
  return v;
}

TEST(DomainValidate, UnitCubeIsValidWithVolumeOneAndNoDiagnostics) {
  const ValidationResult r = validate(unit_cube("Walls"));
  ASSERT_TRUE(r.valid()) << dump(r);
  EXPECT_TRUE(r.diagnostics.items.empty()) << dump(r);
  EXPECT_NEAR(r.domain.enclosed_volume, 1.0, 1e-12);
  EXPECT_NEAR(r.domain.area, 6.0, 1e-12);
  EXPECT_EQ(r.domain.shell_count, 1u);
  EXPECT_EQ(r.domain.surface.triangles.size(), 12u);
  EXPECT_EQ(r.domain.surface.points.size(), 8u);
  ASSERT_EQ(r.domain.patches.size(), 1u);
  EXPECT_EQ(r.domain.patches[0].name, "Walls");
  EXPECT_EQ(r.domain.patches[0].faces, 12u);
  EXPECT_NEAR(r.domain.patches[0].area, 6.0, 1e-12);
  EXPECT_EQ(r.domain.bbox.min, Vec3(0, 0, 0));
  EXPECT_EQ(r.domain.bbox.max, Vec3(1, 1, 1));
  EXPECT_TRUE(consistently_oriented(r.domain.surface));
}

TEST(DomainValidate, LocationsAreInUserCoordinates) {
  TriangleSoup s = unit_cube();
  s.origin = {85000, 446000, 0};
  s.triangles.pop_back();  // open it so there is a location to look at
  s.triangle_patch.pop_back();
  s.triangle_source.pop_back();
  const ValidationResult r = validate(s);
  const Diagnostic* d = find(r, "open_boundary");
  ASSERT_NE(d, nullptr) << dump(r);
  ASSERT_FALSE(d->where.empty());
  EXPECT_TRUE(d->where[0].has_point);
  EXPECT_GT(d->where[0].point.x, 84999.0);
  EXPECT_LT(d->where[0].point.x, 85001.0);
  EXPECT_GT(d->where[0].point.y, 445999.0);
}

TEST(DomainValidate, EmptySurfaceIsAnError) {
  const ValidationResult r = validate(TriangleSoup{});
  EXPECT_FALSE(r.valid());
  EXPECT_NE(find(r, "empty_surface"), nullptr);
}

TEST(DomainValidate, NonFiniteCoordinateIsAnErrorNamingTheFaceLine) {
  TriangleSoup s = unit_cube();
  s.points[s.triangles[4][1]].z = std::numeric_limits<double>::quiet_NaN();
  const ValidationResult r = validate(s);
  EXPECT_FALSE(r.valid());
  const Diagnostic* d = find(r, "non_finite_coordinate");
  ASSERT_NE(d, nullptr) << dump(r);
  ASSERT_FALSE(d->where.empty());
  // add_triangle records line = position + 100 (1-based position).
  bool names_line = false;
  for (const auto& l : d->where) names_line |= l.source == "test.obj:105" && l.face == 4;
  EXPECT_TRUE(names_line) << d->where[0].source;
  // Infinity as well.
  s = unit_cube();
  s.points[0].x = std::numeric_limits<double>::infinity();
  EXPECT_NE(find(validate(s), "non_finite_coordinate"), nullptr);
}

TEST(DomainValidate, UnusedNonFiniteVertexIsHarmless) {
  TriangleSoup s = unit_cube();
  for (int i = 0; i < 50; ++i)
    add_point(s, {std::numeric_limits<double>::quiet_NaN(), double(i), 0});
  const ValidationResult r = validate(s);
  EXPECT_TRUE(r.valid()) << dump(r);
  EXPECT_EQ(r.domain.surface.points.size(), 8u);
  EXPECT_NEAR(r.domain.enclosed_volume, 1.0, 1e-12);
}

TEST(DomainValidate, IndexOutOfRangeIsAnError) {
  TriangleSoup s = unit_cube();
  s.triangles[7][2] = 99;
  const ValidationResult r = validate(s);
  EXPECT_FALSE(r.valid());
  const Diagnostic* d = find(r, "index_out_of_range");
  ASSERT_NE(d, nullptr) << dump(r);
  EXPECT_EQ(d->count, 1u);
  ASSERT_EQ(d->where.size(), 1u);
  EXPECT_EQ(d->where[0].face, 7);
  EXPECT_EQ(d->where[0].source, "test.obj:108");
}

TEST(DomainValidate, CoincidentPointsAreMergedSoTopologyFollowsGeometry) {
  // Two boxes written separately (as City4CFD's output_separately does) that
  // share a corner's coordinates: here, one cube whose top face uses its own
  // copies of the four top vertices.
  TriangleSoup s = unit_cube();
  std::map<std::uint32_t, std::uint32_t> copy;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    bool top = true;
    for (auto v : s.triangles[t]) top &= s.points[v].z == 1.0;
    if (!top) continue;
    for (auto& v : s.triangles[t]) {
      if (!copy.count(v)) copy[v] = add_point(s, s.points[v]);
      v = copy[v];
    }
  }
  ASSERT_EQ(copy.size(), 4u);
  const ValidationResult r = validate(s);
  ASSERT_TRUE(r.valid()) << dump(r);
  const Diagnostic* d = find(r, "merged_points");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->severity, Severity::info);
  EXPECT_EQ(d->count, 4u);
  EXPECT_EQ(r.domain.surface.points.size(), 8u);
  EXPECT_NEAR(r.domain.enclosed_volume, 1.0, 1e-12);
}

/// Unit cube whose top square is triangulated with a needle: its diagonal
/// p0–p2 has a vertex m in the middle on one side only, and the zero-area
/// triangle (p0, m, p2) fills the gap.
TriangleSoup cube_with_needle() {
  TriangleSoup s;
  add_box(s, {0, 0, 0}, {1, 1, 1});
  // Remove the two top triangles (z = 1) and rebuild the top.
  std::vector<std::uint32_t> top;
  TriangleSoup r;
  r.points = s.points;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    bool is_top = true;
    for (auto v : s.triangles[t]) is_top &= s.points[v].z == 1.0;
    if (!is_top) add_triangle(r, s.triangles[t][0], s.triangles[t][1], s.triangles[t][2]);
  }
  auto find_point = [&](Vec3 p) {
    for (std::uint32_t i = 0; i < r.points.size(); ++i)
      if (r.points[i] == p) return i;
    return UINT32_MAX;
  };
  const std::uint32_t p0 = find_point({0, 0, 1}), p1 = find_point({1, 0, 1}),
                      p2 = find_point({1, 1, 1}), p3 = find_point({0, 1, 1});
  const std::uint32_t m = add_point(r, {0.5, 0.5, 1});
  add_triangle(r, p0, p1, m, "default");
  add_triangle(r, m, p1, p2, "default");
  add_triangle(r, p0, m, p2, "default");  // the needle: zero area
  add_triangle(r, p0, p2, p3, "default");
  return r;
}

TEST(DomainValidate, NeedleOnAnEdgeIsRepairedBySplittingTheNeighbour) {
  const TriangleSoup s = cube_with_needle();
  const std::size_t needle = s.triangles.size() - 2;
  const ValidationResult r = validate(s);
  ASSERT_TRUE(r.valid()) << dump(r);
  const Diagnostic* d = find(r, "degenerate_triangle");
  ASSERT_NE(d, nullptr) << dump(r);
  EXPECT_EQ(d->severity, Severity::warning);
  EXPECT_EQ(d->count, 1u);
  ASSERT_EQ(d->where.size(), 1u);
  EXPECT_EQ(d->where[0].face, static_cast<std::int64_t>(needle));
  EXPECT_EQ(d->where[0].source, s.describe_source(needle));
  // The needle is gone, its neighbour is split in two: one face more, same
  // shape, still closed and consistently oriented.
  EXPECT_EQ(r.domain.surface.triangles.size(), s.triangles.size());
  EXPECT_NEAR(r.domain.enclosed_volume, 1.0, 1e-12);
  EXPECT_NEAR(r.domain.area, 6.0, 1e-12);
  EXPECT_TRUE(consistently_oriented(r.domain.surface));
}

TEST(DomainValidate, NeedleIsAnErrorWhenRepairIsOff) {
  ValidationOptions o;
  o.repair_degenerate = false;
  const ValidationResult r = validate(cube_with_needle(), o);
  EXPECT_FALSE(r.valid());
  const Diagnostic* d = r.diagnostics.find("degenerate_triangle", Severity::error);
  ASSERT_NE(d, nullptr) << dump(r);
  EXPECT_EQ(d->count, 1u);
}

TEST(DomainValidate, ZeroLengthEdgeTriangleIsCollapsed) {
  TriangleSoup s = unit_cube();
  const Triangle t0 = s.triangles[0];
  add_triangle(s, t0[0], t0[0], t0[1]);  // two corners at one vertex
  const ValidationResult r = validate(s);
  ASSERT_TRUE(r.valid()) << dump(r);
  const Diagnostic* d = find(r, "degenerate_triangle");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->severity, Severity::warning);
  EXPECT_EQ(d->count, 1u);
  EXPECT_EQ(d->where[0].face, 12);
  EXPECT_EQ(r.domain.surface.triangles.size(), 12u);
}

TEST(DomainValidate, ZeroLengthEdgeIsAnErrorWhenRepairIsOff) {
  TriangleSoup s = unit_cube();
  const Triangle t0 = s.triangles[0];
  add_triangle(s, t0[0], t0[0], t0[1]);
  ValidationOptions o;
  o.repair_degenerate = false;
  const ValidationResult r = validate(s, o);
  EXPECT_FALSE(r.valid());
  const Diagnostic* d = r.diagnostics.find("degenerate_triangle", Severity::error);
  ASSERT_NE(d, nullptr) << dump(r);
  EXPECT_EQ(d->count, 1u);
  EXPECT_EQ(d->where[0].face, 12);
  EXPECT_EQ(r.diagnostics.find("degenerate_triangle", Severity::warning), nullptr);
  // Nothing else is reported: the cube itself is fine.
  EXPECT_EQ(r.diagnostics.items.size(), 1u) << dump(r);
}

TEST(DomainValidate, DuplicateFaceInOnePatchIsRemovedWithAWarning) {
  TriangleSoup s = unit_cube();
  const Triangle t = s.triangles[5];
  add_triangle(s, t[1], t[2], t[0]);  // same face, same orientation, rotated
  const ValidationResult r = validate(s);
  ASSERT_TRUE(r.valid()) << dump(r);
  const Diagnostic* d = find(r, "duplicate_face");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->severity, Severity::warning);
  EXPECT_EQ(d->count, 1u);
  EXPECT_EQ(d->where[0].face, 12);
  EXPECT_EQ(d->where[0].other_face, 5);
  EXPECT_EQ(r.domain.surface.triangles.size(), 12u);
  EXPECT_NEAR(r.domain.enclosed_volume, 1.0, 1e-12);
}

TEST(DomainValidate, CoincidentFacesOfTwoShellsAreAnErrorNotADuplicate) {
  // Two unit cubes side by side, each closed: their common square appears
  // twice, with opposite orientations and different patches, like a building
  // bottom duplicating the terrain triangle under it.
  TriangleSoup s;
  add_box(s, {0, 0, 0}, {1, 1, 1}, "Terrain");
  add_box(s, {1, 0, 0}, {2, 1, 1}, "Buildings");
  const ValidationResult r = validate(s);
  EXPECT_FALSE(r.valid());
  const Diagnostic* d = find(r, "coincident_faces");
  ASSERT_NE(d, nullptr) << dump(r);
  EXPECT_EQ(d->severity, Severity::error);
  EXPECT_EQ(d->count, 2u);
  EXPECT_NE(d->message.find("urbanvoro assemble"), std::string::npos);
  EXPECT_EQ(find(r, "duplicate_face"), nullptr);
  // Both copies stay, so the shared square's edges are non-manifold.
  EXPECT_NE(find(r, "non_manifold_edge"), nullptr);
}

TEST(DomainValidate, FlippedFaceIsReorientedWithAWarning) {
  TriangleSoup s = unit_cube();
  std::swap(s.triangles[3][0], s.triangles[3][1]);
  const ValidationResult r = validate(s);
  ASSERT_TRUE(r.valid()) << dump(r);
  const Diagnostic* d = find(r, "inconsistent_orientation");
  ASSERT_NE(d, nullptr) << dump(r);
  EXPECT_EQ(d->severity, Severity::warning);
  EXPECT_EQ(d->count, 1u);
  ASSERT_EQ(d->where.size(), 1u);
  EXPECT_EQ(d->where[0].face, 3);
  EXPECT_TRUE(consistently_oriented(r.domain.surface));
  EXPECT_NEAR(signed_volume(r.domain.surface), 1.0, 1e-12);
}

// A flat tetrahedron (apex 0.01 above its base, over (0.2, 0.3)): a valid
// domain, but its three base edges fold at 1.6-2.9 degrees, where refinement
// cannot converge; `check` says so, sharpest first, with the edge's
// midpoint. A box has no such edge.
TEST(DomainValidate, SharpFoldIsAWarningNamingTheEdge) {
  TriangleSoup s;
  const auto a = add_point(s, {0, 0, 0}), b = add_point(s, {1, 0, 0}), c = add_point(s, {0, 1, 0}),
             d = add_point(s, {0.2, 0.3, 0.01});
  add_triangle(s, a, c, b, "Blade");
  add_triangle(s, a, b, d, "Blade");
  add_triangle(s, b, c, d, "Blade");
  add_triangle(s, c, a, d, "Blade");
  const ValidationResult r = validate(s);
  ASSERT_TRUE(r.valid()) << dump(r);
  const Diagnostic* f = find(r, "sharp_fold");
  ASSERT_NE(f, nullptr) << dump(r);
  EXPECT_EQ(f->severity, Severity::warning);
  EXPECT_EQ(f->count, 3u);
  ASSERT_EQ(f->where.size(), 3u);
  // Sharpest: base edge b-c, farthest from the apex (atan(0.01 / 0.354) =
  // 1.6 degrees; a-b 1.9, a-c 2.9).
  EXPECT_NEAR(f->where[0].point.x, 0.5, 1e-12);
  EXPECT_NEAR(f->where[0].point.y, 0.5, 1e-12);
  EXPECT_NE(f->where[0].detail.find("fold of 1.6 degrees between Blade and Blade"),
            std::string::npos)
      << f->where[0].detail;
  EXPECT_EQ(find(validate(unit_cube()), "sharp_fold"), nullptr);
}

TEST(DomainValidate, InwardShellIsFlippedSoNormalsPointOutOfTheFluid) {
  TriangleSoup s;
  add_box(s, {0, 0, 0}, {2, 1, 1}, "default", /*inward=*/true);
  const ValidationResult r = validate(s);
  ASSERT_TRUE(r.valid()) << dump(r);
  const Diagnostic* d = find(r, "inward_orientation");
  ASSERT_NE(d, nullptr) << dump(r);
  EXPECT_EQ(d->count, 1u);
  EXPECT_EQ(find(r, "inconsistent_orientation"), nullptr);
  EXPECT_NEAR(r.domain.enclosed_volume, 2.0, 1e-12);
  EXPECT_NEAR(signed_volume(r.domain.surface), 2.0, 1e-12);
}

TEST(DomainValidate, MissingTriangleIsAnOpenBoundaryWithOneHoleOfThreeEdges) {
  TriangleSoup s = unit_cube("Top");
  s.triangles.erase(s.triangles.begin() + 2);
  s.triangle_patch.pop_back();
  s.triangle_source.erase(s.triangle_source.begin() + 2);
  const ValidationResult r = validate(s);
  EXPECT_FALSE(r.valid());
  const Diagnostic* d = find(r, "open_boundary");
  ASSERT_NE(d, nullptr) << dump(r);
  EXPECT_EQ(d->count, 1u);
  ASSERT_EQ(d->where.size(), 1u);
  EXPECT_NE(d->where[0].detail.find("3 edges"), std::string::npos) << d->where[0].detail;
  EXPECT_NE(d->where[0].detail.find("Top"), std::string::npos);
  EXPECT_FALSE(d->where[0].source.empty());
}

TEST(DomainValidate, TwoMissingSquaresAreTwoHoles) {
  TriangleSoup s;
  add_box(s, {0, 0, 0}, {1, 1, 1}, "default", false, 4);
  // Remove two squares (4 triangles) far apart: triangles 0,1 and the last two.
  const std::size_t n = s.triangles.size();
  TriangleSoup r;
  r.points = s.points;
  for (std::size_t t = 2; t + 2 < n; ++t)
    add_triangle(r, s.triangles[t][0], s.triangles[t][1], s.triangles[t][2]);
  const ValidationResult v = validate(r);
  const Diagnostic* d = find(v, "open_boundary");
  ASSERT_NE(d, nullptr) << dump(v);
  EXPECT_EQ(d->count, 2u);
  EXPECT_NE(d->where[0].detail.find("4 edges"), std::string::npos) << d->where[0].detail;
}

TEST(DomainValidate, MoebiusStripIsNonOrientable) {
  // A band around the z axis with half a twist: it cannot be oriented, and
  // its single boundary curve is one hole.
  TriangleSoup s;
  const int n = 24;
  std::vector<std::uint32_t> top, bottom;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n, twist = a / 2;
    const Vec3 centre{3 * std::cos(a), 3 * std::sin(a), 0};
    const Vec3 radial{std::cos(a), std::sin(a), 0};
    const Vec3 w = radial * std::cos(twist) + Vec3{0, 0, 1} * std::sin(twist);
    top.push_back(add_point(s, centre + w * 0.5));
    bottom.push_back(add_point(s, centre - w * 0.5));
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    // Across the seam the band comes back upside down.
    const std::uint32_t tj = j == 0 ? bottom[0] : top[j], bj = j == 0 ? top[0] : bottom[j];
    add_triangle(s, top[i], bottom[i], tj);
    add_triangle(s, bottom[i], bj, tj);
  }
  const ValidationResult r = validate(s);
  EXPECT_FALSE(r.valid());
  const Diagnostic* d = find(r, "non_orientable");
  ASSERT_NE(d, nullptr) << dump(r);
  EXPECT_GE(d->count, 1u);
  const Diagnostic* hole = find(r, "open_boundary");
  ASSERT_NE(hole, nullptr);
  EXPECT_EQ(hole->count, 1u);
  EXPECT_EQ(find(r, "self_intersection"), nullptr) << dump(r);
}

TEST(DomainValidate, TwoCubesSharingAnEdgeHaveANonManifoldEdge) {
  TriangleSoup s;
  add_box(s, {0, 0, 0}, {1, 1, 1});
  add_box(s, {1, 1, 0}, {2, 2, 1});
  const ValidationResult r = validate(s);
  EXPECT_FALSE(r.valid());
  const Diagnostic* d = find(r, "non_manifold_edge");
  ASSERT_NE(d, nullptr) << dump(r);
  EXPECT_EQ(d->count, 1u);
  ASSERT_EQ(d->where.size(), 1u);
  EXPECT_NEAR(d->where[0].point.x, 1.0, 1e-12);
  EXPECT_NEAR(d->where[0].point.y, 1.0, 1e-12);
  EXPECT_NEAR(d->where[0].point.z, 0.5, 1e-12);
  EXPECT_NE(d->where[0].detail.find("4 faces"), std::string::npos);
  EXPECT_EQ(find(r, "self_intersection"), nullptr) << dump(r);
}

TEST(DomainValidate, TwoCubesSharingAVertexHaveANonManifoldVertex) {
  TriangleSoup s;
  add_box(s, {0, 0, 0}, {1, 1, 1});
  add_box(s, {1, 1, 1}, {2, 2, 2});
  const ValidationResult r = validate(s);
  EXPECT_FALSE(r.valid());
  const Diagnostic* d = find(r, "non_manifold_vertex");
  ASSERT_NE(d, nullptr) << dump(r);
  EXPECT_EQ(d->count, 1u);
  EXPECT_EQ(d->where[0].point, Vec3(1, 1, 1));
  EXPECT_EQ(find(r, "non_manifold_edge"), nullptr);
  EXPECT_EQ(find(r, "self_intersection"), nullptr) << dump(r);
}

TEST(DomainValidate, IntersectingShellsAreListedAsFacePairs) {
  TriangleSoup s;
  add_box(s, {0, 0, 0}, {1, 1, 1}, "A");
  add_box(s, {0.5, 0.25, 0.25}, {1.5, 0.75, 0.75}, "B");
  const ValidationResult r = validate(s);
  EXPECT_FALSE(r.valid());
  const Diagnostic* d = find(r, "self_intersection");
  ASSERT_NE(d, nullptr) << dump(r);
  EXPECT_GT(d->count, 0u);
  EXPECT_NE(d->message.find(std::to_string(d->count) + " between different shells"),
            std::string::npos)
      << d->message;
  for (const auto& l : d->where) {
    EXPECT_GE(l.face, 0);
    EXPECT_GE(l.other_face, 12);  // one face of each box
    EXPECT_LT(l.face, 12);
  }
}

TEST(DomainValidate, OverlappingCoplanarFacesAreSelfIntersections) {
  // Two boxes whose walls lie in the same plane x = 1 but do not match face
  // for face (like City4CFD's partition walls between adjacent buildings).
  TriangleSoup s;
  add_box(s, {0, 0, 0}, {1, 1, 1}, "Buildings");
  add_box(s, {1, 0.5, 0}, {2, 1.5, 1}, "Buildings");
  const ValidationResult r = validate(s);
  EXPECT_FALSE(r.valid());
  const Diagnostic* d = find(r, "self_intersection");
  ASSERT_NE(d, nullptr) << dump(r);
  EXPECT_GT(d->count, 0u);
  EXPECT_EQ(d->message.find("(0 overlapping"), std::string::npos) << d->message;
}

TEST(DomainValidate, NestedBoxesAreValidWithTheBuildingOrientedIntoItself) {
  TriangleSoup s;
  add_box(s, {0, 0, 0}, {10, 10, 10}, "Box");
  add_box(s, {4, 4, 0.5}, {6, 6, 2.5}, "Building");  // floating, normals out of it
  const ValidationResult r = validate(s);
  ASSERT_TRUE(r.valid()) << dump(r);
  EXPECT_NEAR(r.domain.enclosed_volume, 1000.0 - 8.0, 1e-9);
  EXPECT_NEAR(signed_volume(r.domain.surface), 992.0, 1e-9);
  EXPECT_EQ(r.domain.shell_count, 2u);
  const Diagnostic* d = find(r, "shells");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->severity, Severity::info);
  EXPECT_EQ(d->count, 2u);
  // The building's normals pointed into the fluid: flipped, with a warning.
  ASSERT_NE(find(r, "inward_orientation"), nullptr);
  ASSERT_EQ(r.domain.shells.size(), 2u);
  int depth_one = 0;
  for (const auto& sh : r.domain.shells) {
    if (sh.nesting_depth == 1) {
      ++depth_one;
      EXPECT_NEAR(sh.volume, -8.0, 1e-9);
    } else {
      EXPECT_NEAR(sh.volume, 1000.0, 1e-9);
    }
  }
  EXPECT_EQ(depth_one, 1);
}

TEST(DomainValidate, SeparateBoxesAreTwoFluidRegions) {
  TriangleSoup s;
  add_box(s, {0, 0, 0}, {1, 1, 1});
  add_box(s, {3, 0, 0}, {4, 2, 1}, "default", /*inward=*/true);
  const ValidationResult r = validate(s);
  ASSERT_TRUE(r.valid()) << dump(r);
  EXPECT_NEAR(r.domain.enclosed_volume, 3.0, 1e-12);
  EXPECT_EQ(r.domain.shell_count, 2u);
}

TEST(DomainValidate, OriginalTriangleMapPointsBackAtTheSoup) {
  TriangleSoup s = cube_with_needle();
  const Triangle dup = s.triangles[3];
  add_triangle(s, dup[0], dup[1], dup[2]);
  const ValidationResult r = validate(s);
  ASSERT_TRUE(r.valid()) << dump(r);
  ASSERT_EQ(r.domain.original_triangle.size(), r.domain.surface.triangles.size());
  ASSERT_EQ(r.domain.surface.triangle_source.size(), r.domain.surface.triangles.size());
  for (std::size_t t = 0; t < r.domain.surface.triangles.size(); ++t) {
    const std::uint32_t o = r.domain.original_triangle[t];
    ASSERT_LT(o, s.triangles.size());
    EXPECT_EQ(r.domain.surface.describe_source(t), s.describe_source(o));
  }
}

TEST(DomainValidate, SubdividedBoxWithPatchesReportsAreasPerPatch) {
  TriangleSoup s;
  add_box(s, {0, 0, 0}, {3, 2, 1}, "Walls", false, 3);
  // Re-label the bottom (z = 0) as Terrain.
  const std::uint32_t terrain = s.patch_index("Terrain");
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    bool bottom = true;
    for (auto v : s.triangles[t]) bottom &= s.points[v].z == 0.0;
    if (bottom) s.triangle_patch[t] = terrain;
  }
  const ValidationResult r = validate(s);
  ASSERT_TRUE(r.valid()) << dump(r);
  ASSERT_EQ(r.domain.patches.size(), 2u);
  EXPECT_EQ(r.domain.patches[1].name, "Terrain");
  EXPECT_EQ(r.domain.patches[1].faces, 18u);
  EXPECT_NEAR(r.domain.patches[1].area, 6.0, 1e-12);
  EXPECT_NEAR(r.domain.patches[0].area, 2 * (6 + 3 + 2) - 6.0, 1e-12);
  EXPECT_NEAR(r.domain.enclosed_volume, 6.0, 1e-12);
}

}  // namespace
}  // namespace urbanvoro
