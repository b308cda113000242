// Geometry kernels of the refinement: power centre, seed pairs (appendix A),
// near-degenerate triplets, spatial indices.
#include <gtest/gtest.h>

#include <random>

#include "core/refine/spatial.h"
#include "core/seeds/surface_seeds.h"

using namespace urbanvoro;

namespace {
double on_sphere_error(const Vec3& s, const Vec3& p, double r) {
  return std::fabs(distance(s, p) - r) / r;
}
}  // namespace

TEST(RefineKernels, EqualRadiiEquilateralSeedsLieOnAllThreeSpheres) {
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0.5, std::sqrt(3.0) / 2, 0};
  const double r = 0.8;  // circumradius 0.577
  const TripletIntersection x = intersect_triplet(a, r, b, r, c, r);
  ASSERT_TRUE(x.meets());
  EXPECT_NEAR(x.center.x, 0.5, 1e-15);
  EXPECT_NEAR(x.center.y, std::sqrt(3.0) / 6, 1e-15);
  EXPECT_NEAR(x.power, 1.0 / 3.0 - r * r, 1e-15);
  SeedPair sp;
  ASSERT_TRUE(triangle_seed_pair(a, r, b, r, c, r, sp));
  for (const Vec3& p : {a, b, c}) {
    EXPECT_LT(on_sphere_error(sp.inside, p, r), 1e-14);
    EXPECT_LT(on_sphere_error(sp.outside, p, r), 1e-14);
  }
  // Normal (a,b,c) is +z: the inside seed (fluid) is below, the outside above.
  EXPECT_LT(sp.inside.z, 0);
  EXPECT_GT(sp.outside.z, 0);
  EXPECT_NEAR(sp.outside.z, std::sqrt(r * r - 1.0 / 3.0), 1e-14);
}

TEST(RefineKernels, UnequalRadiiRandomTripletsAgreeWithDefinition) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  int met = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vec3 p0{U(rng), U(rng), U(rng)}, p1{U(rng), U(rng), U(rng)}, p2{U(rng), U(rng), U(rng)};
    const double r0 = 1 + 0.5 * U(rng), r1 = 1 + 0.5 * U(rng), r2 = 1 + 0.5 * U(rng);
    const TripletIntersection x = intersect_triplet(p0, r0, p1, r1, p2, r2);
    ASSERT_TRUE(x.valid);
    // Equal power to all three weighted points, centre in the plane.
    const double w0 = squared_distance(x.center, p0) - r0 * r0,
                 w1 = squared_distance(x.center, p1) - r1 * r1,
                 w2 = squared_distance(x.center, p2) - r2 * r2;
    const double tol = 1e-9 * (1 + std::fabs(x.power));
    EXPECT_NEAR(w0, x.power, tol);
    EXPECT_NEAR(w1, x.power, tol);
    EXPECT_NEAR(w2, x.power, tol);
    EXPECT_NEAR(dot(x.center - p0, x.normal), 0, 1e-9);
    SeedPair sp;
    if (triangle_seed_pair(p0, r0, p1, r1, p2, r2, sp, 0.0)) {
      ++met;
      for (auto [p, r] : {std::pair{p0, r0}, std::pair{p1, r1}, std::pair{p2, r2}}) {
        EXPECT_LT(on_sphere_error(sp.inside, p, r), 1e-8);
        EXPECT_LT(on_sphere_error(sp.outside, p, r), 1e-8);
      }
    }
  }
  EXPECT_GT(met, 500);
}

TEST(RefineKernels, FarFromOriginStaysAccurate) {
  // National-grid-like offset: computing relative to p0 keeps the precision.
  const Vec3 o{85000.123, 446000.456, 12.0};
  const Vec3 a = o + Vec3{0, 0, 0}, b = o + Vec3{0.01, 0, 0}, c = o + Vec3{0, 0.01, 0};
  const double r = 0.009;
  SeedPair sp;
  ASSERT_TRUE(triangle_seed_pair(a, r, b, r, c, r, sp));
  for (const Vec3& p : {a, b, c}) EXPECT_LT(on_sphere_error(sp.inside, p, r), 1e-7);
  EXPECT_NEAR(sp.outside.z - o.z, std::sqrt(r * r - 0.5 * 0.01 * 0.01), 1e-9);
}

TEST(RefineKernels, DegenerateTripletsGiveNoSeedsAndNoNaN) {
  SeedPair sp;
  sp.inside = {42, 42, 42};
  // Collinear centres.
  EXPECT_FALSE(triangle_seed_pair({0, 0, 0}, 1, {1, 0, 0}, 1, {2, 0, 0}, 1, sp));
  EXPECT_FALSE(intersect_triplet({0, 0, 0}, 1, {1, 0, 0}, 1, {2, 0, 0}, 1).valid);
  // Coincident points.
  EXPECT_FALSE(triangle_seed_pair({0, 0, 0}, 1, {0, 0, 0}, 1, {0, 1, 0}, 1, sp));
  // Non-finite input.
  EXPECT_FALSE(triangle_seed_pair({NAN, 0, 0}, 1, {1, 0, 0}, 1, {0, 1, 0}, 1, sp));
  EXPECT_FALSE(triangle_seed_pair({0, 0, 0}, INFINITY, {1, 0, 0}, 1, {0, 1, 0}, 1, sp));
  EXPECT_EQ(sp.inside, (Vec3{42, 42, 42}));  // untouched on failure
  // Spheres that do not reach each other.
  EXPECT_FALSE(triangle_seed_pair({0, 0, 0}, 0.1, {1, 0, 0}, 0.1, {0, 1, 0}, 0.1, sp));
  // Tangent triplet (π = 0 exactly): the margin rejects it.
  const double R = 1.0 / std::sqrt(3.0);
  EXPECT_FALSE(triangle_seed_pair({0, 0, 0}, R, {1, 0, 0}, R, {0.5, std::sqrt(3.0) / 2, 0}, R, sp));
}

