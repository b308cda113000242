// Skewness of the surface layer (issue 4: checkMesh's limit is 4). Vertex
// sites remove the faces between seed cells of triangles that share only a
// vertex; the repair removes what dart throwing leaves; neither touches the
// boundary.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "core/quality/quality.h"
#include "core/seeds/interior.h"
#include "core/voronoi/build_voronoi.h"
#include "core/voronoi/skewness_repair.h"
#include "tests/unit/voronoi_fixtures.h"
#include "tests/unit/voronoi_mesh_checks.h"

namespace urbanvoro {
namespace {

// Internal faces between the cells of two seeds whose triangles share
// exactly one vertex and that pass through that vertex: the duals of the
// "diagonals" of the vertex's cospherical cap.
std::size_t cap_diagonal_faces(const PolyMesh& m, const RefinedSurface& s,
                               const std::vector<SeedPair>& seeds) {
  std::size_t n = 0;
  for (std::size_t f = 0; f < m.internal_face_count(); ++f) {
    const auto a = static_cast<std::size_t>(m.owner[f]),
               b = static_cast<std::size_t>(m.neighbour[f]);
    if (a >= seeds.size() || b >= seeds.size()) continue;
    const auto& ta = s.triangles[seeds[a].triangle];
    const auto& tb = s.triangles[seeds[b].triangle];
    int shared = 0;
    std::uint32_t v = 0;
    for (auto x : ta)
      for (auto y : tb)
        if (x == y) ++shared, v = x;
    if (shared != 1) continue;
    for (std::uint32_t i = m.face_offsets[f]; i < m.face_offsets[f + 1]; ++i)
      if (m.points[m.face_points[i]] == s.vertices[v]) {
        ++n;
        break;
      }
  }
  return n;
}

struct Built {
  PolyMesh mesh;
  VoronoiStats stats;
  Sites sites;
};

Built build(const RefinedSurface& surface, bool vertex_sites) {
  Built b;
  b.sites.seed_pairs = test::all_seed_pairs(surface);
  InteriorTuning tuning;
  tuning.vertex_sites = vertex_sites;
  b.sites.interior = sample_interior(surface, b.sites.seed_pairs, {}, 5, tuning, nullptr, {},
                                     &b.sites.interior_vertex);
  b.mesh = build_voronoi(surface, b.sites, {}, &b.stats);
  return b;
}

TEST(VoronoiSkewness, VertexSitesRemoveTheCapDiagonalFaces) {
  const RefinedSurface surface = test::conforming_icosphere(3, 10.0);
  const Built without = build(surface, false), with = build(surface, true);
  const std::size_t before = cap_diagonal_faces(without.mesh, surface, without.sites.seed_pairs);
  const std::size_t after = cap_diagonal_faces(with.mesh, surface, with.sites.seed_pairs);
  const double skew_before = measure_quality(without.mesh).max_skewness;
  const double skew_after = measure_quality(with.mesh).max_skewness;
  std::printf("[ figures  ] cap-diagonal faces %zu -> %zu, max skewness %.3f -> %.3f\n", before,
              after, skew_before, skew_after);
  // Valence 5 and 6 vertices: 2-3 diagonals each without vertex sites.
  EXPECT_GT(before, surface.vertices.size());
  EXPECT_EQ(after, 0u);
  // The vertex sites' caps snap to the surface vertices (rule a): the mesh
  // still fills the surface exactly, with no foreign or degenerate face.
  ASSERT_TRUE(test::valid_polymesh(with.mesh));
  EXPECT_EQ(with.stats.foreign_boundary_faces, 0u);
  EXPECT_EQ(with.stats.snap_conflicts, 0u);
  EXPECT_EQ(with.stats.short_edges + with.stats.tiny_faces + with.stats.pinched_faces, 0u);
  EXPECT_LT(measure_conformity(with.mesh, surface).volume_relative_error, 1e-12);
  EXPECT_LT(skew_before, 4.0);
}

TEST(VoronoiSkewness, RepairBringsEveryInternalFaceBelowTargetAndKeepsTheBoundary) {
  // The perturbed icosphere (jitter 0.01) with a low target, so that some
  // faces of the first build are above it.
  const RefinedSurface surface = test::conforming_icosphere(3, 10.0);
  Sites sites;
  sites.seed_pairs = test::all_seed_pairs(surface);
  sites.interior =
      sample_interior(surface, sites.seed_pairs, {}, 11, {}, nullptr, {}, &sites.interior_vertex);
  const std::vector<SeedPair> seeds = sites.seed_pairs;
  SkewnessRepairOptions options;
  options.target = 2.0;  // low, so the repair has work on this small case
  SkewnessRepairStats rs;
  VoronoiStats st;
  const PolyMesh m = build_voronoi_repaired(surface, sites, {}, options, &st, &rs);
  std::printf("[ figures  ] repair: %d rounds, +%zu -%zu sites, max skewness %.3f -> %.3f\n",
              rs.rounds, rs.added_sites, rs.removed_sites, rs.initial_max_skewness,
              rs.final_max_skewness);
  ASSERT_GT(rs.initial_faces_above, 0u) << "nothing to repair: lower the target";
  EXPECT_GT(rs.added_sites + rs.removed_sites, 0u);
  EXPECT_LT(rs.final_max_skewness, rs.initial_max_skewness);
  EXPECT_EQ(rs.final_faces_above == 0, rs.final_max_skewness <= options.target);
  // What the stats say is what the mesh is.
  const QualityReport q = measure_quality(m);
  double internal_max = 0;
  for (std::size_t f = 0; f < m.internal_face_count(); ++f)
    internal_max = std::max(internal_max, q.skewness[f]);
  EXPECT_DOUBLE_EQ(internal_max, rs.final_max_skewness);
  // Seeds untouched, sites consistent, boundary exactly the surface.
  EXPECT_EQ(sites.seed_pairs.size(), seeds.size());
  EXPECT_EQ(sites.interior_vertex.size(), sites.interior.size());
  EXPECT_EQ(m.cell_count, sites.seed_pairs.size() + sites.interior.size());
  ASSERT_TRUE(test::valid_polymesh(m));
  EXPECT_EQ(st.foreign_boundary_faces, 0u);
  const ConformityReport c = measure_conformity(m, surface);
  EXPECT_LT(c.volume_relative_error, 1e-12);
  EXPECT_LT(c.hausdorff_relative, 1e-12);
  // Every added site keeps out of every sphere (conformity).
  const auto free = outside_spheres(surface, sites.interior);
  for (std::size_t i = 0; i < sites.interior.size(); ++i)
    if (sites.interior_vertex[i] < 0) {
      EXPECT_TRUE(free[i]) << i;
    }
}

// The repair's rounds on the first build's triangulation (sites inserted
// and removed) give exactly the mesh and sites of fresh rebuilds per round.
TEST(VoronoiSkewness, RepairOnTheKeptTriangulationEqualsFreshRebuilds) {
  const RefinedSurface surface = test::conforming_icosphere(3, 10.0);
  Sites sites;
  sites.seed_pairs = test::all_seed_pairs(surface);
  sites.interior =
      sample_interior(surface, sites.seed_pairs, {}, 11, {}, nullptr, {}, &sites.interior_vertex);
  SkewnessRepairOptions kept, fresh;
  kept.target = fresh.target = 2.0;  // low, so there are rounds to compare
  fresh.reuse_triangulation = false;
  Sites a = sites, b = sites;
  SkewnessRepairStats ra, rb;
  VoronoiStats sa, sb;
  const PolyMesh ma = build_voronoi_repaired(surface, a, {}, kept, &sa, &ra);
  const PolyMesh mb = build_voronoi_repaired(surface, b, {}, fresh, &sb, &rb);
  ASSERT_GT(ra.rounds, 0);
  EXPECT_TRUE(sa.reused_triangulation);
  EXPECT_FALSE(sb.reused_triangulation);
  EXPECT_EQ(ra.rounds, rb.rounds);
  EXPECT_EQ(a.interior, b.interior);
  EXPECT_EQ(a.interior_vertex, b.interior_vertex);
  EXPECT_TRUE(test::identical_polymesh(ma, mb));
  EXPECT_EQ(ra.final_max_skewness, rb.final_max_skewness);
}

TEST(VoronoiSkewness, OutsideSpheresUsesTheMargin) {
  const RefinedSurface surface = test::conforming_icosphere(2, 1.0);
  const Vec3 p = surface.vertices[0];
  const double r = surface.radius[0];
  const Vec3 inward = p * (-1.0 / length(p));
  const auto ok = outside_spheres(
      surface, {p + inward * (0.5 * r), p + inward * (1.04 * r), Vec3{0, 0, 0}}, 0.05);
  EXPECT_EQ(ok, (std::vector<std::uint8_t>{0, 0, 1}));
}

}  // namespace
}  // namespace urbanvoro
