// A fold that snapping would make keeps only the vertices whose move made
// it (snap_to_tolerance, core/assemble/snap.cpp). The assembled Delft LoD1.2
// domain stalled at (-9.49, 56.40, 3.39) with 21 uncovered triangles (C3,
// C2): there a roof-step corner of two touching buildings kept a 1 mm edge
// to the touch offset's corner beside it on the facade/roof line. Snapping
// had merged the two into the step's upper corner (a move within the
// facade's plane), but a 2.5 cm slot of fluid across the facade closed at
// its foot only and folded its far wall onto the facade, in a face that
// also had that corner: every vertex of the fold's faces was kept in place,
// the corner with them. Here the same in a small domain: air above a roof
// at z = 0.4 with a slot in it, 2.5 cm wide at its floor and 15 cm at the
// roof (snapping closes its floor, not its top: a fold of 17 degrees), and
// a vertex on the slot's rim 1 mm from the slot's corner, in the plane of
// the wall face the fold has.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/assemble/assemble.h"
#include "domain_shapes.h"
#include "refine_fixtures.h"

namespace urbanvoro {
namespace {

using test::add_point;
using test::add_triangle;

constexpr double kRoof = 0.4, kTopZ = 1.2;
constexpr double kSlotY = 1.0, kFloorWidth = 0.025, kRimWidth = 0.15;
constexpr double kRimGap = 0.001;  // the rim vertex's distance from the slot's corner

/// A triangle a b c whose normal points along `out` (out of the fluid).
void face(TriangleSoup& s, std::uint32_t a, std::uint32_t b, std::uint32_t c, Vec3 out,
          const std::string& patch) {
  const Vec3 n = cross(s.points[b] - s.points[a], s.points[c] - s.points[a]);
  if (dot(n, out) < 0) std::swap(b, c);
  add_triangle(s, a, b, c, patch);
}

/// Air [0, 2]² × [kRoof, kTopZ] above a roof, and the slot [0.5, 1.5] ×
/// [kSlotY, kSlotY + width] below it down to z = 0, its width growing from
/// kFloorWidth at the floor to kRimWidth at the roof (the far wall leans).
/// The rim along the near wall has a vertex kRimGap from the corner at
/// x = 1.5. Normals out of the fluid; patches Top, Sides, Buildings.
TriangleSoup slot_beside_rim_vertex() {
  TriangleSoup s;
  const double x0 = 0.5, x1 = 1.5, y0 = kSlotY;
  // Slot: near wall (y = y0), leaning far wall, floor, two ends.
  const auto b0 = add_point(s, {x0, y0, 0}), b1 = add_point(s, {x1, y0, 0});
  const auto t0 = add_point(s, {x0, y0, kRoof}), t1 = add_point(s, {x1, y0, kRoof});
  const auto x = add_point(s, {x1 - kRimGap, y0, kRoof});
  const auto c0 = add_point(s, {x0, y0 + kFloorWidth, 0}),
             c1 = add_point(s, {x1, y0 + kFloorWidth, 0});
  const auto u0 = add_point(s, {x0, y0 + kRimWidth, kRoof}),
             u1 = add_point(s, {x1, y0 + kRimWidth, kRoof});
  const std::string B = "Buildings";
  face(s, b0, b1, t1, {0, -1, 0}, B);
  face(s, b0, t1, x, {0, -1, 0}, B);
  face(s, b0, x, t0, {0, -1, 0}, B);
  face(s, c0, c1, u1, {0, 1, 0}, B);
  face(s, c0, u1, u0, {0, 1, 0}, B);
  face(s, b0, b1, c1, {0, 0, -1}, B);
  face(s, b0, c1, c0, {0, 0, -1}, B);
  face(s, b0, c0, u0, {-1, 0, 0}, B);
  face(s, b0, u0, t0, {-1, 0, 0}, B);
  face(s, b1, c1, u1, {1, 0, 0}, B);
  face(s, b1, u1, t1, {1, 0, 0}, B);
  // Roof around the slot's opening (t0 x t1 u1 u0), facing down.
  const auto o0 = add_point(s, {0, 0, kRoof}), o1 = add_point(s, {2, 0, kRoof});
  const auto o2 = add_point(s, {2, 2, kRoof}), o3 = add_point(s, {0, 2, kRoof});
  const Vec3 down{0, 0, -1};
  face(s, o0, o1, x, down, B);
  face(s, o1, t1, x, down, B);
  face(s, o0, x, t0, down, B);
  face(s, o1, o2, u1, down, B);
  face(s, o1, u1, t1, down, B);
  face(s, o2, o3, u0, down, B);
  face(s, o2, u0, u1, down, B);
  face(s, o3, o0, t0, down, B);
  face(s, o3, t0, u0, down, B);
  // Top and sides of the air.
  const auto p0 = add_point(s, {0, 0, kTopZ}), p1 = add_point(s, {2, 0, kTopZ});
  const auto p2 = add_point(s, {2, 2, kTopZ}), p3 = add_point(s, {0, 2, kTopZ});
  face(s, p0, p1, p2, {0, 0, 1}, "Top");
  face(s, p0, p2, p3, {0, 0, 1}, "Top");
  const std::uint32_t lo[4] = {o0, o1, o2, o3}, hi[4] = {p0, p1, p2, p3};
  const Vec3 out[4] = {{0, -1, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}};
  for (int k = 0; k < 4; ++k) {
    const int l = (k + 1) % 4;
    face(s, lo[k], lo[l], hi[l], out[k], "Sides");
    face(s, lo[k], hi[l], hi[k], out[k], "Sides");
  }
  return s;
}

double shortest_edge(const TriangleSoup& s) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : s.triangles)
    for (int k = 0; k < 3; ++k)
      best = std::min(best, distance(s.points[t[k]], s.points[t[(k + 1) % 3]]));
  return best;
}

