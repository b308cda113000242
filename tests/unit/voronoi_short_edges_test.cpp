// The short-edge pass (core/voronoi/short_edges.h): nearly cospherical
// sites give Voronoi vertices a rounding error apart, which the exact merge
// rules of build_voronoi cannot join; the pass collapses them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <tuple>

#include "core/voronoi/build_voronoi.h"
#include "core/voronoi/short_edges.h"
#include "tests/unit/voronoi_mesh_checks.h"

namespace urbanvoro {
namespace {

constexpr int kN = 10;  // lattice sites per axis, spacing 1

bool core_layer(int i) {
  return i >= 2 && i <= kN - 3;
}

// A unit lattice whose sites in layers 2..7 are moved by up to 1e-10 (every
// cube of 8 of them is cospherical to 1e-10, not exactly: the exact in-sphere
// test does not merge them) and whose outer layers are moved by up to 0.05
// (generic: no nearly cospherical groups touch the boundary faces). Layer 0
// and 9 are outside sites.
DualSites jittered_lattice(std::uint64_t seed, double outer_jitter = 0.05) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  DualSites s;
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j)
      for (int k = 0; k < kN; ++k) {
        const bool fine = core_layer(i) && core_layer(j) && core_layer(k);
        const double a = fine ? 1e-10 : outer_jitter;
        s.points.push_back({i + a * u(rng), j + a * u(rng), k + a * u(rng)});
        const bool outside =
            i == 0 || j == 0 || k == 0 || i == kN - 1 || j == kN - 1 || k == kN - 1;
        s.inside.push_back(!outside);
        s.triangle.push_back(-1);
        s.patch.push_back(0);
      }
  return s;
}

// Cells whose every neighbour is a finely jittered site: the sites of
// layers 3..6 (cell numbers are the inside sites in site order).
std::vector<std::size_t> fine_cells(const DualSites& s) {
  std::vector<std::size_t> cells;
  std::size_t cell = 0;
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j)
      for (int k = 0; k < kN; ++k) {
        const std::size_t site = (std::size_t(i) * kN + j) * kN + k;
        if (!s.inside[site]) continue;
        auto deep = [](int x) { return x >= 3 && x <= kN - 4; };
        if (deep(i) && deep(j) && deep(k)) cells.push_back(cell);
        ++cell;
      }
  return cells;
}

struct Smallest {
  double face_area_relative = INFINITY, edge_relative = INFINITY;
  std::size_t tiny_faces = 0, short_edges = 0;
};

// Face areas over h², edge lengths over h, h = cbrt(min(V_owner,
// V_neighbour)): independent of the pass's own measure.
Smallest smallest(const PolyMesh& m) {
  const auto vol = test::divergence_volumes(m);
  Smallest r;
  for (std::size_t f = 0; f < m.face_count(); ++f) {
    double v = vol[m.owner[f]];
    if (f < m.internal_face_count()) v = std::min(v, vol[m.neighbour[f]]);
    const double h = std::cbrt(std::max(v, 0.0));
    const double a = length(test::newell_area(m, f)) / (h * h);
    r.face_area_relative = std::min(r.face_area_relative, a);
    r.tiny_faces += a < 1e-12;
    const auto l = test::face_loop(m, f);
    for (std::size_t i = 0; i < l.size(); ++i) {
      const double e = length(m.points[l[i]] - m.points[l[(i + 1) % l.size()]]) / h;
      r.edge_relative = std::min(r.edge_relative, e);
      r.short_edges += e < kShortEdgeRelative;
    }
  }
  return r;
}

std::set<std::tuple<double, double, double>> boundary_positions(const PolyMesh& m) {
  std::set<std::tuple<double, double, double>> out;
  for (std::size_t f = m.internal_face_count(); f < m.face_count(); ++f)
    for (auto p : test::face_loop(m, f)) out.insert({m.points[p].x, m.points[p].y, m.points[p].z});
  return out;
}

// Every cell closed (each edge once in each direction over its faces) and
// no face with fewer than 3 points or a repeated point.
::testing::AssertionResult cells_closed(const PolyMesh& m) {
  std::vector<std::vector<std::pair<std::size_t, bool>>> faces(m.cell_count);
  for (std::size_t f = 0; f < m.face_count(); ++f) {
    const auto l = test::face_loop(m, f);
    if (l.size() < 3 || std::set<std::uint32_t>(l.begin(), l.end()).size() != l.size())
      return ::testing::AssertionFailure() << "face " << f << " degenerate";
    faces[m.owner[f]].push_back({f, false});
    if (f < m.internal_face_count()) faces[m.neighbour[f]].push_back({f, true});
  }
  for (std::size_t c = 0; c < m.cell_count; ++c) {
    const std::string problem = test::closed_surface_problem(m, faces[c]);
    if (!problem.empty()) return ::testing::AssertionFailure() << "cell " << c << ": " << problem;
  }
  return ::testing::AssertionSuccess();
}

const std::vector<std::string> kPatch = {"boundary"};

