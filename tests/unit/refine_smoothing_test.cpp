// Surface smoothing (thesis §4.2.4, issue 3; core/refine/smoothing.h):
// vertices stay on the input surface, on their protected edge, corners stay
// put, nothing becomes NaN or infinite, refinement still converges, and the
// smallest triangle angle gets better.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "core/refine/smoothing.h"
#include "core/refine/spatial.h"
#include "refine_fixtures.h"

using namespace urbanvoro;
using namespace urbanvoro::testing;
using urbanvoro::refine::fan_move_keeps_shape;
using urbanvoro::refine::min_triangle_angle;
using urbanvoro::refine::ring_centroid;

namespace {

constexpr double kDeg = 180.0 / M_PI;

struct AngleStats {
  double min_deg = 180, mean_deg = 0;
};
AngleStats angles(const RefinedSurface& s) {
  AngleStats a;
  double sum = 0;
  for (const auto& t : s.triangles) {
    const double m = min_triangle_angle(s.vertices[t[0]], s.vertices[t[1]], s.vertices[t[2]]);
    a.min_deg = std::min(a.min_deg, m * kDeg);
    sum += m * kDeg;
  }
  a.mean_deg = s.triangles.empty() ? 0 : sum / s.triangles.size();
  return a;
}

struct Refined {
  std::shared_ptr<const RefinementSnapshot> snap;
  bool converged = false;
  std::size_t iterations = 0, smoothed = 0;
  double seconds_smooth = 0, seconds = 0;  // summed over the iterations
  std::string stop;
};
Refined refine(const Domain& d, CaseConfig cfg, int sweeps) {
  cfg.limits.smoothing_iterations = sweeps;
  Refiner r(d, cfg);
  const bool verbose = std::getenv("REFINE_VERBOSE") != nullptr;
  r.run(-1, nullptr, [&](const IterationReport& it) {
    if (verbose)
      std::printf(
          "  it %3d  tri %7zu  uncov %5zu  covered %4zu  open %3zu  moved %6zu  rmin %.3g\n",
          it.iteration, it.triangles, it.uncovered_triangles, it.covered_seeds,
          it.open_protected_edges, it.smoothed_vertices, it.min_radius);
  });
  Refined out;
  out.snap = r.snapshot();
  out.converged = r.converged();
  out.iterations = r.history().size();
  for (const auto& it : r.history()) {
    out.smoothed += it.smoothed_vertices;
    out.seconds_smooth += it.seconds_smooth;
    out.seconds += it.seconds;
  }
  out.stop = r.stop_reason();
  if (verbose)
    for (const auto& reg : out.snap->non_converging)
      std::printf("  region: %zu triangles at (%.4g, %.4g, %.4g) patch %s, limited by %s\n",
                  reg.triangles, reg.center.x, reg.center.y, reg.center.z,
                  out.snap->surface.patch_names[reg.patch].c_str(), to_string(reg.condition));
  return out;
}

/// Every vertex finite and on the input surface, feature chains intact, the
/// input vertices (corners among them) exactly where they were.
void expect_on_surface(const Refined& run, const Domain& d) {
  const auto& s = run.snap->surface;
  for (const Vec3& p : s.vertices) ASSERT_TRUE(is_finite(p));
  const double D = d.bbox.diagonal();
  EXPECT_LE(max_distance_to_input(*run.snap, d), 1e-9 * D);
  EXPECT_EQ(
      broken_feature_chains(*run.snap, d, CaseConfig{}.patch_defaults.sharp_angle_deg, 1e-9 * D),
      0u);
  ASSERT_GE(s.vertices.size(), d.surface.points.size());
  for (std::size_t v = 0; v < d.surface.points.size(); ++v)
    EXPECT_EQ(s.vertices[v], d.surface.points[v]) << "input vertex " << v << " moved";
}

/// Every vertex of a refined protected edge lies on one input feature edge.
std::size_t protected_vertices_off_their_edge(const RefinementSnapshot& snap, const Domain& d) {
  const auto feats = input_feature_edges(d, CaseConfig{}.patch_defaults.sharp_angle_deg);
  const auto& P = d.surface.points;
  const double tol = 1e-9 * d.bbox.diagonal();
  std::size_t off = 0;
  for (const auto& e : snap.protected_edges)
    for (std::uint32_t v : {e.first, e.second}) {
      const Vec3 x = snap.surface.vertices[v];
      bool on = false;
      for (const auto& f : feats) {
        const Vec3 a = P[f[0]], b = P[f[1]], ab = b - a;
        const double t = dot(x - a, ab) / squared_length(ab);
        if (t >= -1e-12 && t <= 1 + 1e-12 && distance(a + ab * t, x) <= tol) on = true;
      }
      off += !on;
    }
  return off;
}

// ------------------------------------------------------------ the kernels

TEST(RefineSmoothingKernels, CentroidOfARegularRingIsItsCentre) {
  std::vector<Vec3> ring;
  for (int k = 0; k < 6; ++k) ring.push_back({std::cos(k * M_PI / 3), std::sin(k * M_PI / 3), 0});
  Vec3 c;
  ASSERT_TRUE(ring_centroid({0.3, -0.2, 0}, ring.data(), ring.size(), c));
  EXPECT_NEAR(c.x, 0, 1e-14);
  EXPECT_NEAR(c.y, 0, 1e-14);
  EXPECT_EQ(c.z, 0);
}

TEST(RefineSmoothingKernels, DegenerateRingsGiveFinitePointsOrNothing) {
  const Vec3 p{1, 2, 3};
  Vec3 c;
  // Zero-area ring: every neighbour on the vertex.
  std::vector<Vec3> same(5, p);
  ASSERT_TRUE(ring_centroid(p, same.data(), same.size(), c));
  EXPECT_TRUE(is_finite(c));
  EXPECT_EQ(c, p);
  // Collinear neighbours: no area, the plain average.
  std::vector<Vec3> line = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  ASSERT_TRUE(ring_centroid({1.5, 0, 0}, line.data(), line.size(), c));
  EXPECT_TRUE(is_finite(c));
  EXPECT_DOUBLE_EQ(c.x, 1.5);
  // Huge coordinates: areas (weights) overflow to infinity.
  std::vector<Vec3> huge = {{1e300, 0, 0}, {0, 1e300, 0}, {-1e300, 0, 0}, {0, -1e300, 0}};
  if (ring_centroid({0, 0, 0}, huge.data(), huge.size(), c)) {
    EXPECT_TRUE(is_finite(c));
  }
  std::vector<Vec3> overflow = {{1.7e308, 0, 0}, {1.7e308, 1.7e308, 0}, {-1.7e308, 0, 0}};
  if (ring_centroid({-1.7e308, -1.7e308, 0}, overflow.data(), overflow.size(), c)) {
    EXPECT_TRUE(is_finite(c));
  }
  // NaN in the ring, or an empty ring: no centroid at all.
  std::vector<Vec3> nan = {{0, 0, 0}, {std::nan(""), 0, 0}, {0, 1, 0}};
  EXPECT_FALSE(ring_centroid({0.2, 0.2, 0}, nan.data(), nan.size(), c));
  EXPECT_FALSE(ring_centroid(p, nullptr, 0, c));
}

TEST(RefineSmoothingKernels, MovesThatFlipOrDegenerateAreRejected) {
  std::vector<Vec3> ring;
  for (int k = 0; k < 6; ++k) ring.push_back({std::cos(k * M_PI / 3), std::sin(k * M_PI / 3), 0});
  const Vec3 off{0.6, 0.1, 0};
  // Towards the centre: better angles, accepted.
  EXPECT_TRUE(fan_move_keeps_shape(off, {0, 0, 0}, ring.data(), ring.size()));
  // Away from it: the smallest angle drops, rejected.
  EXPECT_FALSE(fan_move_keeps_shape({0, 0, 0}, off, ring.data(), ring.size()));
  // Outside the ring: triangles flip.
  EXPECT_FALSE(fan_move_keeps_shape({0, 0, 0}, {2, 0, 0}, ring.data(), ring.size()));
  // Onto a neighbour: a degenerate triangle.
  EXPECT_FALSE(fan_move_keeps_shape(off, ring[0], ring.data(), ring.size()));
  // Non-finite targets.
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(fan_move_keeps_shape(off, {inf, 0, 0}, ring.data(), ring.size()));
  EXPECT_FALSE(fan_move_keeps_shape(off, {std::nan(""), 0, 0}, ring.data(), ring.size()));
  // A ring of coincident points: every triangle is degenerate already.
  std::vector<Vec3> same(4, Vec3{0, 0, 0});
  EXPECT_FALSE(fan_move_keeps_shape({0, 0, 0}, {1e-3, 0, 0}, same.data(), same.size()));
  EXPECT_EQ(min_triangle_angle({0, 0, 0}, {0, 0, 0}, {1, 0, 0}), 0.0);
  EXPECT_EQ(min_triangle_angle({0, 0, 0}, {1, 0, 0}, {std::nan(""), 0, 0}), 0.0);
}

// A flat "pillow" (square [0,1]² as two coincident sheets, top region 0 and
// bottom region 1, its outline protected) refined by one vertex on the
// protected edge (0,0)–(1,0) at parameter t: the smallest closed surface with
// an edge vertex the smoother can slide.
struct Pillow {
  std::vector<Vec3> in_points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  std::vector<std::array<std::uint32_t, 3>> in_tris = {{0, 1, 2}, {0, 2, 3}, {0, 3, 1}, {1, 3, 2}};
  std::vector<std::uint32_t> in_region = {0, 0, 1, 1};
  std::vector<std::array<std::uint32_t, 2>> in_edges = {{0, 1}};
  refine::TriangleTree tree;
  std::vector<Vec3> pos;
  std::vector<double> param;
  std::vector<std::uint8_t> kind;
  std::vector<std::uint32_t> host, adj, vtri;
  std::vector<std::array<std::uint32_t, 3>> tris;
  std::vector<std::uint8_t> prot;
  std::vector<double> radius;

