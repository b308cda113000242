// Refinement at corners between protected edges (issue 3; thesis §3.2.3
// C1/C2, §4.2.1) in city-like domains: a triangular building or a coplanar
// triangular Water patch on the terrain of a box domain, refined to
// convergence and checked by the independent brute-force verifier (the same
// assertions as refine_data_test). fandisk's 19° corner is in
// refine_data_test (Stretch/RefineData.*fandisk*).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "refine_fixtures.h"

using namespace urbanvoro;
using namespace urbanvoro::testing;

namespace {

constexpr double kPi = 3.14159265358979323846;

enum class Feature { building, water };

struct Corner {
  std::string name;
  Feature feature;
  Vec3 q, r;  // footprint P(3,4) Q R on the terrain
  double sizing_factor;
};

void PrintTo(const Corner& c, std::ostream* os) {
  *os << c.name;
}

/// Footprint with the angle θ at Q(7,4) and a right angle at P(3,4).
Vec3 apex_r(double theta_deg) {
  return {3, 4 + 4 * std::tan(theta_deg * kPi / 180), 0};
}

/// A 10×10×5 box domain (Terrain, Top, Front, Back, Side_1, Side_2) with a
/// triangle P Q R on the terrain: a prism building of height 2 (the fluid is
/// the box minus the building) or a coplanar Water patch.
Domain triangle_domain(const Corner& c) {
  SoupBuilder b;
  const double H = 5, h = 2;
  const Vec3 A{0, 0, 0}, B{10, 0, 0}, C{10, 10, 0}, D{0, 10, 0};
  const Vec3 P{3, 4, 0}, Q = c.q, R = c.r;
  const Vec3 down{0, 0, -1};
  // Terrain: the square minus the triangle (R above P's right angle or
  // between P and Q in x), seven triangles.
  b.tri(A, B, Q, down, "Terrain");
  b.tri(A, Q, P, down, "Terrain");
  b.tri(A, P, R, down, "Terrain");
  b.tri(A, R, D, down, "Terrain");
  b.tri(D, R, C, down, "Terrain");
  b.tri(R, Q, C, down, "Terrain");
  b.tri(B, C, Q, down, "Terrain");
  if (c.feature == Feature::building) {
    // Walls and roof: normals point into the building (out of the fluid).
    const Vec3 up{0, 0, h};
    const Vec3 centre = (P + Q + R) / 3.0;
    auto wall = [&](const Vec3& u, const Vec3& v) {
      b.quad(u, v, v + up, u + up, centre - (u + v) * 0.5, "Buildings");
    };
    wall(P, Q);
    wall(Q, R);
    wall(R, P);
    b.tri(P + up, Q + up, R + up, down, "Buildings");
  } else {
    b.tri(P, Q, R, down, "Water");
  }
  const Vec3 z{0, 0, H};
  b.quad(A + z, B + z, C + z, D + z, {0, 0, 1}, "Top");
  b.quad(A, B, B + z, A + z, {0, -1, 0}, "Front");
  b.quad(D, C, C + z, D + z, {0, 1, 0}, "Back");
  b.quad(A, D, D + z, A + z, {-1, 0, 0}, "Side_1");
  b.quad(B, C, C + z, B + z, {1, 0, 0}, "Side_2");
  return b.domain();
}

class RefineCorner : public ::testing::TestWithParam<Corner> {};

TEST_P(RefineCorner, ConvergesWithoutCoveredSeeds) {
  const Corner& c = GetParam();
  const Domain d = triangle_domain(c);
  CaseConfig cfg;
  if (c.sizing_factor != 1)
    cfg.patch_defaults.max_triangle_area =
        Refiner::automatic_max_triangle_area(d) * c.sizing_factor;
  Refiner r(d, cfg);
  // REFINE_VERBOSE=1 prints the per-iteration reports (for measuring).
  const bool verbose = std::getenv("REFINE_VERBOSE") != nullptr;
  r.run(-1, nullptr, [&](const IterationReport& it) {
    if (verbose)
      std::printf("it %3d  tri %7zu  uncov %6zu  covered %5zu  open %4zu  rmin %.3g  %.3fs\n",
                  it.iteration, it.triangles, it.uncovered_triangles, it.covered_seeds,
                  it.open_protected_edges, it.min_radius, it.seconds);
  });
  expect_converged_on_the_input(r, d, cfg.patch_defaults.sharp_angle_deg);
}

// The ranked C3 envelope at acute features (refiner.cpp, compute_radii) is
// a per-vertex function of the previous radii, so the result must not
// depend on the thread count there either (the other determinism tests have
// no acute feature).
TEST(RefineCornerDeterminism, AcuteBuildingConvergesIdenticallyWithOneAndTwoThreads) {
  const Domain d = triangle_domain(Corner{"", Feature::building, {7, 4, 0}, apex_r(45), 1});
  expect_converges_identically_on_one_and_two_threads(d, CaseConfig{});
}

std::string corner_name(const ::testing::TestParamInfo<Corner>& info) {
  return info.param.name;
}

const Vec3 kQ{7, 4, 0};

// Corners between protected edges whose faces meet at 90° or flat: Water
// outlines with 19° and 5° corners (patch boundaries, dihedral 180°), and
// buildings whose walls meet at 60° and at 45° (wall-to-wall dihedral). The
// 45° walls and the 5° corner are acute features (below kAcuteDeg = 55°,
// refiner.cpp): they converge only with the ranked C3 envelope there
// (compute_radii); before it, building_45deg stalled (2 410 uncovered after
// 37 iterations, radii down to 2.6e-4) and water_5deg stopped at the radius
// floor (31 uncovered). Now: building_45deg 19 iterations (6 108 triangles),
// halved 18 (11 096); water_5deg 17 (5 460), halved 23 (10 604).
INSTANTIATE_TEST_SUITE_P(
    Acute, RefineCorner,
    ::testing::Values(
        Corner{"water_19deg", Feature::water, kQ, apex_r(19), 1},
        Corner{"water_19deg_halved", Feature::water, kQ, apex_r(19), 0.5},
        Corner{"water_5deg", Feature::water, kQ, apex_r(5), 1},
        Corner{"water_5deg_halved", Feature::water, kQ, apex_r(5), 0.5},
        Corner{"building_60deg", Feature::building, kQ, {5, 4 + 2 * std::sqrt(3.0), 0}, 1},
        Corner{"building_45deg", Feature::building, kQ, apex_r(45), 1},
        Corner{"building_45deg_halved", Feature::building, kQ, apex_r(45), 0.5}),
    corner_name);

// Not converging yet (measured with the ranked C3 envelope and the deferred
// midpoints at acute features, refiner.cpp): the building whose walls meet
// at 19° at Q (71° at R). Stagnation after 38 iterations with 12 762
// triangles, 443 uncovered (halved sizing: 41, 14 218, 119), radii down to
// 5e-5; 308 of the 443 uncovered triangles lie within 0.01 of the two acute
// 3-edge corners where the 19° edge meets roof and terrain, the rest near
// the top one (427 on walls and roof; 294 have three face vertices, mostly
// C2-limited to r ≈ y·sin 9.5°). Along the
// edge itself it used to cascade (4 597 uncovered, 33 956 triangles, all
// along the edge): midpoints of unprotected edges landed in the (1 − α)
// core of an edge sphere and C4 halved it, uncovering the row of face
// vertices that had fitted it; those splits are now deferred.
// Unchanged by the faithfulness rules (refiner.cpp, flip_keeps_surface);
// with the longest-edge bisection path that was measured and not kept it
// stagnated after 36 iterations with 10 910 triangles, 322 uncovered.
// Run with
//   REFINE_VERBOSE=1 refine_corner_test --gtest_also_run_disabled_tests
//   --gtest_filter='DISABLED_*'
INSTANTIATE_TEST_SUITE_P(DISABLED_Acute, RefineCorner,
                         ::testing::Values(Corner{"building_19deg", Feature::building, kQ,
                                                  apex_r(19), 1}),
                         corner_name);

}  // namespace
