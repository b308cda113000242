// The Voronoi dual on its own (no refinement): random sites, a lattice, and
// the errors for sites that cannot give a bounded mesh.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "core/util/errors.h"
#include "core/voronoi/build_voronoi.h"
#include "tests/unit/voronoi_mesh_checks.h"

namespace urbanvoro {
namespace {

bool in_box(const Vec3& p, double lo, double hi) {
  return p.x > lo && p.x < hi && p.y > lo && p.y < hi && p.z > lo && p.z < hi;
}

// Random sites in the unit cube; the inside region is a smaller box and each
// outside site names the patch of the box side it is nearest to.
DualSites random_box_sites(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  DualSites s;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 p{u(rng), u(rng), u(rng)};
    s.points.push_back(p);
    s.inside.push_back(in_box(p, 0.25, 0.75));
    s.triangle.push_back(-1);
    const Vec3 d = p - Vec3{0.5, 0.5, 0.5};
    const int axis = std::fabs(d.x) >= std::fabs(d.y) && std::fabs(d.x) >= std::fabs(d.z) ? 0
                     : std::fabs(d.y) >= std::fabs(d.z)                                   ? 1
                                                                                          : 2;
    s.patch.push_back(static_cast<std::uint32_t>(2 * axis + (d[axis] > 0)));
  }
  return s;
}

const std::vector<std::string> kBoxPatches = {"Side_1", "Side_2",  "Front",
                                              "Back",   "Terrain", "Top"};

TEST(VoronoiDual, RandomSitesGiveClosedValidCells) {
  const DualSites s = random_box_sites(6000, 7);
  VoronoiStats st;
  const PolyMesh m = build_voronoi_dual(s, kBoxPatches, nullptr, {}, &st);
  std::size_t inside = 0;
  for (auto i : s.inside) inside += i;
  EXPECT_EQ(m.cell_count, inside);
  EXPECT_GT(m.cell_count, 500u);
  EXPECT_TRUE(test::valid_polymesh(m));
  EXPECT_EQ(st.short_edges, 0u);
  EXPECT_EQ(st.tiny_faces, 0u);
  EXPECT_EQ(st.pinched_faces, 0u);
  ASSERT_EQ(m.patches.size(), 6u);
  EXPECT_EQ(m.patches[4].name, "Terrain");
  EXPECT_EQ(m.patches[4].type, "wall");
  EXPECT_EQ(m.patches[5].type, "patch");
  // Each side of the inner box is bounded by outside sites of its own patch.
  const std::size_t nb = m.face_count() - m.internal_face_count();
  for (const auto& p : m.patches) EXPECT_GT(p.size, nb / 10) << p.name;
  // The union of cells is the Voronoi region of the inside sites: a site
  // position is inside it, and every boundary face separates an inside from
  // an outside site, so the volume lies near the inner box's 0.125.
  const auto vols = test::divergence_volumes(m);
  double total = 0;
  for (double v : vols) total += v;
  EXPECT_NEAR(total, 0.125, 0.02);
}

// 24000 sites: above the parallel-insertion size threshold, so two threads
// with parallel_insertion_threads = 2 use CGAL's Parallel_tag triangulation,
// whose tets are stored in a run-dependent order; the mesh must not show it,
// nor the sequential insertion with a parallel dual (the default on two).
TEST(VoronoiDual, DeterministicAndThreadIndependent) {
  const DualSites s = random_box_sites(24000, 11);
  VoronoiOptions one, two, two_sequential;
  one.threads = 1;
  two.threads = 2;
  two.parallel_insertion_threads = 2;
  two_sequential.threads = 2;
  const PolyMesh a = build_voronoi_dual(s, kBoxPatches, nullptr, one);
  const PolyMesh b = build_voronoi_dual(s, kBoxPatches, nullptr, two);
  const PolyMesh c = build_voronoi_dual(s, kBoxPatches, nullptr, two);
  const PolyMesh d = build_voronoi_dual(s, kBoxPatches, nullptr, two_sequential);
  EXPECT_TRUE(test::identical_polymesh(a, b));
  EXPECT_TRUE(test::identical_polymesh(b, c));
  EXPECT_TRUE(test::identical_polymesh(a, d));
}

// The degenerate case: a lattice, where every Voronoi vertex merges 8
// cospherical sites (whose tets CGAL picks by its symbolic perturbation).
TEST(VoronoiDual, LatticeIsThreadIndependent) {
  const int n = 28;  // 21952 sites
  DualSites s;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        s.points.push_back({0.1 * i, 0.1 * j, 0.1 * k});
        s.inside.push_back(i > 0 && j > 0 && k > 0 && i < n - 1 && j < n - 1 && k < n - 1);
        s.triangle.push_back(-1);
        s.patch.push_back(0);
      }
  VoronoiOptions one, two;
  one.threads = 1;
  two.threads = 2;
  two.parallel_insertion_threads = 2;
  const PolyMesh a = build_voronoi_dual(s, {"walls"}, nullptr, one);
  const PolyMesh b = build_voronoi_dual(s, {"walls"}, nullptr, two);
  EXPECT_TRUE(test::identical_polymesh(a, b));
  EXPECT_EQ(a.points.size(), 27u * 27u * 27u);
}

