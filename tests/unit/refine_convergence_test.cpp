// Refinement to convergence (issue 3 acceptance): zero uncovered triangles
// and zero covered seeds, checked by an independent brute-force verifier;
// vertices on the input surface; feature edges kept as protected chains.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <thread>

#include "core/util/errors.h"
#include "refine_fixtures.h"

using namespace urbanvoro;
using namespace urbanvoro::testing;

namespace {

struct Outcome {
  bool converged = false;
  int iterations = 0;
  std::shared_ptr<const RefinementSnapshot> snap;
};

Outcome refine_to_end(const Domain& d, const CaseConfig& cfg) {
  Refiner r(d, cfg);
  // REFINE_VERBOSE=1 prints the per-iteration reports (for measuring).
  const bool verbose = std::getenv("REFINE_VERBOSE") != nullptr;
  r.run(-1, nullptr, [&](const IterationReport& it) {
    if (verbose)
      std::printf(
          "it %3d  tri %7zu  uncov %6zu  covered %5zu  oversized %6zu  open %4zu  flips %6zu  "
          "shrunk %5zu "
          "rounds %3d  rmin %.3g  %.3fs\n",
          it.iteration, it.triangles, it.uncovered_triangles, it.covered_seeds,
          it.oversized_triangles, it.open_protected_edges, it.flips, it.shrunk_spheres,
          it.shrink_rounds, it.min_radius, it.seconds);
  });
  if (verbose) {
    std::printf("stop: %s\n", r.stop_reason().c_str());
    const auto snap = r.snapshot();
    for (const auto& reg : snap->non_converging)
      std::printf("  region: %zu triangles at (%.4g, %.4g, %.4g) patch %s, limited by %s\n",
                  reg.triangles, reg.center.x, reg.center.y, reg.center.z,
                  snap->surface.patch_names[reg.patch].c_str(), to_string(reg.condition));
  }
  Outcome o;
  o.converged = r.converged();
  o.iterations = static_cast<int>(r.history().size());
  o.snap = r.snapshot();
  return o;
}

void expect_conforming(const Outcome& o, const Domain& d, double sharp_deg = 30.0) {
  ASSERT_TRUE(o.snap);
  const auto& rep = o.snap->report;
  EXPECT_TRUE(o.converged) << "iterations " << o.iterations << ", triangles " << rep.triangles
                           << ", uncovered " << rep.uncovered_triangles << ", covered seeds "
                           << rep.covered_seeds;
  EXPECT_EQ(rep.uncovered_triangles, 0u);
  EXPECT_EQ(rep.covered_seeds, 0u);
  EXPECT_TRUE(o.snap->uncovered_triangles.empty());
  const Verdict v = verify_brute_force(*o.snap);
  EXPECT_TRUE(v.ok()) << "missing pairs " << v.missing_pairs << ", covered " << v.covered
                      << ", misplaced " << v.bad_seed_position << ", wrong side " << v.wrong_side
                      << ", non-finite " << v.non_finite;
  const double D = d.bbox.diagonal();
  EXPECT_LE(max_distance_to_input(*o.snap, d), 1e-9 * D);
  EXPECT_EQ(broken_feature_chains(*o.snap, d, sharp_deg, 1e-9 * D), 0u);
}

}  // namespace

TEST(RefineFeatures, CubeHasTwelveSharpEdgesAndEightCorners) {
  const Domain d = box_domain({0, 0, 0}, {1, 1, 1});
  Refiner r(d, CaseConfig{});
  r.step();
  // Before any split the protected edges are the input's: the 12 cube edges,
  // not the 6 face diagonals.
  const auto snap = r.snapshot();
  EXPECT_EQ(snap->protected_edges.size(), 12u);
  EXPECT_EQ(snap->protected_vertices.size(), 8u);
  for (const auto& [a, b] : snap->protected_edges) {
    const Vec3 e = snap->surface.vertices[a] - snap->surface.vertices[b];
    const int axes = (e.x != 0) + (e.y != 0) + (e.z != 0);
    EXPECT_EQ(axes, 1) << "a face diagonal was protected";
  }
}