TEST(VoronoiShortEdges, NearlyCosphericalLatticeHasTinyFacesWithoutThePassAndNoneWithIt) {
  const DualSites s = jittered_lattice(11);
  VoronoiOptions off;
  off.short_edge_relative = 0;
  VoronoiStats st_off, st_on;
  const PolyMesh raw = build_voronoi_dual(s, kPatch, nullptr, off, &st_off);
  const PolyMesh clean = build_voronoi_dual(s, kPatch, nullptr, {}, &st_on);

  // Without the pass: faces of ~1e-20 of the cell size squared and edges of
  // ~1e-10 of it around every cube centre of the finely jittered sites.
  const Smallest before = smallest(raw);
  EXPECT_LT(before.face_area_relative, 1e-12);
  EXPECT_GT(before.tiny_faces, 100u);
  EXPECT_LT(before.edge_relative, 1e-8);
  EXPECT_EQ(st_off.short_edge_cleanup.edges_collapsed, 0u);

  // With it: none left, every cell closed and the mesh valid.
  const Smallest after = smallest(clean);
  EXPECT_EQ(after.tiny_faces, 0u);
  EXPECT_EQ(after.short_edges, 0u);
  EXPECT_GT(after.face_area_relative, 1e-12);
  EXPECT_TRUE(test::valid_polymesh(clean));
  EXPECT_GT(st_on.short_edge_cleanup.edges_collapsed, 100u);
  EXPECT_EQ(st_on.short_edge_cleanup.edges_kept, 0u);
  EXPECT_EQ(st_on.short_edge_cleanup.faces_removed, raw.face_count() - clean.face_count());
  EXPECT_EQ(st_on.short_edge_cleanup.points_merged, raw.points.size() - clean.points.size());
  EXPECT_EQ(st_on.voronoi_vertices, clean.points.size());
  EXPECT_EQ(clean.cell_count, raw.cell_count);

  // The cells of the finely jittered sites are the lattice's unit cubes again.
  const auto vol = test::divergence_volumes(clean);
  std::vector<std::size_t> faces(clean.cell_count, 0);
  for (std::size_t f = 0; f < clean.face_count(); ++f) {
    ++faces[clean.owner[f]];
    if (f < clean.internal_face_count()) ++faces[clean.neighbour[f]];
  }
  const auto cubes = fine_cells(s);
  ASSERT_EQ(cubes.size(), 64u);
  for (std::size_t c : cubes) {
    EXPECT_EQ(faces[c], 6u) << "cell " << c;
    EXPECT_NEAR(vol[c], 1.0, 1e-8) << "cell " << c;
  }

  // The boundary does not move: the same boundary points, bit for bit, and
  // the same volume.
  EXPECT_EQ(boundary_positions(clean), boundary_positions(raw));
  const double v_raw = test::boundary_volume(raw), v_clean = test::boundary_volume(clean);
  EXPECT_NEAR(v_clean / v_raw, 1.0, 1e-12);
  double cells = 0;
  for (double v : vol) cells += v;
  EXPECT_NEAR(cells / v_raw, 1.0, 1e-9);
}

TEST(VoronoiShortEdges, SameMeshWhateverTheThreadCount) {
  const DualSites s = jittered_lattice(5);
  VoronoiOptions one, two;
  one.threads = 1;
  two.threads = 2;
  VoronoiStats st;
  const PolyMesh a = build_voronoi_dual(s, kPatch, nullptr, one, &st);
  ASSERT_GT(st.short_edge_cleanup.edges_collapsed, 0u);
  EXPECT_TRUE(test::identical_polymesh(a, build_voronoi_dual(s, kPatch, nullptr, two)));
}

// The pass on its own: applying it to the mesh built without it gives the
// mesh built with it, and a second application changes nothing.
TEST(VoronoiShortEdges, PassIsTheBuildsAndIdempotent) {
  const DualSites s = jittered_lattice(3);
  VoronoiOptions off;
  off.short_edge_relative = 0;
  PolyMesh m = build_voronoi_dual(s, kPatch, nullptr, off);
  const ShortEdgeCleanup first = collapse_short_dual_edges(m);
  EXPECT_GT(first.edges_collapsed, 0u);
  EXPECT_TRUE(test::identical_polymesh(m, build_voronoi_dual(s, kPatch, nullptr, {})));
  const PolyMesh once = m;
  const ShortEdgeCleanup second = collapse_short_dual_edges(m);
  EXPECT_EQ(second.edges_below_threshold, 0u);
  EXPECT_TRUE(test::identical_polymesh(m, once));
}

