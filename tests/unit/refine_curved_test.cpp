// Refinement on a curved, finely faceted wall (issue 3; thesis §3.2.3,
// §4.2.3): the stepped wall of the assembled Delft LoD1.2 domain at
// (49.8, −57.7), copied from its coordinates. Refinement cascaded there
// (764 884 of the 1 375 010 triangles of the last iteration uncovered, C4):
// its refined triangles spanned the curved step and the splits folded the
// refined surface over itself (refiner.cpp, flip_keeps_surface). Here the
// wall alone, in a small box domain, reproduces it in a few seconds: before
// the faithfulness rules it ran to the triangle limit (101 uncovered at
// iteration 15, then 281 691 of 319 952 at iteration 35).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "refine_fixtures.h"

using namespace urbanvoro;
using namespace urbanvoro::testing;

namespace {

/// Ear clipping of a simple counter-clockwise polygon in the xy plane.
std::vector<std::array<std::size_t, 3>> ear_clip(const std::vector<Vec3>& poly) {
  std::vector<std::size_t> idx(poly.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  auto cross2 = [&](std::size_t a, std::size_t b, std::size_t c) {
    return (poly[b].x - poly[a].x) * (poly[c].y - poly[a].y) -
           (poly[b].y - poly[a].y) * (poly[c].x - poly[a].x);
  };
  std::vector<std::array<std::size_t, 3>> out;
  while (idx.size() > 3) {
    bool cut = false;
    for (std::size_t k = 0; k < idx.size() && !cut; ++k) {
      const std::size_t a = idx[(k + idx.size() - 1) % idx.size()], b = idx[k],
                        c = idx[(k + 1) % idx.size()];
      if (!(cross2(a, b, c) > 0)) continue;
      bool empty = true;
      for (std::size_t m : idx) {
        if (m == a || m == b || m == c) continue;
        auto same = [&](std::size_t x) { return poly[m].x == poly[x].x && poly[m].y == poly[x].y; };
        if (same(a) || same(b) || same(c)) continue;  // the bridge's duplicate vertices
        if (cross2(a, b, m) >= 0 && cross2(b, c, m) >= 0 && cross2(c, a, m) >= 0) {
          empty = false;
          break;
        }
      }
      if (!empty) continue;
      out.push_back({a, b, c});
      idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(k));
      cut = true;
    }
    if (!cut) throw std::runtime_error("ear_clip: no ear (polygon not simple)");
  }
  out.push_back({idx[0], idx[1], idx[2]});
  return out;
}

/// The stepped wall of the assembled Delft LoD1.2 domain at (49.8, −57.7),
/// copied from its coordinates (relative to (49.593, −57.768), placed at
/// (30, 30) in a 60×60×30 box): a straight wall, a rounded step 0.44 m back
/// into the building over 0.52 m (13° where it leaves the wall, then 66° in
/// 3 cm facets, then an 80° protected edge onto the set-back wall). The roof
/// outline is not the footprint there: the roof has vertices at x = 49.72 and
/// 49.844 where the footprint has one at 49.751, and the footprint one at
/// 50.062 the roof lacks, so the 13.43 m strips between them are twisted
/// (neighbouring triangles 16° apart, four meeting in one bottom vertex).
Domain delft_step_domain() {
  const Vec3 o{49.593, -57.768, 0}, at{30, 30, 0};
  auto P = [&](double x, double y) { return Vec3{x, y, 0} - o + at; };
  const std::vector<Vec3> bottom = {P(49.593, -57.768), P(49.751, -57.773), P(49.873, -57.736),
                                    P(49.901, -57.722), P(49.929, -57.706), P(49.955, -57.687),
                                    P(49.979, -57.667), P(50.002, -57.645), P(50.024, -57.622),
                                    P(50.044, -57.597), P(50.062, -57.571), P(50.114, -57.455)};
  const std::vector<Vec3> top = {P(49.593, -57.768), P(49.72, -57.776),  P(49.844, -57.749),
                                 P(49.873, -57.736), P(49.901, -57.722), P(49.929, -57.706),
                                 P(49.955, -57.687), P(49.979, -57.667), P(50.002, -57.645),
                                 P(50.024, -57.622), P(50.044, -57.597), P(50.114, -57.455)};
  // The strip's triangles in Delft's order: B advances the footprint, T the roof.
  const std::string steps = "BTTBTBTBTBTBTBTBTBTBBT";
  const double h = 13.43, W = 60, H = 30;
  const Vec3 up{0, 0, h}, down{0, 0, -1};
  const Vec3 n{0.256, 0.967, 0};  // into the building
  const Vec3 w1 = P(46.445, -56.934), w2 = P(53.304, -58.29);
  // Building outline, counter-clockwise seen from above (the building on the
  // left): back corners, then wall 1, the step, wall 2.
  const Vec3 b1 = w1 + n * 8.0, b2 = w2 + n * 8.0;
  auto outline = [&](const std::vector<Vec3>& ring) {
    std::vector<Vec3> poly = {w1};
    poly.insert(poly.end(), ring.begin(), ring.end());
    poly.push_back(w2);
    poly.push_back(b2);
    poly.push_back(b1);
    return poly;
  };
  const std::vector<Vec3> foot = outline(bottom), roof = outline(top);
  SoupBuilder b;
  const Vec3 inside = (w1 + w2 + b1 + b2) * 0.25;
  auto wall = [&](const Vec3& u, const Vec3& v) {
    b.quad(u, v, v + up, u + up, inside - (u + v) * 0.5, "Buildings");
  };
  wall(w1, bottom.front());
  {
    std::size_t i = 0, j = 0;  // roof, footprint
    for (char c : steps) {
      const Vec3 into = n;  // the strip faces +n (into the building) to within 80°
      if (c == 'T') {
        b.tri(top[i] + up, top[i + 1] + up, bottom[j], into, "Buildings");
        ++i;
      } else {
        b.tri(top[i] + up, bottom[j + 1], bottom[j], into, "Buildings");
        ++j;
      }
    }
    if (i + 1 != top.size() || j + 1 != bottom.size())
      throw std::runtime_error("delft_step_domain: strip does not close");
  }
  wall(bottom.back(), w2);
  wall(w2, b2);
  wall(b2, b1);
  wall(b1, w1);
  // Outline is clockwise seen from above with the building at +n: reverse it
  // for the ear clipping.
  auto ccw = [](std::vector<Vec3> poly) {
    double a = 0;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Vec3 &p = poly[i], &q = poly[(i + 1) % poly.size()];
      a += p.x * q.y - q.x * p.y;
    }
    if (a < 0) std::reverse(poly.begin(), poly.end());
    return poly;
  };
  {
    const std::vector<Vec3> r = ccw(roof);
    for (const auto& t : ear_clip(r))
      b.tri(r[t[0]] + up, r[t[1]] + up, r[t[2]] + up, down, "Buildings");
  }
  {
    // Terrain: the box's outline and the footprint joined by a bridge from
    // the box corner (0, 0) to the footprint's vertex nearest to it.
    const std::vector<Vec3> f = ccw(foot);
    std::size_t k0 = 0;
    for (std::size_t k = 1; k < f.size(); ++k)
      if (length(f[k]) < length(f[k0])) k0 = k;
    std::vector<Vec3> poly = {{0, 0, 0}, {W, 0, 0}, {W, W, 0}, {0, W, 0}, {0, 0, 0}};
    // The hole runs clockwise.
    for (std::size_t m = 0; m <= f.size(); ++m) poly.push_back(f[(k0 + f.size() - m) % f.size()]);
    for (const auto& t : ear_clip(poly)) b.tri(poly[t[0]], poly[t[1]], poly[t[2]], down, "Terrain");
  }
  const Vec3 A{0, 0, 0}, B{W, 0, 0}, C{W, W, 0}, D{0, W, 0}, z{0, 0, H};
  b.quad(A + z, B + z, C + z, D + z, {0, 0, 1}, "Top");
  b.quad(A, B, B + z, A + z, {0, -1, 0}, "Front");
  b.quad(D, C, C + z, D + z, {0, 1, 0}, "Back");
  b.quad(A, D, D + z, A + z, {-1, 0, 0}, "Side_1");
  b.quad(B, C, C + z, B + z, {1, 0, 0}, "Side_2");
  ValidationResult res = validate(b.soup);
  if (!res.valid()) {
    std::string what = "invalid test domain:";
    for (const auto& dg : res.diagnostics.items) what += " " + dg.kind;
    throw std::runtime_error(what);
  }
  return std::move(res.domain);
}

