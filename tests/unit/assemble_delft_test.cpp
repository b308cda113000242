// Acceptance of issue 5 on City4CFD's real Delft output and the Seattle STL
// set (../shared/data/real, see SOURCES.md): what assembles must come out as
// a file `check` accepts with all the input's patches; what does not yet
// must say why, per building.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "core/assemble/assemble.h"
#include "core/io/read.h"
#include "tests/unit/domain_shapes.h"

namespace urbanvoro {
namespace {

const std::filesystem::path kDelft =
    std::filesystem::path(URBANVORO_DATA_DIR) / "real/delft_city4cfd";

std::set<std::string> patches_with_faces(const Domain& d) {
  std::set<std::string> s;
  for (const auto& p : d.patches)
    if (p.faces > 0) s.insert(p.name);
  return s;
}

/// Assembles `inputs`, writes the OBJ, reads it back and validates it as
/// `urbanvoro check` would; returns the re-read domain's volume.
double assemble_write_check(const std::vector<std::filesystem::path>& inputs,
                            const std::string& tag) {
  const TriangleSoup soup = read_surface(inputs);
  const AssembleResult r = assemble(soup);
  EXPECT_TRUE(r.valid());
  if (!r.valid()) {
    for (const auto& n : r.report.notes) ADD_FAILURE() << n;
    return NAN;
  }
  const AssembleReport& rep = r.report;
  EXPECT_EQ(rep.triangles_in, 64336u);
  EXPECT_EQ(rep.coincident_pairs_removed, 1670u);  // every bottom duplicates the terrain
  EXPECT_EQ(rep.buildings_in, 150u);
  // The measurement: exact coincidences leave 5 134 intersecting
  // pairs, 1 285 of them coplanar overlaps of neighbouring walls.
  EXPECT_EQ(rep.intersecting_pairs_after_coincidences, 5134u);
  EXPECT_EQ(rep.coplanar_overlaps_after_coincidences, 1285u);
  EXPECT_TRUE(rep.intersections_resolved);
  EXPECT_EQ(rep.solids_united, 150u);
  EXPECT_EQ(rep.buildings_skipped, 0u);
  // The 35 clusters of touching buildings, 34 once the gap closing
  // joins the two that stand 2-3 cm apart at (-13.9, 53.3).
  EXPECT_EQ(rep.buildings_out, 34u);
  // The tolerance: about a thousand vertices merge, none moves farther than
  // it, and the fluid volume changes by a few m³ of 5.3 million (measured
  // 9.2 m³: slivers and strips at most 10 cm thick filled or cut).
  const SnapReport& sn = rep.snap;
  EXPECT_TRUE(sn.applied) << sn.note;
  EXPECT_GT(sn.vertices_merged, 500u);
  EXPECT_LE(sn.max_displacement, 0.1 + 1e-12);
  EXPECT_LT(std::abs(sn.volume_after - sn.volume_before), 1e-5 * sn.volume_before);
  EXPECT_NEAR(sn.volume_after, rep.volume_after, 1e-9 * rep.volume_after);
  // Snapping made folds sharper than 20 degrees (a Vegetation triangle
  // turned over at (102.5, -3.6); before the gap closing, a 0.5 degree
  // wedge between the walls at (-13.9, 53.3)); their vertices stay in
  // place, and the domain has none. (The gap closing left two of 0.77
  // degrees at (-10.6, 55.6) while it still moved walls in part.)
  // Nor any sharper than 30 (a roof corner snapped 9.7 cm down onto the
  // step below at (-54.1, 34.5, 6.48) folded the roof at 28.7 degrees, and
  // refinement stalled there), and no two sharp edges that snapping made
  // meet at under 10 degrees (corners of two buildings snapped together at
  // (-17.0, 51.0, 3.7): a pinch).
  EXPECT_GT(sn.folds_prevented, 0u);
  EXPECT_EQ(sn.folds_left, 0u);
  EXPECT_EQ(test::folds_sharper_than(r.validation.domain.surface, 30), 0u);
  EXPECT_GT(sn.narrow_angles_prevented, 0u);
  EXPECT_EQ(sn.narrow_angles_left, 0u);
  // Needles: edges far below the feature size collapse without moving a
  // feature; the volume stays (planar faces) and nothing gets shorter.
  const CollapseReport& c = rep.collapse;
  EXPECT_FALSE(c.reverted) << c.note;
  EXPECT_GT(c.collapsed, 100u);
  EXPECT_EQ(c.collapsed + c.kept_feature + c.kept_geometry <= c.candidates, true);
  EXPECT_LT(std::abs(c.volume_change), 1e-8 * rep.volume_after);
  // Nothing gets shorter. (The gap closing before the Boolean step leaves
  // one edge of 2e-8 m between two corners, which the collapse may not move
  // and snapping then removes: the result's shortest edge is 3.2 cm.)
  EXPECT_GE(c.shortest_edge_after, c.shortest_edge_before);
  {
    const TriangleSoup& out = r.validation.domain.surface;
    double shortest = INFINITY;
    for (const auto& t : out.triangles)
      for (int k = 0; k < 3; ++k)
        shortest = std::min(shortest, distance(out.points[t[k]], out.points[t[(k + 1) % 3]]));
    // Measured 1.98 mm (3.2 cm before the tilt rule; 0.68 mm before a
    // fold or crossing that snapping made kept only the moves that made it:
    // a 1 mm edge at (-9.49, 56.40, 3.39) stayed, where refinement stalled).
    EXPECT_GT(shortest, 1.5e-3);
  }
  // Gaps between buildings narrower than the tolerance are closed before
  // the Boolean step (the 2-3 cm slot at (-13.9, 53.3) of issue 3): the
  // lower buildings' facing walls move onto building 34, a few centimetres.
  const GapReport& g = rep.gaps;
  EXPECT_DOUBLE_EQ(g.tolerance, 0.1);
  // Measured: 8 vertices of 2 buildings; 6 kept because their wall facing
  // building 34 would move only in part (a tilt into a wedge).
  EXPECT_GE(g.buildings_changed, 2u);
  EXPECT_GE(g.vertices_moved, 8u);
  EXPECT_GT(g.vertices_kept_tilting, 0u);
  EXPECT_TRUE(g.reverted.empty());
  // At most 4 margins past the tolerance sideways, and as much plus a
  // margin down (bottoms).
  EXPECT_LE(g.max_displacement, std::sqrt(2.0) * (0.1 + 4e-3) + 1e-3);
  EXPECT_GT(g.max_displacement, 0.02);
  const std::set<std::string> expected{"Terrain", "Buildings", "Side_0",     "Side_1", "Side_2",
                                       "Side_3",  "Top",       "Vegetation", "Water"};
  EXPECT_EQ(std::set<std::string>(rep.patch_names_in.begin(), rep.patch_names_in.end()), expected);
  EXPECT_EQ(patches_with_faces(r.validation.domain), expected);

  const auto path = std::filesystem::temp_directory_path() / ("assemble_delft_" + tag + ".obj");
  write_domain_obj(r.validation.domain.surface, path.string());
  ValidationResult back = validate(read_surface({path}));
  std::filesystem::remove(path);
  EXPECT_TRUE(back.valid());
  for (const auto& d : back.diagnostics.items) EXPECT_NE(d.severity, Severity::error) << d.message;
  EXPECT_EQ(patches_with_faces(back.domain), expected);
  EXPECT_EQ(back.domain.surface.triangles.size(), rep.triangles_out);
  EXPECT_NEAR(back.domain.enclosed_volume, rep.volume_after, 1e-6 * rep.volume_after);
  // The buildings displace fluid: less than the box without buildings
  // (5 355 897.92 m³, `check` on the non-building faces), and the domain is
  // one shell (every building stands on the terrain).
  EXPECT_LT(rep.volume_after, 5355897.92 - 1e4);
  EXPECT_GT(rep.volume_after, 5355897.92 - 2e5);
  EXPECT_EQ(back.domain.shell_count, 1u);
  return back.domain.enclosed_volume;
}

TEST(AssembleDelft, LoD12AssemblesIntoAValidDomainWithAllPatches) {
  const double v = assemble_write_check({kDelft / "Delft_lod12.obj"}, "lod12");
  const double separate = assemble_write_check({kDelft / "lod12_separate"}, "separate");
  // The output_separately file set is the same surface.
  EXPECT_NEAR(separate, v, 1e-6 * v);
}

// LoD2.2 (issue 5's acceptance). Its terrain has gaps under buildings whose
// bottoms do not duplicate terrain triangles: all 195 are closed (flat
// footprints in their plane, a few as the terrain seen from above, cracks
// whose rims cross stitched). Buildings 31, 69 and 111 keep a 3-edge crack
// in their bottom (a wall point a fraction of a micrometre off the bottom's
// edge), stitched; building 55's roof ridge is written as two rims a few
// millimetres apart, repaired by merging its points closer than 1 cm. The
// 150 buildings then are valid solids, but touching ones (a wall line, a
// corner, a footprint on the terrain's closed gap) give non-manifold unions
// and differences: those groups are offset outward by 1 mm first. The
// result is one fluid region `check` accepts, with every input patch.
TEST(AssembleDelft, LoD22AssemblesIntoAValidDomainWithAllPatches) {
  const AssembleResult r = assemble(read_surface({kDelft / "Delft_lod22.obj"}));
  const AssembleReport& rep = r.report;
  ASSERT_TRUE(r.valid()) << (rep.notes.empty() ? "" : rep.notes.back());
  EXPECT_EQ(rep.triangles_in, 74107u);
  EXPECT_EQ(rep.coincident_pairs_removed, 1579u);
  EXPECT_EQ(rep.buildings_in, 150u);
  EXPECT_EQ(rep.buildings_skipped, 0u);
  EXPECT_EQ(rep.solids_united, 150u);
  EXPECT_TRUE(rep.problems.empty());
  EXPECT_EQ(rep.buildings_repaired, 1u);  // building 55
  // As many groups of touching buildings as LoD1.2.
  EXPECT_EQ(rep.buildings_out, 34u);
  EXPECT_TRUE(rep.snap.applied) << rep.snap.note;
  // Snapping makes no fold sharper than 20 degrees (it made 15-20 before
  // they were prevented); 3 are in the data's roofs (at (-33.8, 39.3),
  // (-33.6, 39.2) and (-44.6, 35.8): 13.7, 11.5 and 1.4 degrees, the same
  // without snapping).
  EXPECT_GT(rep.snap.folds_prevented, 0u);
  EXPECT_EQ(rep.snap.folds_left, 0u);
  EXPECT_LE(test::folds_sharper_than(r.validation.domain.surface, 20), 3u);
  EXPECT_LE(rep.snap.max_displacement, 0.1 + 1e-12);
  std::size_t ground = 0, cracks = 0;
  for (const auto& h : rep.holes) {
    EXPECT_TRUE(h.closed) << h.where << ": " << h.what;
    ground += h.where == "the domain without buildings";
    if (h.where == "building 31" || h.where == "building 69" || h.where == "building 111") {
      EXPECT_EQ(h.edges, 3u);
      EXPECT_EQ(h.closed_as, "stitched crack");
      ++cracks;
    }
    EXPECT_LT(std::abs(h.location.x), 125);
    EXPECT_LT(std::abs(h.location.y), 108);
  }
  EXPECT_EQ(ground, 182u);
  EXPECT_EQ(cracks, 3u);
  // The offset: reported, and far below the data's ~10 cm accuracy.
  EXPECT_GT(rep.buildings_offset, 0u);
  EXPECT_EQ(rep.offset_building_ids.size(), rep.buildings_offset);
  EXPECT_DOUBLE_EQ(rep.offset_distance, 1e-3);
  EXPECT_GT(rep.offset_max_displacement, 0);
  EXPECT_LE(rep.offset_max_displacement, 4e-3 + 1e-12);
  const std::set<std::string> expected{"Terrain", "Buildings", "Side_0",     "Side_1", "Side_2",
                                       "Side_3",  "Top",       "Vegetation", "Water"};
  EXPECT_EQ(std::set<std::string>(rep.patch_names_in.begin(), rep.patch_names_in.end()), expected);
  EXPECT_EQ(patches_with_faces(r.validation.domain), expected);

  const auto path = std::filesystem::temp_directory_path() / "assemble_delft_lod22.obj";
  write_domain_obj(r.validation.domain.surface, path.string());
  ValidationResult back = validate(read_surface({path}));
  std::filesystem::remove(path);
  EXPECT_TRUE(back.valid());
  for (const auto& d : back.diagnostics.items) EXPECT_NE(d.severity, Severity::error) << d.message;
  EXPECT_EQ(patches_with_faces(back.domain), expected);
  EXPECT_EQ(back.domain.shell_count, 1u);  // sealed pockets under buildings filled in
  EXPECT_NEAR(back.domain.enclosed_volume, rep.volume_after, 1e-6 * rep.volume_after);
  // The buildings displace fluid (the box without them holds 5 355 897.92
  // m³; measured: LoD1.2 leaves 5.2786e6, LoD2.2 5.2944e6, its pitched
  // roofs displacing less than LoD1.2's flat blocks).
  EXPECT_LT(rep.volume_after, 5355897.92 - 1e4);
  EXPECT_GT(rep.volume_after, 5355897.92 - 2e5);
}

// The Seattle STL set: the patches (one STL each) are not stitched to each
// other. The refusal says so per part: every gap names the part(s) whose
// open edges it is made of, and where.
TEST(AssembleSeattle, StlSetIsRefusedWithReasonsPerPart) {
  ReadOptions ro;
  ro.stl_axes = StlAxes::y_up;
  const AssembleResult r = assemble(
      read_surface({std::filesystem::path(URBANVORO_DATA_DIR) / "real/seattle_city4cfd_stl"}, ro));
  ASSERT_FALSE(r.valid());
  EXPECT_EQ(r.report.buildings_in, 12u);
  ASSERT_EQ(r.report.problems.size(), 8u);
  for (const auto& p : r.report.problems) EXPECT_FALSE(p.what.empty());
  ASSERT_NE(r.validation.diagnostics.find("open_boundary"), nullptr);
  bool ground_reason = false;
  for (const auto& n : r.report.notes)
    ground_reason |=
        n.find("domain without its buildings is not valid (open_boundary") != std::string::npos;
  EXPECT_TRUE(ground_reason);
  // Per part: the ground and the top are each unstitched from the sides.
  std::set<std::string> parts;
  ASSERT_EQ(r.report.holes.size(), 15u);
  for (const auto& h : r.report.holes) {
    EXPECT_FALSE(h.closed);
    EXPECT_NE(h.what.find("not stitched"), std::string::npos) << h.what;
    for (const char* part : {"ground", "top", "inlet", "outlet", "Lside", "Rside"})
      if (h.what.find(std::string(" of ") + part + " ") != std::string::npos) parts.insert(part);
  }
  EXPECT_EQ(parts, (std::set<std::string>{"ground", "top"}));
}

}  // namespace
}  // namespace urbanvoro