// Every site nearly cospherical with its neighbours, the outside ones too:
// short edges now join points of boundary faces whose planes differ by
// ~1e-10. Such a class collapses only onto a member that lies on every
// boundary face of the class, else it is kept: the boundary points stay
// where they were (some merge into others of their faces), and so does the
// volume.
TEST(VoronoiShortEdges, BoundaryPointsNeverLeaveTheirFaces) {
  const DualSites s = jittered_lattice(13, 1e-10);
  VoronoiOptions off;
  off.short_edge_relative = 0;
  VoronoiStats st;
  const PolyMesh raw = build_voronoi_dual(s, kPatch, nullptr, off);
  const PolyMesh clean = build_voronoi_dual(s, kPatch, nullptr, {}, &st);
  EXPECT_GT(st.short_edge_cleanup.edges_collapsed, 0u);
  EXPECT_GT(st.short_edge_cleanup.edges_kept, 0u);  // boundary classes without a common point
  // Not valid_polymesh: the kept classes leave boundary faces of ~1e-20 h²
  // whose orientation is rounding noise, as the mesh without the pass has.
  EXPECT_FALSE(test::valid_polymesh(raw));
  EXPECT_TRUE(cells_closed(clean));
  EXPECT_LT(smallest(clean).tiny_faces, smallest(raw).tiny_faces);
  const auto before = boundary_positions(raw), after = boundary_positions(clean);
  EXPECT_TRUE(std::includes(before.begin(), before.end(), after.begin(), after.end()));
  EXPECT_NEAR(test::boundary_volume(clean) / test::boundary_volume(raw), 1.0, 1e-12);
  // The interior cubes are cubes again.
  const auto vol = test::divergence_volumes(clean);
  for (std::size_t c : fine_cells(s)) EXPECT_NEAR(vol[c], 1.0, 1e-8) << "cell " << c;
}

// One cube cell whose corner (1, 1, 1) has a second point 1e-9 below it on
// the vertical edge, in the faces x = 1 and y = 1 only: it collapses onto
// the corner (which lies on every boundary face of the two), never the
// corner onto it, and the cube is a cube again.
TEST(VoronoiShortEdges, BoundaryClassCollapsesOntoThePointOnAllItsFaces) {
  PolyMesh m;
  m.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 1 - 1e-9}, {1, 1, 0}, {0, 1, 0},
              {0, 0, 1}, {1, 0, 1}, {1, 1, 1},        {0, 1, 1}};
  const std::uint32_t below = 2, corner = 7;
  const std::vector<std::vector<std::uint32_t>> faces = {{0, 4, 3, 1},               // z = 0
                                                         {5, 6, corner, 8},          // z = 1
                                                         {0, 1, 6, 5},               // y = 0
                                                         {3, 4, 8, corner, below},   // y = 1
                                                         {0, 5, 8, 4},               // x = 0
                                                         {1, 3, below, corner, 6}};  // x = 1
  for (const auto& f : faces) {
    m.face_points.insert(m.face_points.end(), f.begin(), f.end());
    m.face_offsets.push_back(static_cast<std::uint32_t>(m.face_points.size()));
    m.owner.push_back(0);
  }
  m.cell_count = 1;
  m.cell_site = {{0.5, 0.5, 0.5}};
  m.patches = {{"boundary", "wall", 0, 6}};
  ASSERT_NEAR(test::divergence_volumes(m)[0], 1.0, 1e-12);

  const ShortEdgeCleanup r = collapse_short_dual_edges(m);
  EXPECT_EQ(r.edges_below_threshold, 1u);
  EXPECT_EQ(r.edges_collapsed, 1u);
  EXPECT_EQ(r.points_merged, 1u);
  EXPECT_EQ(r.faces_removed, 0u);
  ASSERT_EQ(m.points.size(), 8u);
  for (const Vec3& p : m.points) EXPECT_NE(p.z, 1 - 1e-9);
  EXPECT_NE(std::find(m.points.begin(), m.points.end(), Vec3{1, 1, 1}), m.points.end());
  for (std::size_t f = 0; f < m.face_count(); ++f) EXPECT_EQ(m.face_size(f), 4u) << f;
  EXPECT_TRUE(cells_closed(m));
  EXPECT_TRUE(test::valid_polymesh(m));
  EXPECT_NEAR(test::divergence_volumes(m)[0], 1.0, 1e-12);
}

// A generic (random) diagram has no edge that short: the pass leaves it as
// it is, bit for bit.
TEST(VoronoiShortEdges, RandomSitesAreLeftAlone) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  DualSites s;
  for (int i = 0; i < 4000; ++i) {
    const Vec3 p{u(rng), u(rng), u(rng)};
    s.points.push_back(p);
    const bool in = p.x > 0.2 && p.x < 0.8 && p.y > 0.2 && p.y < 0.8 && p.z > 0.2 && p.z < 0.8;
    s.inside.push_back(in);
    s.triangle.push_back(-1);
    s.patch.push_back(0);
  }
  VoronoiOptions off;
  off.short_edge_relative = 0;
  VoronoiStats st;
  const PolyMesh with = build_voronoi_dual(s, kPatch, nullptr, {}, &st);
  EXPECT_EQ(st.short_edge_cleanup.edges_below_threshold, 0u);
  EXPECT_TRUE(test::identical_polymesh(with, build_voronoi_dual(s, kPatch, nullptr, off)));
}

}  // namespace
}  // namespace urbanvoro