TEST(RefineFeatures, CoplanarWaterOutlineIsProtected) {
  const Domain d = city_domain();
  Refiner r(d, CaseConfig{});
  r.step();
  const auto snap = r.snapshot();
  const auto& V = snap->surface.vertices;
  std::size_t water_outline = 0, terrain_interior = 0;
  for (const auto& [a, b] : snap->protected_edges) {
    const Vec3 p = V[a], q = V[b];
    if (p.z != 0 || q.z != 0) continue;
    const Vec3 m = (p + q) * 0.5;
    const bool on_water_outline = ((m.x == 1 || m.x == 3) && m.y > 1 && m.y < 3) ||
                                  ((m.y == 1 || m.y == 3) && m.x > 1 && m.x < 3);
    const bool on_footprint = ((m.x == 4 || m.x == 6) && m.y >= 4 && m.y <= 6) ||
                              ((m.y == 4 || m.y == 6) && m.x >= 4 && m.x <= 6);
    const bool on_border = m.x == 0 || m.x == 10 || m.y == 0 || m.y == 10;
    if (on_water_outline) ++water_outline;
    if (!on_water_outline && !on_footprint && !on_border) ++terrain_interior;
  }
  EXPECT_EQ(water_outline, 4u);     // the 4 sides of the water rectangle (one input edge each)
  EXPECT_EQ(terrain_interior, 0u);  // flat terrain edges are not protected
  // The water's 4 corners and the building's 8 corners are protected vertices.
  std::size_t water_corners = 0;
  for (std::uint32_t v : snap->protected_vertices) {
    const Vec3 p = V[v];
    if (p.z == 0 && (p.x == 1 || p.x == 3) && (p.y == 1 || p.y == 3)) ++water_corners;
  }
  EXPECT_EQ(water_corners, 4u);
}

TEST(RefineConvergence, UnitCube) {
  const Domain d = box_domain({0, 0, 0}, {1, 1, 1});
  const Outcome o = refine_to_end(d, CaseConfig{});
  expect_conforming(o, d);
  // Every triangle has a seed pair, each seed pair names its triangle once.
  EXPECT_EQ(o.snap->seed_pairs.size(), o.snap->surface.triangles.size());
}

TEST(RefineConvergence, SubdividedBoxWithPatchPerFace) {
  const Domain d = box_domain({0, 0, 0}, {2, 1, 0.5}, 3, false);
  expect_conforming(refine_to_end(d, CaseConfig{}), d);
}

TEST(RefineConvergence, BoxDomainWithBuildingAndWater) {
  const Domain d = city_domain();
  expect_conforming(refine_to_end(d, CaseConfig{}), d);
}

TEST(RefineConvergence, BoxDomainWithBuildingHalvedSizing) {
  const Domain d = city_domain();
  CaseConfig cfg;
  cfg.patch_defaults.max_triangle_area = Refiner::automatic_max_triangle_area(d) / 2;
  expect_conforming(refine_to_end(d, cfg), d);
}

TEST(RefineConditions, RadiiRespectDeepCoverageAndLipschitz) {
  const Domain d = city_domain();
  CaseConfig cfg;
  Refiner r(d, cfg);
  r.run();
  const auto snap = r.snapshot();
  const auto& V = snap->surface.vertices;
  const auto& R = snap->surface.radius;
  const double alpha = cfg.deep_coverage_alpha, L = cfg.lipschitz;
  std::size_t deep = 0, lipschitz = 0, pairs = 0;
  for (std::size_t i = 0; i < V.size(); ++i)
    for (std::size_t j = 0; j < V.size(); ++j) {
      if (i == j) continue;
      const double dij = distance(V[i], V[j]);
      // C4 (§3.2.3): no vertex inside the (1 − α)-shrunk sphere of another.
      if (dij < (1 - alpha) * R[i] * (1 - 1e-12)) ++deep;
      // C3 holds between radii that shrinking did not touch afterwards.
      const auto ci = snap->condition[i], cj = snap->condition[j];
      if (ci == LimitingCondition::shrunk || cj == LimitingCondition::shrunk ||
          ci == LimitingCondition::floor || cj == LimitingCondition::floor)
        continue;
      ++pairs;
      if (R[i] > R[j] + L * dij * (1 + 1e-12) + 1e-15) ++lipschitz;
    }
  EXPECT_EQ(deep, 0u);
  EXPECT_EQ(lipschitz, 0u);
  EXPECT_GT(pairs, 1000u);
}

