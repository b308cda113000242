// Interior sampling (thesis §4.3) on the conforming icosphere: where the
// sites are, that they keep conformity, and how gradually cell sizes change.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/quality/quality.h"
#include "core/seeds/interior.h"
#include "core/util/errors.h"
#include "core/voronoi/build_voronoi.h"
#include "tests/unit/voronoi_fixtures.h"
#include "tests/unit/voronoi_mesh_checks.h"

namespace urbanvoro {
namespace {

struct Case {
  const char* name;
  InteriorMethod method;
  double spacing;
  double scale = 10.0;
};

class VoronoiInterior : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    surface = test::conforming_icosphere(3, GetParam().scale);
    seeds = test::all_seed_pairs(surface);
    ASSERT_EQ(seeds.size(), surface.triangles.size());
    params.method = GetParam().method;
    params.spacing = GetParam().spacing;
    // Random scattering at about the surface density (§4.3.1: a density
    // mismatch distorts the cells between the two regions).
    if (params.method == InteriorMethod::random)
      params.density = 1.0 / std::pow(0.2 * GetParam().scale, 3);
  }
  RefinedSurface surface;
  std::vector<SeedPair> seeds;
  InteriorParams params;
  InteriorTuning tuning;
};

TEST_P(VoronoiInterior, SitesAreInsideOutsideSpheresAndSpaced) {
  tuning.vertex_sites = true;  // they must obey the same rules (on their own sphere)
  InteriorStats st;
  std::vector<std::int32_t> on_vertex;
  const std::vector<Vec3> sites =
      sample_interior(surface, seeds, params, 7, tuning, &st, {}, &on_vertex);
  ASSERT_GT(sites.size(), 50u);
  ASSERT_EQ(on_vertex.size(), sites.size());
  // Every vertex of the convex icosphere gets its vertex site, first.
  EXPECT_EQ(st.vertex_sites, surface.vertices.size());
  EXPECT_EQ(st.vertex_sites_rejected, 0u);
  for (std::size_t i = 0; i < sites.size(); ++i) {
    const Vec3& x = sites[i];
    // Strictly inside the convex polyhedron.
    for (std::size_t t = 0; t < surface.triangles.size(); ++t)
      ASSERT_LT(dot(test::normal_of(surface, t), x - surface.vertices[surface.triangles[t][0]]),
                0.0);
    EXPECT_EQ(on_vertex[i] >= 0, i < st.vertex_sites) << i;
    for (std::size_t v = 0; v < surface.vertices.size(); ++v) {
      if (on_vertex[i] == static_cast<std::int32_t>(v)) {
        // On its own sphere (it joins that sphere's cospherical cap).
        ASSERT_NEAR(distance(x, surface.vertices[v]), surface.radius[v], 1e-12 * surface.radius[v]);
        continue;
      }
      ASSERT_GE(distance(x, surface.vertices[v]), (1.0 + tuning.sphere_margin) * surface.radius[v])
          << "site " << i << " vertex " << v;
    }
  }
  // No two sites (interior or seed) closer than a fraction of the smallest
  // surface spacing: a coarse but spacing-independent lower bound.
  std::vector<Vec3> all(sites);
  for (const auto& s : seeds) all.push_back(s.inside);
  double dmin = 1e300;
  for (std::size_t i = 0; i < sites.size(); ++i)
    for (std::size_t j = i + 1; j < all.size(); ++j)
      dmin = std::min(dmin, distance(sites[i], all[j]));
  EXPECT_GT(dmin, 0.5 * tuning.surface_spacing_fraction * st.surface_spacing_min);

  // Deterministic for a seed.
  EXPECT_EQ(sites, sample_interior(surface, seeds, params, 7, tuning));
}