struct Sizing {
  std::string name;
  double factor;  // of the automatic max_triangle_area
};

void PrintTo(const Sizing& c, std::ostream* os) {
  *os << c.name;
}

class RefineCurved : public ::testing::TestWithParam<Sizing> {};

TEST_P(RefineCurved, SteppedDelftWallConvergesWithoutCoveredSeeds) {
  const Domain d = delft_step_domain();
  CaseConfig cfg;
  // With the cascade the refinement would run to this limit; converged it
  // makes 9 806 triangles (19 iterations), halved sizing 14 402 (19).
  cfg.limits.max_triangles = 60000;
  cfg.patch_defaults.max_triangle_area =
      Refiner::automatic_max_triangle_area(d) * GetParam().factor;
  // REFINE_DUMP="k1 k2 prefix" writes iterations k1..k2's vertices (x y z r
  // condition), triangles (a b c uncovered patch) and protected edges to
  // prefix_k.txt and stops after k2; REFINE_VERBOSE=1 prints the reports.
  int dump_from = -1, dump_to = -1;
  char dump_prefix[256] = {0};
  if (const char* e = std::getenv("REFINE_DUMP")) {
    if (std::sscanf(e, "%d %d %255s", &dump_from, &dump_to, dump_prefix) == 3)
      cfg.limits.max_iterations = dump_to;
  }
  const bool verbose = std::getenv("REFINE_VERBOSE") != nullptr;
  Refiner r(d, cfg);
  r.run(-1, nullptr, [&](const IterationReport& it) {
    if (verbose)
      std::printf("it %3d  tri %7zu  uncov %6zu  covered %5zu  open %4zu  rmin %.3g  %.3fs\n",
                  it.iteration, it.triangles, it.uncovered_triangles, it.covered_seeds,
                  it.open_protected_edges, it.min_radius, it.seconds);
    if (it.iteration < dump_from || it.iteration > dump_to) return;
    const auto sn = r.snapshot();
    const std::string name = std::string(dump_prefix) + "_" + std::to_string(it.iteration) + ".txt";
    std::FILE* f = std::fopen(name.c_str(), "w");
    if (!f) return;
    const auto& sf = sn->surface;
    std::vector<char> unc(sf.triangles.size(), 0);
    for (auto t : sn->uncovered_triangles) unc[t] = 1;
    for (std::size_t v = 0; v < sf.vertices.size(); ++v)
      std::fprintf(f, "v %.17g %.17g %.17g %.17g %s\n", sf.vertices[v].x, sf.vertices[v].y,
                   sf.vertices[v].z, sf.radius[v], to_string(sn->condition[v]));
    for (std::size_t t = 0; t < sf.triangles.size(); ++t)
      std::fprintf(f, "f %u %u %u %d %u\n", sf.triangles[t][0], sf.triangles[t][1],
                   sf.triangles[t][2], unc[t], sf.triangle_patch[t]);
    for (const auto& e : sn->protected_edges) std::fprintf(f, "p %u %u\n", e.first, e.second);
    std::fclose(f);
  });
  if (verbose)
    for (const auto& reg : r.snapshot()->non_converging)
      std::printf("region %zu at (%.3f %.3f %.3f) %s\n", reg.triangles, reg.center.x, reg.center.y,
                  reg.center.z, to_string(reg.condition));
  expect_converged_on_the_input(r, d, cfg.patch_defaults.sharp_angle_deg);
}

