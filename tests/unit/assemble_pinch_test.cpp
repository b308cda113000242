// Corner-to-corner pinches between buildings (issue 3 + 5: the assembled
// Delft LoD1.2 domain stalled at (-17.0, 51.0, 3.8) with 4 951 uncovered
// triangles). There a tall building T and a low one L stand corner to
// corner: L's wall runs 7.7 mm outside the line of T's wall and its corner
// reaches 2.6 cm past T's; a third building M fills the corner between them
// up to 3.2 m, its wall 7.7 mm to 1.9 cm in front of T's. Gap closing moved
// M's wall into T but kept L's corner in place (moving it "tilts" L's wall
// by 0.17 degrees), and snapping then merged T's corner with L's at M's roof
// and at L's roof height: T's corner edge bent by 2.6 cm and met L's corner
// edge in a wedge of a fraction of a degree, a pinch of solid between two
// fluid regions where VoroCrust's C1/C2 (thesis §3.2.3) drive the spheres
// towards zero. Here the same configuration in a small box, axis-aligned
// (x along T's wall, y into T), the buildings' sizes shrunk, the
// sub-tolerance offsets as in Delft.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "assemble_fixtures.h"
#include "core/assemble/assemble.h"
#include "domain_shapes.h"
#include "refine_fixtures.h"

namespace urbanvoro {
namespace {

using test::add_point;
using test::add_triangle;
using test::notes;
using test::prism;

/// City4CFD-like raw box [0, 6]² × [0, 4] (normals into the fluid),
/// patches Terrain, Top and Sides, 4 × 4 cells per side (grid lines at
/// multiples of 1.5, clear of the buildings by more than the tolerance).
TriangleSoup raw_box() {
  TriangleSoup s;
  test::add_box(s, {0, 0, 0}, {6, 6, 4}, "Box", /*inward=*/true, 4);
  TriangleSoup out = s;
  out.patch_names.clear();
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    Vec3 c{};
    for (auto v : s.triangles[t]) c += s.points[v] / 3.0;
    out.triangle_patch[t] = out.patch_index(c.z == 0 ? "Terrain" : c.z == 4 ? "Top" : "Sides");
  }
  return out;
}

// T's corner at (2.6, 3.1); L's corner 2.57 cm along T's wall and 7.7 mm
// outside it; M between them, its wall facing T's 7.7 mm (at L) to 1.9 cm
// away (Delft: 3.08 m along), sharing its other wall's line with L's.
constexpr double kAx = 2.6, kAy = 3.1;
constexpr double kBx = kAx + 0.0257, kBy = kAy - 0.0077;
TriangleSoup corner_pinch() {
  TriangleSoup s = raw_box();
  prism(s, {kAx, kAy, 0}, {4.1, kAy, 0}, {4.1, 4.6, 0}, {kAx, 4.6, 0}, 3.0);            // T
  prism(s, {1.2, 1.8, 0}, {kBx, 1.8, 0}, {kBx, kBy, 0}, {1.2, kBy, 0}, 1.47);           // L
  prism(s, {kBx, 1.8, 0}, {3.9, 1.8, 0}, {3.9, kAy - 0.019, 0}, {kBx, kBy, 0}, 1.195);  // M
  return s;
}

/// Pairs of sharp edges (faces more than 30 degrees apart) at one vertex of
/// the assembled domain making less than `deg` degrees with each other: at
/// such a wedge two corner edges meet (the pinch).
std::size_t narrow_sharp_edge_angles(const TriangleSoup& s, double deg) {
  std::vector<std::vector<std::uint32_t>> ends(s.points.size());
  test::for_each_edge_dihedral(s, [&](std::uint32_t a, std::uint32_t b, double c) {
    if (c < std::cos(30 * M_PI / 180)) {
      ends[a].push_back(b);
      ends[b].push_back(a);
    }
  });
  std::size_t n = 0;
  for (std::size_t v = 0; v < ends.size(); ++v)
    for (std::size_t i = 0; i < ends[v].size(); ++i)
      for (std::size_t j = i + 1; j < ends[v].size(); ++j) {
        const Vec3 u = s.points[ends[v][i]] - s.points[v], w = s.points[ends[v][j]] - s.points[v];
        n += dot(u, w) / (length(u) * length(w)) > std::cos(deg * M_PI / 180);
      }
  return n;
}

// The three buildings become one solid (M's and L's walls facing T moved
// into it: L's wall leaves T through T's other wall, at a right angle, so
// moving its corner makes no wedge), no two corner edges meet at a narrow
// angle, and the domain refines to convergence with default parameters.
TEST(AssemblePinch, CornerToCornerBuildingsRefineToConvergence) {
  const AssembleResult r = assemble(corner_pinch());
  ASSERT_TRUE(r.valid()) << notes(r.report);
  const AssembleReport& rep = r.report;
  EXPECT_EQ(rep.buildings_out, 1u) << notes(rep);
  // L's corner moved with M's (their shared wall line), none kept tilting.
  EXPECT_EQ(rep.gaps.vertices_kept_tilting, 0u) << notes(rep);
  EXPECT_GE(rep.gaps.vertices_moved, 6u) << notes(rep);
  EXPECT_LE(rep.gaps.max_displacement, 0.1);
  EXPECT_LE(rep.snap.max_displacement, 0.1 + 1e-12);
  EXPECT_EQ(rep.snap.narrow_angles_left, 0u);
  const Domain& d = r.validation.domain;
  EXPECT_EQ(narrow_sharp_edge_angles(d.surface, 10), 0u);
  EXPECT_EQ(test::folds_sharper_than(d.surface, 30), 0u);
  // The fluid lost is below the buildings' accuracy: the slots' and the
  // corners' volume (M's slot: 1.3 cm mean × 1.5 m × 1.2 m).
  const double solids = 1.5 * 1.5 * 3.0 + (kBx - 1.2) * (kBy - 1.8) * 1.47 +
                        (3.9 - kBx) * (kBy - 1.8 + kAy - 0.019 - 1.8) / 2 * 1.195;
  EXPECT_LT(rep.volume_after, 6 * 6 * 4 - solids);
  EXPECT_GT(rep.volume_after, 6 * 6 * 4 - solids - 0.05);

  // Default sizing, then halved (issue 3: it stays converged).
  for (double factor : {1.0, 0.5}) {
    SCOPED_TRACE(factor);
    CaseConfig cfg;
    cfg.limits.max_triangles = 200000;
    cfg.patch_defaults.max_triangle_area = Refiner::automatic_max_triangle_area(d) * factor;
    Refiner ref(d, cfg);
    ref.run(-1, nullptr, {});
    testing::expect_converged_on_the_input(ref, d, cfg.patch_defaults.sharp_angle_deg);
  }
}

}  // namespace
}  // namespace urbanvoro
