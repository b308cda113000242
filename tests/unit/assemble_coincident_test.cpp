// Assembly of small domains built in code (issue 5): a building whose bottom
// duplicates the terrain, touching buildings with a shared partition wall,
// and buildings that cannot be joined by exact coincidences alone.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/assemble/assemble.h"
#include "core/io/read.h"
#include "domain_shapes.h"

namespace urbanvoro {
namespace {

using test::add_box;

/// A building box: City4CFD writes its bottom too (duplicating the terrain).
void add_building(TriangleSoup& s, Vec3 lo, Vec3 hi, int n = 1) {
  add_box(s, lo, hi, "Buildings", false, n);
}

std::size_t faces_of(const Domain& d, const std::string& patch) {
  for (const auto& p : d.patches)
    if (p.name == patch) return p.faces;
  return 0;
}

TEST(AssembleCoincident, BuildingBottomOnTerrainJoinsTheTerrain) {
  TriangleSoup s = test::city_box();
  add_building(s, {1, 1, 0}, {2, 2, 1});
  // As read, validation rejects the duplicated bottom.
  const auto before = validate(s);
  ASSERT_FALSE(before.valid());
  ASSERT_NE(before.diagnostics.find("coincident_faces"), nullptr);

  const AssembleResult r = assemble(s);
  ASSERT_TRUE(r.valid()) << (r.validation.diagnostics.items.empty()
                                 ? ""
                                 : r.validation.diagnostics.items[0].message);
  const AssembleReport& rep = r.report;
  EXPECT_EQ(rep.coincident_pairs_removed, 2u);  // two bottom triangles on two terrain triangles
  EXPECT_EQ(rep.coincident_building_terrain, 2u);
  EXPECT_EQ(rep.coincident_building_building, 0u);
  EXPECT_EQ(rep.buildings_in, 1u);
  EXPECT_EQ(rep.buildings_out, 1u);
  EXPECT_EQ(rep.triangles_in, 192u + 12u);
  EXPECT_EQ(rep.triangles_out, 192u + 12u - 4u);
  EXPECT_FALSE(rep.volume_before_defined);
  EXPECT_NEAR(rep.volume_after, 4 * 4 * 3 - 1, 1e-12);
  const Domain& d = r.validation.domain;
  EXPECT_EQ(d.shell_count, 1u);  // the building is part of the terrain's shell now
  EXPECT_EQ(faces_of(d, "Terrain"), 32u - 2u);
  EXPECT_EQ(faces_of(d, "Buildings"), 10u);
  for (const char* p : {"Top", "Side_1", "Side_2", "Front", "Back"})
    EXPECT_EQ(faces_of(d, p), 32u) << p;
}

TEST(AssembleCoincident, TouchingBuildingsBecomeOneSolid) {
  TriangleSoup s = test::city_box();
  add_building(s, {1, 1, 0}, {2, 2, 1});
  add_building(s, {2, 1, 0}, {3, 2, 2});  // taller: the shared wall is only part of its side
  // The taller building's side x = 2 is one quad from z 0 to 2, the lower
  // building's wall one quad from 0 to 1: they overlap without matching
  // face for face, which exact coincidence alone cannot resolve ...
  AssembleOptions exact_only;
  exact_only.resolve_intersections = false;
  const AssembleResult r0 = assemble(s, exact_only);
  EXPECT_FALSE(r0.valid());
  ASSERT_EQ(r0.report.problems.size(), 2u);
  EXPECT_GT(r0.report.problems[0].coplanar_overlaps, 0u);
  EXPECT_EQ(r0.report.problems[0].partners, std::vector<std::string>{"building 1"});
  // ... but the Boolean union of the two solids, subtracted from the domain, does.
  const AssembleResult r1 = assemble(s);
  ASSERT_TRUE(r1.valid());
  EXPECT_TRUE(r1.report.intersections_resolved);
  EXPECT_EQ(r1.report.solids_united, 2u);
  EXPECT_EQ(r1.report.buildings_out, 1u);
  EXPECT_NEAR(r1.report.volume_after, 48 - 1 - 2, 1e-9);
  EXPECT_GT(faces_of(r1.validation.domain, "Buildings"), 0u);
  EXPECT_GT(faces_of(r1.validation.domain, "Terrain"), 0u);
  EXPECT_EQ(faces_of(r1.validation.domain, "Top"), 32u);

  TriangleSoup t = test::city_box();
  add_building(t, {1, 1, 0}, {2, 2, 1});
  add_building(t, {2, 1, 0}, {3, 2, 1});
  const AssembleResult r = assemble(t);
  ASSERT_TRUE(r.valid());
  EXPECT_EQ(r.report.buildings_in, 2u);
  EXPECT_EQ(r.report.buildings_out, 1u);
  EXPECT_EQ(r.report.coincident_building_building, 2u);
  EXPECT_EQ(r.report.coincident_building_terrain, 4u);
  EXPECT_NEAR(r.report.volume_after, 48 - 2, 1e-12);
  EXPECT_EQ(faces_of(r.validation.domain, "Buildings"), 2u * 12u - 4u - 4u);
}

TEST(AssembleCoincident, OrientationPointsOutOfTheFluid) {
  TriangleSoup s = test::city_box();
  add_building(s, {1, 1, 0}, {2, 2, 1});
  const AssembleResult r = assemble(s);
  ASSERT_TRUE(r.valid());
  const TriangleSoup& out = r.validation.domain.surface;
  // Every Top face's normal points up (out of the fluid), every roof face of
  // the building points down (out of the fluid, into the building).
  for (std::size_t t = 0; t < out.triangles.size(); ++t) {
    const auto& tr = out.triangles[t];
    const Vec3 n =
        cross(out.points[tr[1]] - out.points[tr[0]], out.points[tr[2]] - out.points[tr[0]]);
    const Vec3 c = (out.points[tr[0]] + out.points[tr[1]] + out.points[tr[2]]) / 3.0;
    const std::string& patch = out.patch_names[out.triangle_patch[t]];
    if (patch == "Top") {
      EXPECT_GT(n.z, 0);
    } else if (patch == "Terrain") {
      EXPECT_LT(n.z, 0);
    } else if (patch == "Buildings" && c.z == 1) {
      EXPECT_LT(n.z, 0);
    }
  }
}

TEST(AssembleCoincident, BuildingBelowTerrainIsCutByTheBoolean) {
  TriangleSoup s = test::city_box();
  add_building(s, {1, 1, 0}, {2, 2, 1});             // joins
  add_building(s, {2.5, 2.5, -0.5}, {3.5, 3.5, 1});  // reaches below the terrain: crosses it
  // Exact coincidences alone: the crossing building is reported by name.
  AssembleOptions exact_only;
  exact_only.resolve_intersections = false;
  const AssembleResult r = assemble(s, exact_only);
  ASSERT_FALSE(r.valid());
  ASSERT_EQ(r.report.problems.size(), 1u);
  const BuildingProblem& p = r.report.problems[0];
  EXPECT_EQ(p.building, 1u);
  EXPECT_NEAR(p.location.x, 3.0, 1e-12);
  EXPECT_NEAR(p.location.y, 3.0, 1e-12);
  EXPECT_GT(p.intersecting_pairs, 0u);
  EXPECT_EQ(p.partners, std::vector<std::string>{"Terrain"});
  EXPECT_NE(p.what.find("intersect"), std::string::npos);
  EXPECT_FALSE(p.skipped);

  // --skip-bad-buildings leaves it out, named.
  exact_only.skip_bad_buildings = true;
  const AssembleResult k = assemble(s, exact_only);
  ASSERT_TRUE(k.valid());
  EXPECT_EQ(k.report.buildings_skipped, 1u);
  ASSERT_EQ(k.report.problems.size(), 1u);
  EXPECT_TRUE(k.report.problems[0].skipped);
  EXPECT_NEAR(k.report.volume_after, 48 - 1, 1e-12);
  bool named = false;
  for (const auto& n : k.report.notes)
    named |= n.find("left out building 1 at (3.0, 3.0") != std::string::npos;
  EXPECT_TRUE(named);

  // The Boolean step cuts the part below the terrain away: only the metre
  // above the terrain displaces fluid.
  const AssembleResult b = assemble(s);
  ASSERT_TRUE(b.valid());
  EXPECT_TRUE(b.report.intersections_resolved);
  EXPECT_EQ(b.report.buildings_skipped, 0u);
  EXPECT_NEAR(b.report.volume_after, 48 - 1 - 1, 1e-9);
  EXPECT_EQ(b.report.buildings_out, 2u);
}

TEST(AssembleCoincident, OpenBuildingIsReported) {
  TriangleSoup s = test::city_box();
  add_building(s, {1, 1, 0}, {2, 2, 1});
  // Drop one roof triangle: the building is not a closed solid.
  for (std::size_t t = s.triangles.size() - 12; t < s.triangles.size(); ++t) {
    bool roof = true;
    for (auto v : s.triangles[t]) roof &= s.points[v].z == 1;
    if (roof) {
      s.triangles.erase(s.triangles.begin() + t);
      s.triangle_patch.erase(s.triangle_patch.begin() + t);
      s.triangle_source.erase(s.triangle_source.begin() + t);
      break;
    }
  }
  AssembleOptions no_closing;
  no_closing.close_holes_max_edges = 0;
  const AssembleResult r = assemble(s, no_closing);
  ASSERT_FALSE(r.valid());
  ASSERT_EQ(r.report.problems.size(), 1u);
  EXPECT_EQ(r.report.problems[0].open_edges, 3u);
  EXPECT_EQ(r.report.problems[0].border_edges, 3u);
  // The Boolean step needs closed solids: the report says this one is not.
  EXPECT_NE(r.report.problems[0].what.find("not a valid closed solid by itself (open_boundary"),
            std::string::npos)
      << r.report.problems[0].what;
  AssembleOptions skip = no_closing;
  skip.skip_bad_buildings = true;
  const AssembleResult k = assemble(s, skip);
  ASSERT_TRUE(k.valid());
  EXPECT_EQ(k.report.buildings_skipped, 1u);
  EXPECT_NEAR(k.report.volume_after, 48, 1e-9);
  // By default the planar gap (one roof triangle missing) is closed, with
  // the roof's patch, and the building stays.
  const AssembleResult c = assemble(s);
  ASSERT_TRUE(c.valid());
  EXPECT_EQ(c.report.holes_closed, 1u);
  EXPECT_EQ(c.report.hole_faces_added, 1u);
  ASSERT_EQ(c.report.holes.size(), 1u);
  EXPECT_TRUE(c.report.holes[0].closed);
  EXPECT_EQ(c.report.holes[0].edges, 3u);
  EXPECT_EQ(c.report.holes[0].where, "building 0");
  EXPECT_EQ(c.report.buildings_skipped, 0u);
  EXPECT_NEAR(c.report.volume_after, 47, 1e-9);
  EXPECT_EQ(faces_of(c.validation.domain, "Buildings"), 10u);
}

TEST(AssembleCoincident, NonPlanarGapIsReportedWithItsLocation) {
  TriangleSoup s = test::city_box();
  add_building(s, {1, 1, 0}, {2, 2, 1});
  // Lift one roof corner and drop both roof triangles: the gap's four points
  // are no longer in one plane (0.5 off a 1 x 1 roof).
  std::uint32_t corner = UINT32_MAX;
  for (std::uint32_t v = 0; v < s.points.size(); ++v)
    if (s.points[v] == Vec3{2, 2, 1}) corner = v;
  ASSERT_NE(corner, UINT32_MAX);
  s.points[corner].z = 1.5;
  const std::size_t first_building_face = s.triangles.size() - 12;
  for (std::size_t t = s.triangles.size(); t-- > first_building_face;) {
    bool roof = true;
    for (auto v : s.triangles[t]) roof &= s.points[v].z >= 1;
    if (roof) {
      s.triangles.erase(s.triangles.begin() + t);
      s.triangle_patch.erase(s.triangle_patch.begin() + t);
      s.triangle_source.erase(s.triangle_source.begin() + t);
    }
  }
  const AssembleResult r = assemble(s);
  ASSERT_FALSE(r.valid());
  ASSERT_EQ(r.report.holes.size(), 1u);
  const HoleReport& h = r.report.holes[0];
  EXPECT_FALSE(h.closed);
  EXPECT_EQ(h.edges, 4u);
  EXPECT_EQ(h.where, "building 0");
  EXPECT_NEAR(h.location.x, 1.5, 1e-12);
  EXPECT_NEAR(h.location.y, 1.5, 1e-12);
  EXPECT_NEAR(h.perimeter, 2 + 2 * std::sqrt(1.25), 1e-12);
  EXPECT_GT(h.plane_deviation, 0.1);
  EXPECT_NE(h.what.find("not planar"), std::string::npos) << h.what;
}

TEST(AssembleCoincident, WrittenObjReadsBackAsTheValidDomain) {
  TriangleSoup s = test::city_box();
  add_building(s, {1, 1, 0}, {2, 2, 1});
  for (auto& p : s.points) p += Vec3{85000, 446000, 0};  // RD-like coordinates
  translate_to_local_origin(s);
  const AssembleResult r = assemble(s);
  ASSERT_TRUE(r.valid());
  const auto path = std::filesystem::temp_directory_path() / "assemble_test_domain.obj";
  write_domain_obj(r.validation.domain.surface, path.string());
  const TriangleSoup back = read_surface({path});
  const auto v = validate(back);
  ASSERT_TRUE(v.valid());
  EXPECT_NEAR(v.domain.enclosed_volume, 47, 1e-9);
  EXPECT_EQ(v.domain.surface.triangles.size(), r.report.triangles_out);
  EXPECT_EQ(faces_of(v.domain, "Terrain"), 30u);
  EXPECT_NEAR(back.user_point(0).x, r.validation.domain.surface.user_point(0).x, 0);
  // No temporary file left behind.
  for (const auto& e : std::filesystem::directory_iterator(path.parent_path()))
    EXPECT_EQ(e.path().string().find("assemble_test_domain.obj.tmp"), std::string::npos);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace urbanvoro