// Snapped with the default tolerance (0.1): the rim vertex 1 mm from the
// corner merges into it, the slot's floor stays (closing it would fold the
// far wall onto the near one), the domain is valid, without new folds, its
// volume unchanged, and it refines to convergence with default parameters.
// (Before, nothing snapped and the 1 mm edge stayed; this small domain
// refines even so, Delft's 345 m one stalled at it.)
TEST(AssembleFold, RimVertexBesideAFoldSnapsAndRefinesToConvergence) {
  const ValidationResult in = validate(slot_beside_rim_vertex());
  ASSERT_TRUE(in.valid()) << (in.diagnostics.items.empty() ? "" : in.diagnostics.items[0].message);
  ASSERT_NEAR(shortest_edge(in.domain.surface), kRimGap, 1e-12);
  ASSERT_EQ(test::folds_sharper_than(in.domain.surface, 30), 0u);
  const double slot = (kFloorWidth + kRimWidth) / 2 * kRoof * 1.0;
  ASSERT_NEAR(in.domain.enclosed_volume, 4 * (kTopZ - kRoof) + slot, 1e-9);

  TriangleSoup s = in.domain.surface;
  std::vector<char> building(s.patch_names.size(), 0);
  for (std::size_t p = 0; p < s.patch_names.size(); ++p)
    building[p] = s.patch_names[p] == "Buildings";
  ValidationResult snapped;
  const AssembleOptions defaults;
  ASSERT_EQ(defaults.snap_tolerance, 0.1);
  const SnapReport r = snap_to_tolerance(s, defaults.snap_tolerance, defaults.sharp_angle_deg,
                                         building, defaults.validation, &snapped);
  EXPECT_TRUE(r.applied) << r.note;
  const ValidationResult out = r.applied ? std::move(snapped) : validate(s);
  ASSERT_TRUE(out.valid());
  EXPECT_EQ(r.folds_left, 0u) << r.note;
  EXPECT_GE(r.folds_prevented, 1u);  // closing the floor was tried and undone
  EXPECT_EQ(test::folds_sharper_than(out.domain.surface, 30), 0u);
  // The 1 mm rim edge is gone; the floor's 2.5 cm width is the shortest edge.
  EXPECT_NEAR(shortest_edge(out.domain.surface), kFloorWidth, 1e-12);
  EXPECT_LE(r.max_displacement, kRimGap + 1e-12);
  EXPECT_NEAR(out.domain.enclosed_volume, in.domain.enclosed_volume, 1e-12);

  CaseConfig cfg;
  cfg.limits.max_triangles = 200000;
  Refiner ref(out.domain, cfg);
  ref.run(-1, nullptr, {});
  testing::expect_converged_on_the_input(ref, out.domain, cfg.patch_defaults.sharp_angle_deg);
}

}  // namespace
}  // namespace urbanvoro