// A kept triangulation updated by insertion and removal gives the mesh of a
// fresh build of the new sites, whatever kind (sequential, parallel) made it.
TEST(VoronoiDual, KeptTriangulationEqualsFreshBuild) {
  DualSites s = random_box_sites(24000, 12);
  for (int threads : {1, 2}) {
    VoronoiOptions o;
    o.threads = threads;
    o.parallel_insertion_threads = 2;
    VoronoiTriangulation kept;
    VoronoiStats st;
    const PolyMesh first = build_voronoi_dual(s, kBoxPatches, nullptr, kept, o, &st);
    EXPECT_FALSE(st.reused_triangulation);
    EXPECT_TRUE(test::identical_polymesh(first, build_voronoi_dual(s, kBoxPatches, nullptr, o)));
    // Remove some inside sites, move one, add new ones (at the end, as the
    // skewness repair does): indices of all later sites shift.
    DualSites t;
    std::size_t removed = 1;  // the moved site
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0.3, 0.7);
    for (std::size_t i = 0; i < s.points.size(); ++i) {
      if (s.inside[i] && i % 97 == 0) {
        ++removed;
        continue;
      }
      t.points.push_back(i == 501 ? Vec3{0.5, 0.5, 0.5} : s.points[i]);
      t.inside.push_back(s.inside[i]);
      t.triangle.push_back(-1);
      t.patch.push_back(s.patch[i]);
    }
    for (int i = 0; i < 40; ++i) {
      t.points.push_back({u(rng), u(rng), u(rng)});
      t.inside.push_back(1);
      t.triangle.push_back(-1);
      t.patch.push_back(0);
    }
    const PolyMesh again = build_voronoi_dual(t, kBoxPatches, nullptr, kept, o, &st);
    EXPECT_TRUE(st.reused_triangulation);
    EXPECT_EQ(st.inserted_sites, 41u);
    EXPECT_EQ(st.removed_sites, removed);
    EXPECT_GT(removed, 10u);
    EXPECT_FALSE(kept.empty());
    VoronoiOptions other;
    other.threads = 3 - threads;
    other.parallel_insertion_threads = 2;
    EXPECT_TRUE(test::identical_polymesh(again, build_voronoi_dual(t, kBoxPatches, nullptr, other)))
        << threads << " threads";
  }
}

// A duplicate among the new sites is the same error on a kept triangulation,
// and the triangulation is not reused afterwards.
TEST(VoronoiDual, KeptTriangulationRejectsDuplicates) {
  DualSites s = random_box_sites(3000, 13);
  VoronoiTriangulation kept;
  build_voronoi_dual(s, kBoxPatches, nullptr, kept);
  s.points.push_back(s.points[100]);
  s.inside.push_back(1);
  s.triangle.push_back(-1);
  s.patch.push_back(0);
  EXPECT_THROW(build_voronoi_dual(s, kBoxPatches, nullptr, kept), VoronoiError);
  EXPECT_TRUE(kept.empty());
}

// A lattice with a non-dyadic spacing: every interior Voronoi vertex is the
// common circumcentre of 8 cospherical sites, which must merge exactly so
// every face is a quadrilateral and every cell a cube.
TEST(VoronoiDual, LatticeGivesHexahedra) {
  const int n = 9;
  const double h = 0.1, x0 = 0.3;
  DualSites s;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        s.points.push_back({x0 + i * h, x0 + j * h, x0 + k * h});
        const bool in = i > 0 && j > 0 && k > 0 && i < n - 1 && j < n - 1 && k < n - 1;
        s.inside.push_back(in);
        s.triangle.push_back(-1);
        s.patch.push_back(0);
      }
  VoronoiStats st;
  const PolyMesh m = build_voronoi_dual(s, {"walls"}, nullptr, {}, &st);
  EXPECT_EQ(m.cell_count, 7u * 7u * 7u);
  EXPECT_TRUE(test::valid_polymesh(m));
  EXPECT_GT(st.cospherical_merges, 0u);
  for (std::size_t f = 0; f < m.face_count(); ++f) ASSERT_EQ(m.face_size(f), 4u) << "face " << f;
  EXPECT_EQ(m.internal_face_count(), 3u * 6u * 7u * 7u);
  EXPECT_EQ(m.face_count() - m.internal_face_count(), 6u * 7u * 7u);
  EXPECT_EQ(m.points.size(), 8u * 8u * 8u);
  for (double v : test::divergence_volumes(m)) ASSERT_NEAR(v, h * h * h, 1e-12);
  EXPECT_EQ(st.short_edges + st.tiny_faces + st.pinched_faces, 0u);
}