  explicit Pillow(double t) {
    tree.build(in_points, in_tris);
    pos = in_points;
    pos.push_back({t, 0, 0});  // vertex 4 on input edge 0
    param = {0, 0, 0, 0, t};
    kind = {refine::kInputVertex, refine::kInputVertex, refine::kInputVertex, refine::kInputVertex,
            refine::kEdgeVertex};
    host = {0, 1, 2, 3, 0};
    tris = {{0, 4, 2}, {4, 1, 2}, {0, 2, 3}, {0, 3, 4}, {4, 3, 1}, {1, 3, 2}};
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> half;
    for (std::uint32_t k = 0; k < tris.size(); ++k)
      for (std::uint32_t e = 0; e < 3; ++e) half[{tris[k][e], tris[k][(e + 1) % 3]}] = k * 3 + e;
    adj.assign(tris.size() * 3, 0);
    prot.assign(tris.size() * 3, 0);
    vtri.assign(pos.size(), 0);
    for (const auto& [ab, h] : half) {
      adj[h] = half.at({ab.second, ab.first});
      const auto key = std::minmax(ab.first, ab.second);
      const std::set<std::pair<std::uint32_t, std::uint32_t>> outline = {
          {0, 4}, {1, 4}, {1, 2}, {2, 3}, {0, 3}};
      prot[h] = outline.count({key.first, key.second}) != 0;
      vtri[ab.first] = h / 3;
    }
  }
  refine::SmoothingReport smooth(int sweeps) {
    refine::SmoothingPLC plc;
    plc.points = &in_points;
    plc.triangles = &in_tris;
    plc.region = &in_region;
    plc.edges = &in_edges;
    plc.tree = &tree;
    plc.region_count = 2;
    plc.diagonal = std::sqrt(2.0);
    refine::SurfaceSmoother smoother(plc);
    refine::SmoothingSurface s;
    s.pos = &pos;
    s.param = &param;
    s.kind = kind.data();
    s.host = &host;
    s.tris = &tris;
    s.adj = &adj;
    s.prot = &prot;
    s.vtri = &vtri;
    s.radius = &radius;
    refine::SmoothingParams params;
    params.sweeps = sweeps;
    return smoother.smooth(s, params);
  }
};

TEST(RefineSmoothingKernels, EdgeVertexSlidesAlongItsInputEdgeOnly) {
  Pillow p(0.2);
  const auto rep = p.smooth(3);
  EXPECT_GE(rep.moved, 1u);
  // The 1-D centroid of its chain neighbours (0,0,0) and (1,0,0), exactly on the edge.
  EXPECT_EQ(p.pos[4], (Vec3{0.5, 0, 0}));
  EXPECT_EQ(p.param[4], 0.5);
  for (int v = 0; v < 4; ++v) EXPECT_EQ(p.pos[v], p.in_points[v]) << "input vertex " << v;
}

TEST(RefineSmoothingKernels, DegenerateEdgeVertexAndHugeRadiiStayFinite) {
  // The edge vertex almost on a corner (zero-area fan triangles).
  Pillow a(1e-300);
  a.smooth(4);
  for (const Vec3& x : a.pos) EXPECT_TRUE(is_finite(x));
  EXPECT_EQ(a.pos[4].y, 0.0);
  EXPECT_EQ(a.pos[4].z, 0.0);
  EXPECT_GE(a.param[4], 0.0);
  EXPECT_LE(a.param[4], 1.0);
  // Huge and infinite radii of the neighbours (the §6.1 test): rejected, no NaN.
  Pillow b(0.2);
  b.radius = {1e300, std::numeric_limits<double>::infinity(), 1e300, 1e300, 1e300};
  const auto rep = b.smooth(2);
  EXPECT_EQ(rep.moved, 0u);
  EXPECT_GE(rep.rejected_coverage, 1u);
  EXPECT_EQ(b.pos[4], (Vec3{0.2, 0, 0}));
}

// ------------------------------------------------------------ in the refiner

TEST(RefineSmoothing, BoxDomainStaysOnSurfaceAndConverges) {
  const Domain d = city_domain();
  const Refined run = refine(d, CaseConfig{}, 2);
  ASSERT_TRUE(run.converged) << run.stop;
  EXPECT_GT(run.smoothed, 0u) << "smoothing moved nothing: the test would not test it";
  EXPECT_TRUE(verify_brute_force(*run.snap).ok());
  expect_on_surface(run, d);
  EXPECT_EQ(protected_vertices_off_their_edge(*run.snap, d), 0u);
}

TEST(RefineSmoothing, CurvedSphereStaysOnSurfaceAndConverges) {
  const Domain d = load_domain(std::filesystem::path(URBANVORO_DATA_DIR) / "plc/sphere966.off");
  const Refined run = refine(d, CaseConfig{}, 2);
  ASSERT_TRUE(run.converged) << run.stop;
  EXPECT_GT(run.smoothed, 0u);
  EXPECT_TRUE(verify_brute_force(*run.snap).ok());
  expect_on_surface(run, d);
}

TEST(RefineSmoothing, PartWithProtectedEdgesStaysOnItsEdges) {
  const Domain d = load_domain(std::filesystem::path(URBANVORO_DATA_DIR) / "plc/part.off");
  const Refined run = refine(d, CaseConfig{}, 2);
  ASSERT_TRUE(run.converged) << run.stop;
  EXPECT_GT(run.smoothed, 0u);
  EXPECT_TRUE(verify_brute_force(*run.snap).ok());
  expect_on_surface(run, d);
  EXPECT_EQ(protected_vertices_off_their_edge(*run.snap, d), 0u);
}

TEST(RefineSmoothing, FacetedCylinderJointConverges) {
  const Domain d = load_domain(std::filesystem::path(URBANVORO_DATA_DIR) / "plc/joint.off");
  const Refined run = refine(d, CaseConfig{}, 2);
  ASSERT_TRUE(run.converged) << run.stop;
  EXPECT_GT(run.smoothed, 0u);
  EXPECT_TRUE(verify_brute_force(*run.snap).ok());
  expect_on_surface(run, d);
}

TEST(RefineSmoothing, UnconvergedRunRestartsWithoutSmoothingAndTerminates) {
  // Termination with smoothing: a run that stops unconverged (here at the
  // iteration limit) starts over from the input without smoothing, once; the
  // whole refinement then ends within twice the limit.
  const Domain d = city_domain();
  CaseConfig cfg;
  cfg.limits.max_iterations = 3;
  cfg.limits.smoothing_iterations = 2;
  Refiner r(d, cfg);
  r.run();
  EXPECT_TRUE(r.finished());
  EXPECT_FALSE(r.converged());
  EXPECT_EQ(r.stop_reason(), "iteration limit");
  const auto& h = r.history();
  ASSERT_EQ(h.size(), 6u);
  EXPECT_TRUE(h[2].restarted_without_smoothing);
  std::size_t moved_after = 0;
  for (std::size_t k = 3; k < h.size(); ++k) {
    EXPECT_FALSE(h[k].restarted_without_smoothing);
    moved_after += h[k].smoothed_vertices;
  }
  EXPECT_EQ(moved_after, 0u);
  // The restart really is the run without smoothing: the same surface.
  CaseConfig plain = cfg;
  plain.limits.smoothing_iterations = 0;
  Refiner p(d, plain);
  p.run();
  EXPECT_EQ(r.snapshot()->surface.vertices, p.snapshot()->surface.vertices);
  EXPECT_EQ(r.snapshot()->surface.triangles, p.snapshot()->surface.triangles);
}

TEST(RefineSmoothing, NeedleFanStaysFiniteAndTerminates) {
  // The needle fan of RefineRobustness (apex angles down to 1e-6 rad): the
  // smoothing sees near-zero-area rings and almost collinear neighbours.
  SoupBuilder b;
  const Vec3 up{0, 0, 1};
  const std::vector<double> ys = {0, 1e-6, 2e-6, 1e-3, 0.5, 1};
  for (std::size_t k = 0; k + 1 < ys.size(); ++k)
    b.tri({0, 0, 1}, {1, ys[k], 1}, {1, ys[k + 1], 1}, up, "Top");
  b.tri({0, 0, 1}, {1, 1, 1}, {0, 1, 1}, up, "Top");
  for (std::size_t k = 0; k + 1 < ys.size(); ++k)
    b.tri({1, ys[k], 0}, {1, ys[k + 1], 0}, {1, ys[k + 1], 1}, {1, 0, 0}, "Box");
  for (std::size_t k = 0; k + 1 < ys.size(); ++k)
    b.tri({1, ys[k], 0}, {1, ys[k + 1], 1}, {1, ys[k], 1}, {1, 0, 0}, "Box");
  for (std::size_t k = 0; k + 1 < ys.size(); ++k)
    b.tri({0, 0, 0}, {1, ys[k], 0}, {1, ys[k + 1], 0}, -up, "Box");
  b.tri({0, 0, 0}, {1, 1, 0}, {0, 1, 0}, -up, "Box");
  b.quad({0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}, {-1, 0, 0}, "Box");
  b.quad({0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}, {0, -1, 0}, "Box");
  b.quad({0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1}, {0, 1, 0}, "Box");
  const Domain d = b.domain();
  CaseConfig cfg;
  cfg.limits.max_iterations = 10;
  const Refined run = refine(d, cfg, 8);
  const Verdict v = verify_brute_force(*run.snap);
  EXPECT_EQ(v.non_finite, 0u);
  EXPECT_EQ(v.covered, 0u);
  expect_on_surface(run, d);
  for (double r : run.snap->surface.radius) EXPECT_TRUE(std::isfinite(r));
}

TEST(RefineSmoothing, ImprovesTheSmallestAngle) {
  const Domain d = city_domain();
  const Refined off = refine(d, CaseConfig{}, 0), on = refine(d, CaseConfig{}, 2);
  ASSERT_TRUE(off.converged && on.converged);
  EXPECT_EQ(off.smoothed, 0u);
  const AngleStats a = angles(off.snap->surface), b = angles(on.snap->surface);
  if (std::getenv("REFINE_VERBOSE"))
    std::printf("box domain: min angle %.2f -> %.2f deg, mean of min %.2f -> %.2f deg\n", a.min_deg,
                b.min_deg, a.mean_deg, b.mean_deg);
  EXPECT_GT(b.min_deg, a.min_deg);
  EXPECT_GT(b.mean_deg, a.mean_deg);
}

TEST(RefineSmoothing, DeterministicWhateverTheThreadCount) {
  const Domain d = city_domain();
  CaseConfig c1, c2;
  c1.threads = 1;
  c2.threads = 2;
  c1.limits.smoothing_iterations = c2.limits.smoothing_iterations = 3;
  Refiner a(d, c1), b(d, c2);
  std::size_t moved = 0;
  for (int k = 0; k < 8; ++k) {
    moved += a.step().smoothed_vertices;
    b.step();
  }
  EXPECT_GT(moved, 0u);
  expect_identical_states(a, b);
}

// Figures for the default decision (not a test; prints a table):
//   refine_smoothing_test --gtest_also_run_disabled_tests
//     --gtest_filter='*DISABLED_Measure*'   [SMOOTH_SWEEPS="0 2"] [SMOOTH_CASES="plc/cube.off ..."]
TEST(RefineSmoothing, DISABLED_Measure) {
  std::vector<std::string> cases = {"plc/cube.off",
                                    "plc/sphere966.off",
                                    "plc/cube-meshed.off",
                                    "plc/cross.off",
                                    "plc/part.off",
                                    "plc/u.off",
                                    "plc/oblong.off",
                                    "plc/joint.off",
                                    "city4cfd/single_building.obj",
                                    "city4cfd/box_building_water.obj",
                                    "city4cfd/block_3x3_water.obj",
                                    "@assets/samples/two_buildings/two_buildings.obj",
                                    "@assets/samples/single_block/single_block.obj"};
  if (const char* e = std::getenv("SMOOTH_CASES")) {
    cases.clear();
    std::istringstream in(e);
    for (std::string s; in >> s;) cases.push_back(s);
  }
  std::vector<int> sweeps = {0, 2};
  if (const char* e = std::getenv("SMOOTH_SWEEPS")) {
    sweeps.clear();
    std::istringstream in(e);
    for (int s; in >> s;) sweeps.push_back(s);
  }
  std::printf("%-34s %6s %5s %4s %8s %8s %8s %9s %7s %7s\n", "case", "sweeps", "conv", "it",
              "triangles", "min_deg", "mean_deg", "moves", "seconds", "smooth%");
  for (const std::string& c : cases) {
    const std::filesystem::path p = c[0] == '@'
                                        ? std::filesystem::path(URBANVORO_SOURCE_DIR) / c.substr(1)
                                        : std::filesystem::path(URBANVORO_DATA_DIR) / c;
    const Domain d = load_domain(p);
    for (int s : sweeps) {
      const auto t0 = std::chrono::steady_clock::now();
      const Refined run = refine(d, CaseConfig{}, s);
      const double sec =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const AngleStats a = angles(run.snap->surface);
      std::printf("%-34s %6d %5s %4zu %8zu %8.2f %8.2f %9zu %7.2f %7.1f\n", p.filename().c_str(), s,
                  run.converged ? "yes" : "NO", run.iterations, run.snap->surface.triangles.size(),
                  a.min_deg, a.mean_deg, run.smoothed, sec,
                  run.seconds > 0 ? 100 * run.seconds_smooth / run.seconds : 0.0);
      std::fflush(stdout);
    }
  }
}

}  // namespace