TEST_P(VoronoiInterior, MeshStaysConformingAndGraded) {
  InteriorStats ist;
  Sites sites;
  sites.seed_pairs = seeds;
  sites.interior =
      sample_interior(surface, seeds, params, 3, tuning, &ist, {}, &sites.interior_vertex);
  VoronoiStats st;
  const PolyMesh m = build_voronoi(surface, sites, {}, &st);
  EXPECT_EQ(st.snap_conflicts, 0u);
  ASSERT_TRUE(test::valid_polymesh(m));
  EXPECT_EQ(st.foreign_boundary_faces, 0u);
  EXPECT_EQ(st.short_edges + st.tiny_faces + st.pinched_faces, 0u);
  const ConformityReport c = measure_conformity(m, surface);
  EXPECT_LT(c.volume_relative_error, 1e-9);
  const QualityReport q = measure_quality(m);
  // Where the largest ratio sits: between surface cells (set by the
  // refinement), surface–interior, or interior–interior (set here).
  const MeshGeometry g = compute_geometry(m);
  double ratio[3] = {1, 1, 1};
  for (std::size_t f = 0; f < m.internal_face_count(); ++f) {
    const double a = g.cell_volume[m.owner[f]], b = g.cell_volume[m.neighbour[f]];
    const int kind =
        (std::size_t(m.owner[f]) >= seeds.size()) + (std::size_t(m.neighbour[f]) >= seeds.size());
    ratio[kind] = std::max(ratio[kind], std::max(a / b, b / a));
  }
  std::printf(
      "[ figures  ] %s: volume ratio surface-surface %.3f, surface-interior %.3f, "
      "interior-interior %.3f\n",
      GetParam().name, ratio[0], ratio[1], ratio[2]);
  std::printf(
      "[ figures  ] %s: %zu interior sites (%zu lattice), %zu cells, max neighbour volume ratio "
      "%.3f, "
      "max non-orthogonality %.2f deg, max skewness %.3f\n",
      GetParam().name, sites.interior.size(), ist.lattice_sites, m.cell_count,
      q.max_neighbour_volume_ratio, q.max_non_orthogonality_deg, q.max_skewness);
  // Issue 4 target: at most 4 between face neighbours for the graded
  // methods; uniform random scattering has no grading (§4.3.1).
  EXPECT_LT(q.max_neighbour_volume_ratio, GetParam().method == InteriorMethod::random ? 20.0 : 4.0);
  if (ist.lattice_sites > 0) {
    // The far field is hexahedral: cells with six quadrilateral faces.
    std::vector<int> faces(m.cell_count, 0), quads(m.cell_count, 0);
    for (std::size_t f = 0; f < m.face_count(); ++f) {
      const bool quad = m.face_size(f) == 4;
      ++faces[m.owner[f]], quads[m.owner[f]] += quad;
      if (f < m.internal_face_count()) ++faces[m.neighbour[f]], quads[m.neighbour[f]] += quad;
    }
    std::size_t hexes = 0;
    for (std::size_t c2 = 0; c2 < m.cell_count; ++c2) hexes += faces[c2] == 6 && quads[c2] == 6;
    // Small sample: most lattice sites border the transition; the ones in
    // the core must come out as exact hexahedra.
    EXPECT_GT(hexes, 0u) << ist.lattice_sites << " lattice sites";
    std::printf("[ figures  ] %s: %zu hexahedral cells\n", GetParam().name, hexes);
  }
  if (GetParam().spacing > 0) {
    EXPECT_GT(ist.lattice_sites, 20u);
  }
  if (ist.lattice_sites > 1) {
    // Exactly regular (lattice sites come last): coordinates differ by whole
    // multiples of one step to the last bit, so each lattice cube's corners
    // are exactly cospherical and merge into one Voronoi vertex (rule b).
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<double> c;
      for (std::size_t i = sites.interior.size() - ist.lattice_sites; i < sites.interior.size();
           ++i)
        c.push_back(sites.interior[i][axis]);
      std::sort(c.begin(), c.end());
      c.erase(std::unique(c.begin(), c.end()), c.end());
      ASSERT_GT(c.size(), 1u);
      const double step = c[1] - c[0];
      for (std::size_t i = 2; i < c.size(); ++i)
        EXPECT_EQ(c[i] - c[0], std::round((c[i] - c[0]) / step) * step) << axis << " " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, VoronoiInterior,
                         ::testing::Values(Case{"random", InteriorMethod::random, 0.0},
                                           Case{"graded", InteriorMethod::graded, 0.0},
                                           Case{"lattice", InteriorMethod::lattice, 0.0},
                                           Case{"lattice_core", InteriorMethod::lattice, 4.0,
                                                20.0}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(VoronoiInteriorErrors, AbsurdParametersAreCaseErrors) {
  const RefinedSurface s = test::conforming_icosphere(2);
  const auto seeds = test::all_seed_pairs(s);
  InteriorParams p;
  p.growth = 1.0;
  EXPECT_THROW(sample_interior(s, seeds, p, 1), CaseError);
  p = {};
  p.spacing = 1e-7;
  try {
    sample_interior(s, seeds, p, 1);
    FAIL();
  } catch (const CaseError& e) {
    EXPECT_EQ(e.json_path(), "interior.spacing");
  }
  p = {};
  p.spacing = -1;
  EXPECT_THROW(sample_interior(s, seeds, p, 1), CaseError);
  RefinedSurface no_radius = s;
  no_radius.radius.clear();
  EXPECT_THROW(sample_interior(no_radius, seeds, {}, 1), CaseError);
}

}  // namespace
}  // namespace urbanvoro
