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
#include "tests/unit/voronoi_foam.h"
#include "tests/unit/voronoi_mesh_checks.h"

namespace urbanvoro {
namespace {

RefinedSurface perturbed_icosphere(int subdivisions, double jitter, std::uint64_t seed) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> v = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<std::uint32_t, 3>> f = {
      {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (auto& p : v) p = normalized(p);
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back(normalized(v[a] + v[b]));
      return mid[key] = static_cast<std::uint32_t>(v.size() - 1);
    };
    std::vector<std::array<std::uint32_t, 3>> g;
    for (auto [a, b, c] : f) {
      const auto ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      g.push_back({a, ab, ca});
      g.push_back({b, bc, ab});
      g.push_back({c, ca, bc});
      g.push_back({ab, bc, ca});
    }
    f = g;
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  for (auto& p : v) p = normalized(p + Vec3{u(rng), u(rng), u(rng)});
  RefinedSurface s;
  s.vertices = v;
  s.patch_names = {"Terrain", "Top"};
  for (auto tri : f) {
    const Vec3 n = cross(v[tri[1]] - v[tri[0]], v[tri[2]] - v[tri[0]]);
    if (dot(n, v[tri[0]]) < 0) std::swap(tri[1], tri[2]);  // normals out of the fluid
    s.triangles.push_back(tri);
    const Vec3 c = (v[tri[0]] + v[tri[1]] + v[tri[2]]) / 3.0;
    s.triangle_patch.push_back(c.z < 0 ? 0 : 1);
  }
  return s;
}

Vec3 normal_of(const RefinedSurface& s, std::size_t t) {
  const auto& tri = s.triangles[t];
  return normalized(
      cross(s.vertices[tri[1]] - s.vertices[tri[0]], s.vertices[tri[2]] - s.vertices[tri[0]]));
}

// The two points on all three spheres (thesis appendix A); false if the
// triplet does not meet.
bool seed_pair(const RefinedSurface& s, std::size_t t, SeedPair& out) {
  const auto& tri = s.triangles[t];
  const Vec3 p0 = s.vertices[tri[0]], e1 = s.vertices[tri[1]] - p0, e2 = s.vertices[tri[2]] - p0;
  const double r0 = s.radius[tri[0]], r1 = s.radius[tri[1]], r2 = s.radius[tri[2]];
  // y·e_j = (|e_j|² + r0² − r_j²)/2 with y = α e1 + β e2.
  const double b1 = 0.5 * (dot(e1, e1) + r0 * r0 - r1 * r1),
               b2 = 0.5 * (dot(e2, e2) + r0 * r0 - r2 * r2);
  const double g11 = dot(e1, e1), g12 = dot(e1, e2), g22 = dot(e2, e2), det = g11 * g22 - g12 * g12;
  const double alpha = (b1 * g22 - b2 * g12) / det, beta = (g11 * b2 - g12 * b1) / det;
  const Vec3 y = alpha * e1 + beta * e2;
  const double h2 = r0 * r0 - dot(y, y);
  if (h2 <= 0) return false;
  const Vec3 n = normal_of(s, t);
  out.inside = p0 + y - std::sqrt(h2) * n;
  out.outside = p0 + y + std::sqrt(h2) * n;
  out.triangle = static_cast<std::uint32_t>(t);
  return true;
}

double max_circumradius(const RefinedSurface& s) {
  double m = 0;
  for (const auto& tri : s.triangles) {
    const Vec3 a = s.vertices[tri[0]], b = s.vertices[tri[1]], c = s.vertices[tri[2]];
    const double la = distance(b, c), lb = distance(a, c), lc = distance(a, b);
    m = std::max(m, la * lb * lc / (2.0 * length(cross(b - a, c - a))));
  }
  return m;
}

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
      if (line.find("***") != std::string::npos)
        EXPECT_NE(line.find("skew"), std::string::npos) << line;
    for (const char* ok : {"Upper triangular ordering OK", "Max cell openness", "Face pyramids OK",
                           "Cell volumes OK", "Boundary openness"})
      EXPECT_NE(cm.log.find(ok), std::string::npos) << ok << "\n" << cm.log;
  }
}

INSTANTIATE_TEST_SUITE_P(RandomRadii, VoronoiCovered, ::testing::Values(5, 6, 7));

}  // namespace
}  // namespace urbanvoro