TEST(RefineKernels, NearDegenerateThinTripletsAreFiniteOrRejected) {
  // Sliver triangles with apex heights down to 1e-15: the power centre runs
  // off to ~1/h; the result must be finite and, when accepted, correct.
  for (double h = 1e-2; h > 1e-16; h *= 0.1) {
    const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0.5, h, 0};
    const double r = 0.6;
    const TripletIntersection x = intersect_triplet(a, r, b, r, c, r);
    if (x.valid) {
      EXPECT_TRUE(std::isfinite(x.power));
      EXPECT_TRUE(is_finite(x.center));
    }
    SeedPair sp;
    if (triangle_seed_pair(a, r, b, r, c, r, sp)) {
      ASSERT_TRUE(is_finite(sp.inside));
      for (const Vec3& p : {a, b, c})
        EXPECT_LT(on_sphere_error(sp.inside, p, r), 1e-6) << "h=" << h;
    }
  }
  // Large radii on a thin triangle still meet (the circumcentre is far but the
  // spheres are larger): accepted and accurate.
  SeedPair sp;
  // (Circumradius ≈ 125: radius 100 does not meet, 200 does.)
  EXPECT_FALSE(triangle_seed_pair({0, 0, 0}, 100, {1, 0, 0}, 100, {0.5, 1e-3, 0}, 100, sp));
  ASSERT_TRUE(triangle_seed_pair({0, 0, 0}, 200, {1, 0, 0}, 200, {0.5, 1e-3, 0}, 200, sp));
  EXPECT_LT(on_sphere_error(sp.outside, {0.5, 1e-3, 0}, 200), 1e-9);
}

TEST(RefineKernels, PowerCriterionEqualsSeedCoverageOnAPlane) {
  // The fact the power flips rely on: for a coplanar q, the seeds of (a,b,c)
  // are inside sphere q exactly when |c − q|² − r_q² < π.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(0, 1);
  int agree = 0;
  for (int k = 0; k < 5000; ++k) {
    const Vec3 a{U(rng), U(rng), 0}, b{U(rng), U(rng), 0}, c{U(rng), U(rng), 0},
        q{U(rng), U(rng), 0};
    const double ra = 0.5 + U(rng), rb = 0.5 + U(rng), rc = 0.5 + U(rng), rq = 0.5 * U(rng);
    const TripletIntersection x = intersect_triplet(a, ra, b, rb, c, rc);
    SeedPair sp;
    if (!triangle_seed_pair(a, ra, b, rb, c, rc, sp, 0.0)) continue;
    const double power_q = squared_distance(x.center, q) - rq * rq;
    if (std::fabs(power_q - x.power) < 1e-9) continue;
    const bool covered = squared_distance(sp.inside, q) < rq * rq;
    EXPECT_EQ(covered, power_q < x.power);
    ++agree;
  }
  EXPECT_GT(agree, 1000);
}

TEST(RefineKernels, PointTreeQueriesMatchBruteForce) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<Vec3> pts(3000);
  std::vector<double> rad(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    pts[i] = {U(rng), U(rng), U(rng) * 0.1};
    rad[i] = 0.01 + 0.05 * U(rng);
  }
  refine::PointTree tree;
  tree.build(pts);
  tree.refit(rad);
  for (int k = 0; k < 200; ++k) {
    const Vec3 q{U(rng), U(rng), U(rng) * 0.1};
    // Spheres containing q.
    std::size_t expect = 0, got = 0;
    for (std::size_t j = 0; j < pts.size(); ++j)
      if (distance(pts[j], q) < rad[j]) ++expect;
    tree.for_each_sphere_near(q, 0.0, rad, [&](std::uint32_t, double) { ++got; });
    EXPECT_EQ(got, expect);
    // Nearest with a filter (odd indices only).
    double best = 1e9;
    for (std::size_t j = 1; j < pts.size(); j += 2)
      best = std::min(best, squared_distance(pts[j], q));
    const auto nn = tree.nearest(q, [](std::uint32_t j) { return j % 2 == 1; });
    EXPECT_EQ(nn.second, best);
    // Lipschitz envelope.
    const double L = 0.5;
    double env = 10;
    for (std::size_t j = 0; j < pts.size(); ++j)
      env = std::min(env, rad[j] + L * distance(pts[j], q));
    EXPECT_DOUBLE_EQ(tree.lipschitz_envelope(q, UINT32_MAX, L, rad, 10), env);
  }
}

TEST(RefineKernels, ClosestPointOnTriangleRegions) {
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0};
  const Vec3 f = refine::closest_point_on_triangle({0.2, 0.2, 5}, a, b, c);
  EXPECT_NEAR(f.x, 0.2, 1e-15);
  EXPECT_NEAR(f.y, 0.2, 1e-15);
  EXPECT_EQ(f.z, 0.0);
  EXPECT_EQ(refine::closest_point_on_triangle({-1, -1, 0}, a, b, c), a);
  EXPECT_EQ(refine::closest_point_on_triangle({2, -1, 0}, a, b, c), b);
  const Vec3 e = refine::closest_point_on_triangle({1, 1, 0}, a, b, c);
  EXPECT_NEAR(e.x, 0.5, 1e-15);
  EXPECT_NEAR(e.y, 0.5, 1e-15);
  // Degenerate (collinear) triangle: still the closest point of its edges.
  const Vec3 d = refine::closest_point_on_triangle({0.5, 1, 0}, a, b, {2, 0, 0});
  EXPECT_NEAR(d.x, 0.5, 1e-15);
  EXPECT_NEAR(d.y, 0.0, 1e-15);
}
