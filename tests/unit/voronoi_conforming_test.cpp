// A hand-made conforming configuration, independent of the refinement: a
// perturbed icosphere (a convex polyhedron inscribed in the unit sphere, no
// four vertices cocircular) with equal radii r, max circumradius < r < 1.
// Each triplet then meets in two points, and for a seed s = λ·n_t (λ > 0) and
// any vertex q off t's plane |s − q|² − |s − p|² = 2λ·n_t·(p − q) > 0, so no
// seed lies inside another sphere: the boundary faces must be the triangles.
#include <gtest/gtest.h>

#include <random>
#include <sstream>

#include "core/quality/quality.h"
#include "core/voronoi/build_voronoi.h"
#include "tests/unit/voronoi_fixtures.h"
#include "tests/unit/voronoi_foam.h"
#include "tests/unit/voronoi_mesh_checks.h"

namespace urbanvoro {
namespace {

using test::max_circumradius;
using test::normal_of;
using test::perturbed_icosphere;
using test::seed_pair;

// Sites: every seed pair, plus a small lattice near the centre that lies
// outside every sphere (|x| < 1 − r ⇒ |x − p_v| > r).
Sites conforming_sites(const RefinedSurface& s, double r) {
  Sites sites;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    SeedPair p;
    EXPECT_TRUE(seed_pair(s, t, p)) << "triangle " << t;
    sites.seed_pairs.push_back(p);
  }
  const double h = 0.12, lim = 0.95 * (1.0 - r);
  for (double x = -lim; x <= lim; x += h)
    for (double y = -lim; y <= lim; y += h)
      for (double z = -lim; z <= lim; z += h)
        if (length(Vec3{x, y, z}) < lim) sites.interior.push_back({x + 1e-3, y, z});
  return sites;
}

class VoronoiConforming : public ::testing::Test {
 protected:
  void SetUp() override {
    surface = perturbed_icosphere(3, 0.01, 42);
    // Strictly convex: every vertex strictly behind every other face.
    for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
      const Vec3 n = normal_of(surface, t), p = surface.vertices[surface.triangles[t][0]];
      for (std::size_t v = 0; v < surface.vertices.size(); ++v) {
        const auto& tri = surface.triangles[t];
        if (v == tri[0] || v == tri[1] || v == tri[2]) continue;
        ASSERT_LT(dot(n, surface.vertices[v] - p), -1e-6) << "not strictly convex at " << t;
      }
    }
    r = 0.5 * (max_circumradius(surface) + 0.45);
    surface.radius.assign(surface.vertices.size(), r);
  }
  RefinedSurface surface;
  double r = 0;
};

TEST_F(VoronoiConforming, BoundaryFacesAreTheSurfaceTriangles) {
  const Sites sites = conforming_sites(surface, r);
  ASSERT_GT(sites.interior.size(), 20u);
  VoronoiStats st;
  const PolyMesh m = build_voronoi(surface, sites, {}, &st);
  EXPECT_TRUE(test::valid_polymesh(m));
  EXPECT_EQ(m.cell_count, sites.seed_pairs.size() + sites.interior.size());
  EXPECT_EQ(st.foreign_boundary_faces, 0u);
  EXPECT_GT(st.vanished_foreign_faces, 0u);  // the other inside–outside edges exist and collapse
  EXPECT_EQ(st.snap_conflicts + st.pinched_faces + st.short_edges + st.tiny_faces, 0u);
  EXPECT_GT(st.snapped_to_surface_vertex, 0u);

  // Every boundary face is exactly one triangle (same vertices, same
  // orientation), with that triangle's patch.
  const std::size_t ni = m.internal_face_count();
  ASSERT_EQ(m.face_count() - ni, surface.triangles.size());
  std::map<std::array<double, 9>, std::uint32_t> tri_key;  // rotation-normalised coordinates
  auto key_of = [](std::array<Vec3, 3> p) {
    int s = 0;
    for (int i = 1; i < 3; ++i)
      if (std::make_tuple(p[i].x, p[i].y, p[i].z) < std::make_tuple(p[s].x, p[s].y, p[s].z)) s = i;
    std::array<double, 9> k;
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 3; ++c) k[3 * i + c] = p[(s + i) % 3][c];
    return k;
  };
  for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
    const auto& tri = surface.triangles[t];
    tri_key[key_of({surface.vertices[tri[0]], surface.vertices[tri[1]],
                    surface.vertices[tri[2]]})] = static_cast<std::uint32_t>(t);
  }
  std::size_t matched = 0;
  for (std::size_t pi = 0; pi < m.patches.size(); ++pi) {
    const auto& p = m.patches[pi];
    for (std::size_t f = p.start; f < p.start + p.size; ++f) {
      ASSERT_EQ(m.face_size(f), 3u) << "boundary face " << f;
      const auto l = test::face_loop(m, f);
      auto it = tri_key.find(key_of({m.points[l[0]], m.points[l[1]], m.points[l[2]]}));
      ASSERT_NE(it, tri_key.end()) << "boundary face " << f << " is not a surface triangle";
      EXPECT_EQ(surface.patch_names[surface.triangle_patch[it->second]], p.name);
      ++matched;
    }
  }
  EXPECT_EQ(matched, surface.triangles.size());

  const ConformityReport c = measure_conformity(m, surface);
  EXPECT_LT(c.volume_relative_error, 1e-9) << c.mesh_volume << " vs " << c.surface_volume;
  for (const auto& [name, e] : c.patch_area_relative_error) EXPECT_LT(e, 1e-9) << name;
  EXPECT_EQ(c.patch_area_relative_error.size(), 2u);
  EXPECT_LT(c.hausdorff_relative, 1e-12);

  const std::filesystem::path dir =
      std::filesystem::path(URBANVORO_BIN_DIR).parent_path() / "tests" / "voronoi_conforming_case";
  test::write_test_case(m, dir);
  const test::CheckMeshResult cm = test::run_check_mesh(dir);
  if (cm.ran) {
    EXPECT_TRUE(cm.ok) << cm.log;
    EXPECT_NEAR(cm.total_volume, c.surface_volume, 1e-5 * c.surface_volume);
  }
}