TEST(RefineConditions, CubeFaceSpheresDoNotCoverOtherFaces) {
  // C1 on a face vertex: the sphere stays off the non-co-smooth faces.
  const Domain d = box_domain({0, 0, 0}, {1, 1, 1});
  Refiner r(d, CaseConfig{});
  r.run();
  const auto snap = r.snapshot();
  std::size_t face_vertices = 0, violations = 0;
  for (std::size_t i = 0; i < snap->surface.vertices.size(); ++i) {
    const Vec3 p = snap->surface.vertices[i];
    int on = -1, boundary = 0;
    for (int a = 0; a < 3; ++a)
      if (p[a] == 0 || p[a] == 1) {
        on = a;
        ++boundary;
      }
    if (boundary != 1) continue;  // on an edge or corner
    ++face_vertices;
    // Distance to the other five faces = distance to the nearest face plane
    // other than its own (the cube is convex).
    double dmin = 1e9;
    for (int a = 0; a < 3; ++a) {
      if (a == on) continue;
      dmin = std::min({dmin, p[a], 1 - p[a]});
    }
    if (snap->surface.radius[i] > dmin * (1 + 1e-12)) ++violations;
  }
  EXPECT_GT(face_vertices, 10u);
  EXPECT_EQ(violations, 0u);
}

TEST(RefineApi, DeterministicWhateverTheThreadCount) {
  const Domain d = city_domain();
  CaseConfig c1, c2;
  c1.threads = 1;
  c2.threads = 2;
  Refiner a(d, c1), b(d, c2);
  for (int k = 0; k < 6; ++k) {
    a.step();
    b.step();
  }
  expect_identical_states(a, b);
}

TEST(RefineApi, TerminatesWithIterationLimitAndListsRegions) {
  const Domain d = city_domain();
  CaseConfig cfg;
  cfg.limits.max_iterations = 2;
  Refiner r(d, cfg);
  int progress_calls = 0;
  r.run(-1, nullptr, [&](const IterationReport&) { ++progress_calls; });
  EXPECT_TRUE(r.finished());
  EXPECT_FALSE(r.converged());
  EXPECT_EQ(r.stop_reason(), "iteration limit");
  EXPECT_EQ(progress_calls, 2);
  const auto snap = r.snapshot();
  ASSERT_FALSE(snap->non_converging.empty());
  std::size_t total = 0;
  for (const auto& reg : snap->non_converging) {
    total += reg.triangles;
    EXPECT_TRUE(is_finite(reg.center));
    EXPECT_LT(reg.patch, snap->surface.patch_names.size());
  }
  EXPECT_EQ(total, snap->uncovered_triangles.size());
  // Only valid triangles get seed pairs, and the verifier agrees with them.
  EXPECT_EQ(snap->seed_pairs.size() + snap->uncovered_triangles.size(),
            snap->surface.triangles.size());
  const Verdict v = verify_brute_force(*snap);
  EXPECT_EQ(v.missing_pairs, snap->uncovered_triangles.size());
  EXPECT_EQ(v.non_finite, 0u);
}

TEST(RefineApi, CancelThrowsAndSnapshotSurvivesTheRefiner) {
  const Domain d = box_domain({0, 0, 0}, {1, 1, 1});
  std::shared_ptr<const RefinementSnapshot> keep;
  {
    Refiner r(d, CaseConfig{});
    r.step();
    keep = r.snapshot();
    std::atomic<bool> cancel{true};
    EXPECT_THROW(r.run(-1, &cancel), Cancelled);
  }
  ASSERT_TRUE(keep);
  EXPECT_FALSE(keep->surface.triangles.empty());  // self-contained copy
}

TEST(RefineApi, AbsurdParametersAreCaseErrors) {
  const Domain d = box_domain({0, 0, 0}, {1, 1, 1});
  CaseConfig c;
  c.lipschitz = 1.5;
  EXPECT_THROW(Refiner(d, c), CaseError);
  c = CaseConfig{};
  c.deep_coverage_alpha = 0;
  EXPECT_THROW(Refiner(d, c), CaseError);
  c = CaseConfig{};
  c.patch_defaults.max_triangle_area = -1;
  EXPECT_THROW(Refiner(d, c), CaseError);
  c = CaseConfig{};
  c.patch_defaults.sharp_angle_deg = NAN;
  EXPECT_THROW(Refiner(d, c), CaseError);
}

