// Quality measures against known geometry and against OpenFOAM's checkMesh.
#include <gtest/gtest.h>

#include <random>

#include "core/quality/quality.h"
#include "core/voronoi/build_voronoi.h"
#include "export_test_meshes.h"
#include "tests/unit/voronoi_fixtures.h"
#include "tests/unit/voronoi_foam.h"
#include "tests/unit/voronoi_mesh_checks.h"

namespace urbanvoro {
namespace {

// An n^3 lattice of spacing h whose outer layer is outside, jittered by a
// quarter of the spacing.
DualSites lattice(int n, double h, bool jitter, std::uint64_t seed = 1) {
  return test::lattice_sites(0, n - 1, 1, n - 2, h, jitter ? 0.25 : 0.0, seed);
}

TEST(VoronoiQuality, UnitHexLatticeIsOrthogonalWithExactVolumes) {
  const PolyMesh m = build_voronoi_dual(lattice(8, 1.0, false), {"walls"}, nullptr);
  const MeshGeometry g = compute_geometry(m);
  for (std::size_t c = 0; c < m.cell_count; ++c) {
    ASSERT_NEAR(g.cell_volume[c], 1.0, 1e-12);
    ASSERT_LT(distance(g.cell_centre[c], m.cell_site[c]), 1e-12);
  }
  const QualityReport q = measure_quality(m, g);
  EXPECT_NEAR(q.max_non_orthogonality_deg, 0.0, 1e-6);
  EXPECT_NEAR(q.mean_non_orthogonality_deg, 0.0, 1e-6);
  EXPECT_NEAR(q.max_boundary_non_orthogonality_deg, 0.0, 1e-6);
  EXPECT_NEAR(q.max_skewness, 0.0, 1e-9);
  EXPECT_NEAR(q.min_cell_volume, 1.0, 1e-12);
  EXPECT_NEAR(q.max_cell_volume, 1.0, 1e-12);
  EXPECT_NEAR(q.total_volume, 216.0, 1e-9);
  EXPECT_NEAR(q.max_neighbour_volume_ratio, 1.0, 1e-12);
}

TEST(VoronoiQuality, VolumesMatchDivergenceTheoremOnJitteredLattice) {
  const PolyMesh m = build_voronoi_dual(lattice(12, 0.5, true), {"walls"}, nullptr);
  ASSERT_TRUE(test::valid_polymesh(m));
  const MeshGeometry g = compute_geometry(m);
  const auto div = test::divergence_volumes(m);
  for (std::size_t c = 0; c < m.cell_count; ++c)
    ASSERT_NEAR(g.cell_volume[c], div[c], 1e-12 * div[c]);
  const QualityReport q = measure_quality(m, g);
  EXPECT_GT(q.max_non_orthogonality_deg, 1.0);  // jitter makes faces non-orthogonal
  EXPECT_LT(q.max_non_orthogonality_deg, 90.0);
  EXPECT_GT(q.max_neighbour_volume_ratio, 1.0);
}

// The faces above a volume ratio of 4, by kind, on a 4 x 3 x 3 block whose
// columns are 6, 1, 6, 1 wide: the middle row's two cells (1,1,1), (2,1,1)
// are the only interior ones (no boundary face). Along that row the faces are
// surface 6 | interior 1 (surface larger), interior 1 | interior 6, interior
// 6 | surface 1 (interior larger); the other eight rows are all surface cells,
// 3 faces of ratio 6 each.
TEST(VoronoiQuality, FacesAboveRatio4AreCountedByKindAndTheWorstIsLocated) {
  PolyMesh m = test::hex_block(4, 3, 3);
  const double x_of[] = {0, 6, 7, 13, 14};
  for (Vec3& p : m.points) p.x = x_of[static_cast<int>(std::lround(p.x))];
  const QualityReport q = measure_quality(m);
  EXPECT_NEAR(q.max_neighbour_volume_ratio, 6.0, 1e-12);
  EXPECT_EQ(q.faces_above_neighbour_volume_ratio_4, 27u);
  EXPECT_EQ(q.faces_above_4_surface_surface, 24u);
  EXPECT_EQ(q.faces_above_4_surface_larger, 1u);
  EXPECT_EQ(q.faces_above_4_interior_larger, 1u);
  EXPECT_EQ(q.faces_above_4_interior_interior, 1u);
  // The worst face (a tie of ratio 6) is one of the x-faces between columns.
  const Vec3 at = q.max_neighbour_volume_ratio_at;
  EXPECT_TRUE(at.x == 6 || at.x == 7 || at.x == 13) << at.x;
  EXPECT_DOUBLE_EQ(at.y - std::floor(at.y), 0.5);
  EXPECT_DOUBLE_EQ(at.z - std::floor(at.z), 0.5);
}

// The figures a user compares: ours must be checkMesh's on the same mesh.
TEST(VoronoiQuality, AgreesWithCheckMesh) {
  const PolyMesh m = build_voronoi_dual(lattice(10, 0.5, true, 3), {"walls"}, nullptr);
  const std::filesystem::path dir =
      std::filesystem::path(URBANVORO_BIN_DIR).parent_path() / "tests" / "voronoi_quality_case";
  test::write_test_case(m, dir);
  const test::CheckMeshResult r = test::run_check_mesh(dir);
  if (!r.ran) GTEST_SKIP() << "checkMesh not installed";
  EXPECT_TRUE(r.ok) << r.log;
  const QualityReport q = measure_quality(m);
  // checkMesh prints 6 significant digits.
  EXPECT_NEAR(q.max_non_orthogonality_deg, r.max_non_orthogonality,
              1e-4 * r.max_non_orthogonality + 1e-6)
      << r.log;
  EXPECT_NEAR(q.mean_non_orthogonality_deg, r.mean_non_orthogonality,
              1e-4 * r.mean_non_orthogonality + 1e-6)
      << r.log;
  EXPECT_NEAR(q.max_skewness, r.max_skewness, 1e-4 * r.max_skewness + 1e-6) << r.log;
  EXPECT_NEAR(q.min_cell_volume, r.min_volume, 1e-5 * r.min_volume) << r.log;
  EXPECT_NEAR(q.max_cell_volume, r.max_volume, 1e-5 * r.max_volume) << r.log;
  EXPECT_NEAR(q.total_volume, r.total_volume, 1e-5 * r.total_volume) << r.log;
}

}  // namespace
}  // namespace urbanvoro