// Unequal radii break the covering argument: some seeds fall inside other
// spheres. The mesh must still be valid and closed, and say how many
// boundary faces do not come from a seed pair.
class VoronoiCovered : public VoronoiConforming, public ::testing::WithParamInterface<int> {};

TEST_P(VoronoiCovered, CoveredSeedsStillGiveAValidMeshAndAreCounted) {
  std::mt19937_64 rng(GetParam());
  std::uniform_real_distribution<double> u(1.02 * max_circumradius(surface), 0.7);
  for (double& x : surface.radius) x = u(rng);
  Sites sites;
  for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
    SeedPair p;
    if (seed_pair(surface, t, p)) sites.seed_pairs.push_back(p);
  }
  for (double x = -0.2; x <= 0.2; x += 0.1)
    for (double y = -0.2; y <= 0.2; y += 0.1) sites.interior.push_back({x + 1e-3, y, 0.01});
  VoronoiStats st;
  const PolyMesh m = build_voronoi(surface, sites, {}, &st);
  EXPECT_TRUE(test::valid_polymesh(m));
  // Rounding must not leave near-coincident Voronoi vertices: the circle
  // rule (a') merges the tets that share an edge circle.
  EXPECT_EQ(st.short_edges + st.tiny_faces + st.pinched_faces + st.snap_conflicts, 0u);
  EXPECT_GT(st.circle_merges, 0u);
  EXPECT_GT(st.foreign_boundary_faces, 0u);
  const ConformityReport c = measure_conformity(m, surface);
  EXPECT_GT(c.hausdorff_relative, 1e-6);
  const std::filesystem::path dir = std::filesystem::path(URBANVORO_BIN_DIR).parent_path() /
                                    "tests" /
                                    ("voronoi_covered_case_" + std::to_string(GetParam()));
  test::write_test_case(m, dir);
  const test::CheckMeshResult cm = test::run_check_mesh(dir);
  // This deliberately poor configuration may have skewed faces; everything
  // else (topology, openness, volumes, pyramids) must pass.
  if (cm.ran) {
    std::istringstream lines(cm.log);
    for (std::string line; std::getline(lines, line);)
      if (line.find("***") != std::string::npos) {
        EXPECT_NE(line.find("skew"), std::string::npos) << line;
      }
    for (const char* ok : {"Upper triangular ordering OK", "Max cell openness", "Face pyramids OK",
                           "Cell volumes OK", "Boundary openness"})
      EXPECT_NE(cm.log.find(ok), std::string::npos) << ok << "\n" << cm.log;
  }
}

INSTANTIATE_TEST_SUITE_P(RandomRadii, VoronoiCovered, ::testing::Values(5, 6, 7));

}  // namespace
}  // namespace urbanvoro