TEST(RefineRobustness, NeedleTrianglesStayFiniteAndTerminate) {
  // A unit box whose top is a fan from (0,0,1) with needle triangles (apex
  // angles down to 1e-6 rad) next to the edge x = 1: the kernels see
  // near-degenerate triplets, nothing may become NaN or infinite, and the
  // run must end (converged or stopped by a limit).
  SoupBuilder b;
  const Vec3 up{0, 0, 1};
  const std::vector<double> ys = {0, 1e-6, 2e-6, 1e-3, 0.5, 1};
  for (std::size_t k = 0; k + 1 < ys.size(); ++k)
    b.tri({0, 0, 1}, {1, ys[k], 1}, {1, ys[k + 1], 1}, up, "Top");
  b.tri({0, 0, 1}, {1, 1, 1}, {0, 1, 1}, up, "Top");
  // The side x = 1 must share the top's vertices on its upper edge.
  for (std::size_t k = 0; k + 1 < ys.size(); ++k)
    b.tri({1, ys[k], 0}, {1, ys[k + 1], 0}, {1, ys[k + 1], 1}, {1, 0, 0}, "Box");
  for (std::size_t k = 0; k + 1 < ys.size(); ++k)
    b.tri({1, ys[k], 0}, {1, ys[k + 1], 1}, {1, ys[k], 1}, {1, 0, 0}, "Box");
  // Bottom as a matching fan, other three sides as quads.
  for (std::size_t k = 0; k + 1 < ys.size(); ++k)
    b.tri({0, 0, 0}, {1, ys[k], 0}, {1, ys[k + 1], 0}, -up, "Box");
  b.tri({0, 0, 0}, {1, 1, 0}, {0, 1, 0}, -up, "Box");
  b.quad({0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}, {-1, 0, 0}, "Box");
  b.quad({0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}, {0, -1, 0}, "Box");
  b.quad({0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}, {0, 1, 0}, "Box");
  const Domain d = b.domain();
  CaseConfig cfg;
  cfg.limits.max_iterations = 10;
  Refiner r(d, cfg);
  r.run();
  EXPECT_TRUE(r.finished());
  const auto snap = r.snapshot();
  const Verdict v = verify_brute_force(*snap);
  EXPECT_EQ(v.non_finite, 0u);
  EXPECT_EQ(v.covered, 0u);  // a seed pair handed out is never covered
  EXPECT_EQ(v.bad_seed_position, 0u);
  EXPECT_EQ(v.missing_pairs, snap->uncovered_triangles.size());
  EXPECT_LE(max_distance_to_input(*snap, d), 1e-9 * d.bbox.diagonal());
  if (std::getenv("REFINE_VERBOSE"))
    std::printf("needles: %s after %zu iterations, %zu triangles, %zu uncovered\n",
                r.stop_reason().c_str(), r.history().size(), snap->surface.triangles.size(),
                snap->uncovered_triangles.size());
}

TEST(RefineApi, SnapshotReadableWhileTheNextStepRuns) {
  // The GUI reads a snapshot on the UI thread while the worker steps: the
  // snapshot is an immutable copy, so what it holds does not change.
  const Domain d = city_domain();
  Refiner r(d, CaseConfig{});
  r.step();
  const auto snap = r.snapshot();
  const std::vector<Vec3> before = snap->surface.vertices;
  std::thread worker([&] {
    for (int k = 0; k < 3; ++k) r.step();
  });
  double sum = 0;
  for (int k = 0; k < 50; ++k) {
    for (const Vec3& p : snap->surface.vertices) sum += p.x;
    sum += static_cast<double>(
        r.snapshot()->surface.triangles.size());  // the latest, taken under a lock
  }
  worker.join();
  EXPECT_TRUE(std::isfinite(sum));
  EXPECT_EQ(snap->surface.vertices, before);
  EXPECT_GT(r.snapshot()->surface.triangles.size(), snap->surface.triangles.size());
  EXPECT_EQ(r.history().size(), 4u);
}