std::string sizing_name(const ::testing::TestParamInfo<Sizing>& info) {
  return info.param.name;
}

INSTANTIATE_TEST_SUITE_P(Delft, RefineCurved,
                         ::testing::Values(Sizing{"default", 1.0}, Sizing{"halved", 0.5}),
                         sizing_name);

// The tie-break perturbation of the radii (CaseConfig::random_seed,
// refiner.cpp compute_radii) changes the refinement path on the step. With
// these seeds a fan of needles from a vertex of the flat wall across the
// rounded step to a column of vertices on its 3 cm facets formed, as on the
// assembled Delft domain at (49.72, −57.75, 4.84); every single bisection of
// a fan edge would have laid a triangle across the wall, so each was refused
// and refinement stagnated (default sizing, seeds 3 / 4 / 6: 206 / 201 / 4
// uncovered triangles; halved sizing, seed 6: 4). Bisecting across the
// strip (refiner.cpp, bisect_across) converges on all of them.
struct SeededSizing {
  std::string name;
  double factor;  // of the automatic max_triangle_area
  std::uint64_t seed;
};

void PrintTo(const SeededSizing& c, std::ostream* os) {
  *os << c.name;
}

class RefineCurvedSeeded : public ::testing::TestWithParam<SeededSizing> {};

TEST_P(RefineCurvedSeeded, NeedleFanAcrossTheSteppedWallIsCutAcross) {
  const Domain d = delft_step_domain();
  CaseConfig cfg;
  cfg.limits.max_triangles = 60000;
  cfg.random_seed = GetParam().seed;
  cfg.patch_defaults.max_triangle_area =
      Refiner::automatic_max_triangle_area(d) * GetParam().factor;
  Refiner r(d, cfg);
  r.run();
  EXPECT_EQ(r.stop_reason(), "converged");
  EXPECT_LE(r.history().size(), 30u);  // 22 / 22 / 22 / 20 iterations
  expect_converged_on_the_input(r, d, cfg.patch_defaults.sharp_angle_deg);
}

std::string seeded_name(const ::testing::TestParamInfo<SeededSizing>& info) {
  return info.param.name;
}

INSTANTIATE_TEST_SUITE_P(Delft, RefineCurvedSeeded,
                         ::testing::Values(SeededSizing{"default_seed3", 1.0, 3},
                                           SeededSizing{"default_seed4", 1.0, 4},
                                           SeededSizing{"default_seed6", 1.0, 6},
                                           SeededSizing{"halved_seed6", 0.5, 6}),
                         seeded_name);

// The faithfulness rules read the input triangle each face vertex lies on;
// the result must still not depend on the thread count.
TEST(RefineCurvedDeterminism, SteppedDelftWallConvergesIdenticallyWithOneAndTwoThreads) {
  const Domain d = delft_step_domain();
  CaseConfig config;
  config.limits.max_triangles = 60000;  // the cascade fails fast
  expect_converges_identically_on_one_and_two_threads(d, config);
}

}  // namespace