// Every axis-aligned box's eight corners lie exactly on one sphere, whatever
// the doubles, so an irregular grid far from the origin is exactly
// cospherical everywhere while its translated coordinates carry rounding:
// the floating-point filter in front of rule (b) must leave every such pair
// to the exact test (a wrong "off the sphere" splits a hexahedron's vertex
// and gives faces of more than four points).
TEST(VoronoiDual, IrregularGridFarFromOriginGivesHexahedra) {
  const int n = 8;
  std::vector<double> x(n), y(n), z(n);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> step(0.05, 0.2);
  x[0] = 84123.37;
  y[0] = -4410.913;
  z[0] = 12.0000001;
  for (int i = 1; i < n; ++i) {
    x[i] = x[i - 1] + step(rng);
    y[i] = y[i - 1] + step(rng);
    z[i] = z[i - 1] + step(rng);
  }
  DualSites s;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        s.points.push_back({x[i], y[j], z[k]});
        s.inside.push_back(i > 0 && j > 0 && k > 0 && i < n - 1 && j < n - 1 && k < n - 1);
        s.triangle.push_back(-1);
        s.patch.push_back(0);
      }
  VoronoiStats st;
  const PolyMesh m = build_voronoi_dual(s, {"walls"}, nullptr, {}, &st);
  EXPECT_EQ(m.cell_count, 6u * 6u * 6u);
  EXPECT_TRUE(test::valid_polymesh(m));
  for (std::size_t f = 0; f < m.face_count(); ++f) ASSERT_EQ(m.face_size(f), 4u) << "face " << f;
  EXPECT_EQ(m.points.size(), 7u * 7u * 7u);
}

TEST(VoronoiDual, InsideSiteOnHullIsAnError) {
  DualSites s = random_box_sites(500, 3);
  s.inside[0] = 1;  // far beyond the others: a hull vertex
  s.points[0] = {-1, -1, -1};
  try {
    build_voronoi_dual(s, kBoxPatches, nullptr);
    FAIL() << "expected VoronoiError";
  } catch (const VoronoiError& e) {
    EXPECT_NE(std::string(e.what()).find("convex hull"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("site 0"), std::string::npos) << e.what();
  }
}

TEST(VoronoiDual, DuplicateSiteIsAnError) {
  DualSites s = random_box_sites(500, 4);
  s.points[10] = s.points[20];
  EXPECT_THROW(build_voronoi_dual(s, kBoxPatches, nullptr), VoronoiError);
}

TEST(VoronoiDual, PatchOverridesRenameRetypeAndMerge) {
  const DualSites s = random_box_sites(3000, 5);
  VoronoiOptions o;
  o.patch_overrides["Side_1"] = {"symmetry", "Sides"};
  o.patch_overrides["Side_2"] = {"", "Sides"};
  o.patch_overrides["Top"] = {"wall", ""};
  const PolyMesh m = build_voronoi_dual(s, kBoxPatches, nullptr, o);
  ASSERT_EQ(m.patches.size(), 5u);
  EXPECT_EQ(m.patches[0].name, "Sides");
  EXPECT_EQ(m.patches[0].type, "symmetry");
  EXPECT_EQ(m.patches[4].name, "Top");
  EXPECT_EQ(m.patches[4].type, "wall");
  EXPECT_TRUE(test::valid_polymesh(m));
}

TEST(VoronoiDual, ReportsProgressAndCanBeCancelled) {
  const DualSites s = random_box_sites(3000, 9);
  std::vector<double> seen;
  build_voronoi_dual(s, kBoxPatches, nullptr, {}, nullptr, [&](double f) { seen.push_back(f); });
  ASSERT_GE(seen.size(), 3u);
  EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
  EXPECT_EQ(seen.back(), 1.0);
  EXPECT_THROW(build_voronoi_dual(s, kBoxPatches, nullptr, {}, nullptr,
                                  [](double f) {
                                    if (f > 0.6) throw Cancelled();
                                  }),
               Cancelled);
}

TEST(VoronoiDual, DefaultPatchTypesFollowCity4CFDNames) {
  EXPECT_EQ(default_patch_type("Terrain"), "wall");
  EXPECT_EQ(default_patch_type("Buildings"), "wall");
  EXPECT_EQ(default_patch_type("Buildings_2"), "wall");
  EXPECT_EQ(default_patch_type("Water"), "wall");
  EXPECT_EQ(default_patch_type("Vegetation"), "wall");
  EXPECT_EQ(default_patch_type("Front"), "patch");
  EXPECT_EQ(default_patch_type("Side_1"), "patch");
  EXPECT_EQ(default_patch_type("Top"), "patch");
}

}  // namespace
}  // namespace urbanvoro
