#pragma once
// Hand-made Domains and an independent brute-force verifier for the
// refinement tests (issue 3). The verifier does not share code with the
// engine: it recomputes every seed pair with long double arithmetic by a
// different construction (radical planes) and checks every seed against
// every sphere.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "core/domain/domain.h"
#include "core/refine/refiner.h"

namespace urbanvoro::testing {

/// Builds a TriangleSoup with deduplicated points; each triangle is oriented
/// so that its normal points along `out` (out of the fluid).
struct SoupBuilder {
  TriangleSoup soup;
  std::map<std::tuple<double, double, double>, std::uint32_t> index;

  std::uint32_t point(const Vec3& p) {
    auto key = std::make_tuple(p.x, p.y, p.z);
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    const auto id = static_cast<std::uint32_t>(soup.points.size());
    soup.points.push_back(p);
    index.emplace(key, id);
    return id;
  }
  void tri(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& out, const std::string& patch) {
    std::uint32_t ia = point(a), ib = point(b), ic = point(c);
    if (dot(cross(b - a, c - a), out) < 0) std::swap(ib, ic);
    soup.triangles.push_back({ia, ib, ic});
    soup.triangle_patch.push_back(soup.patch_index(patch));
    soup.triangle_source.push_back({});
  }
  /// Quad a-b-c-d (in order around) split into n×n cells, two triangles each.
  void quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, const Vec3& out,
            const std::string& patch, int n = 1) {
    auto at = [&](int i, int j) {
      const double u = double(i) / n, v = double(j) / n;
      return a * ((1 - u) * (1 - v)) + b * (u * (1 - v)) + c * (u * v) + d * ((1 - u) * v);
    };
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        tri(at(i, j), at(i + 1, j), at(i + 1, j + 1), out, patch);
        tri(at(i, j), at(i + 1, j + 1), at(i, j + 1), out, patch);
      }
  }
  Domain domain() const {
    Domain d;
    d.surface = soup;
    for (const Vec3& p : soup.points) d.bbox.add(p);
    d.original_triangle.resize(soup.triangles.size());
    for (std::uint32_t t = 0; t < soup.triangles.size(); ++t) d.original_triangle[t] = t;
    d.triangle_shell.assign(soup.triangles.size(), 0);
    d.shell_count = 1;
    return d;
  }
};

/// Axis-aligned box [lo, hi], fluid inside (normals outward), faces n×n.
inline Domain box_domain(const Vec3& lo, const Vec3& hi, int n = 1, bool one_patch = true) {
  SoupBuilder b;
  auto P = [&](int i, int j, int k) {
    return Vec3{i ? hi.x : lo.x, j ? hi.y : lo.y, k ? hi.z : lo.z};
  };
  auto name = [&](const char* s) { return one_patch ? std::string("Box") : std::string(s); };
  b.quad(P(0, 0, 0), P(0, 1, 0), P(0, 1, 1), P(0, 0, 1), {-1, 0, 0}, name("Side_1"), n);
  b.quad(P(1, 0, 0), P(1, 1, 0), P(1, 1, 1), P(1, 0, 1), {1, 0, 0}, name("Side_2"), n);
  b.quad(P(0, 0, 0), P(1, 0, 0), P(1, 0, 1), P(0, 0, 1), {0, -1, 0}, name("Front"), n);
  b.quad(P(0, 1, 0), P(1, 1, 0), P(1, 1, 1), P(0, 1, 1), {0, 1, 0}, name("Back"), n);
  b.quad(P(0, 0, 0), P(1, 0, 0), P(1, 1, 0), P(0, 1, 0), {0, 0, -1}, name("Terrain"), n);
  b.quad(P(0, 0, 1), P(1, 0, 1), P(1, 1, 1), P(0, 1, 1), {0, 0, 1}, name("Top"), n);
  return b.domain();
}

/// A 10×10×5 box domain with one 2×2×2 building on the terrain at [4,6]² and
/// a coplanar Water rectangle at [1,3]² (patches Terrain, Water, Buildings,
/// Top, Front, Back, Side_1, Side_2). The fluid is the box minus the building.
inline Domain city_domain(double building_height = 2.0) {
  SoupBuilder b;
  const std::vector<double> g = {0, 1, 3, 4, 6, 10};
  const double H = 5;
  for (std::size_t i = 0; i + 1 < g.size(); ++i)
    for (std::size_t j = 0; j + 1 < g.size(); ++j) {
      const double x0 = g[i], x1 = g[i + 1], y0 = g[j], y1 = g[j + 1];
      if (x0 == 4 && y0 == 4) continue;  // footprint
      const bool water = x0 == 1 && y0 == 1;
      b.quad({x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0}, {0, 0, -1},
             water ? "Water" : "Terrain");
    }
  const double h = building_height;
  // Walls: normals point into the building (out of the fluid).
  b.quad({4, 4, 0}, {6, 4, 0}, {6, 4, h}, {4, 4, h}, {0, 1, 0}, "Buildings");
  b.quad({6, 4, 0}, {6, 6, 0}, {6, 6, h}, {6, 4, h}, {-1, 0, 0}, "Buildings");
  b.quad({6, 6, 0}, {4, 6, 0}, {4, 6, h}, {6, 6, h}, {0, -1, 0}, "Buildings");
  b.quad({4, 6, 0}, {4, 4, 0}, {4, 4, h}, {4, 6, h}, {1, 0, 0}, "Buildings");
  b.quad({4, 4, h}, {6, 4, h}, {6, 6, h}, {4, 6, h}, {0, 0, -1}, "Buildings");
  b.quad({0, 0, H}, {10, 0, H}, {10, 10, H}, {0, 10, H}, {0, 0, 1}, "Top");
  // Domain sides: a fan over the terrain's boundary vertices.
  auto side = [&](auto at, const Vec3& out, const std::string& name) {
    const Vec3 t0 = at(g.front(), H), t1 = at(g.back(), H);
    for (std::size_t i = 0; i + 1 < g.size(); ++i)
      b.tri(at(g[i], 0.0), at(g[i + 1], 0.0), t1, out, name);
    b.tri(at(g.front(), 0.0), t1, t0, out, name);
  };
  side([](double s, double z) { return Vec3{s, 0, z}; }, {0, -1, 0}, "Front");
  side([](double s, double z) { return Vec3{s, 10, z}; }, {0, 1, 0}, "Back");
  side([](double s, double z) { return Vec3{0, s, z}; }, {-1, 0, 0}, "Side_1");
  side([](double s, double z) { return Vec3{10, s, z}; }, {1, 0, 0}, "Side_2");
  return b.domain();
}

// ---------------------------------------------------------------- verifier
struct Verdict {
  std::size_t triangles = 0, missing_pairs = 0, bad_seed_position = 0, covered = 0, wrong_side = 0,
              non_finite = 0;
  bool ok() const {
    return missing_pairs == 0 && bad_seed_position == 0 && covered == 0 && wrong_side == 0 &&
           non_finite == 0;
  }
};

using LVec = std::array<long double, 3>;
inline LVec lv(const Vec3& v) {
  return {v.x, v.y, v.z};
}
inline long double ldot(const LVec& a, const LVec& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline LVec lsub(const LVec& a, const LVec& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
inline LVec lcross(const LVec& a, const LVec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

/// Two intersection points of three spheres: solve the two radical planes and
/// the triangle plane (3×3, Cramer in long double), then step along the normal.
inline bool brute_seeds(const Vec3& P0, long double r0, const Vec3& P1, long double r1,
                        const Vec3& P2, long double r2, LVec& lo, LVec& hi) {
  const LVec a = lsub(lv(P1), lv(P0)), b = lsub(lv(P2), lv(P0));  // relative to P0
  const LVec n = lcross(a, b);
  // Rows: 2a·x = |a|² + r0² − r1², 2b·x = |b|² + r0² − r2², n·x = 0.
  const LVec rows[3] = {{2 * a[0], 2 * a[1], 2 * a[2]}, {2 * b[0], 2 * b[1], 2 * b[2]}, n};
  const long double rhs[3] = {ldot(a, a) + r0 * r0 - r1 * r1, ldot(b, b) + r0 * r0 - r2 * r2, 0};
  auto det3 = [](const LVec& x, const LVec& y, const LVec& z) { return ldot(x, lcross(y, z)); };
  const long double D = det3(rows[0], rows[1], rows[2]);
  if (!(std::fabs(D) > 0)) return false;
  LVec c;
  for (int k = 0; k < 3; ++k) {
    LVec m[3] = {rows[0], rows[1], rows[2]};
    for (int r = 0; r < 3; ++r) m[r][k] = rhs[r];
    c[k] = det3(m[0], m[1], m[2]) / D;
  }
  const long double h2 = r0 * r0 - ldot(c, c);
  if (!(h2 > 0)) return false;
  const long double h = std::sqrt(h2), nl = std::sqrt(ldot(n, n));
  for (int k = 0; k < 3; ++k) {
    lo[k] = P0[k] + c[k] - h * n[k] / nl;
    hi[k] = P0[k] + c[k] + h * n[k] / nl;
  }
  return true;
}

/// Checks (A) and (B) for every triangle of the snapshot: the triplet meets,
/// the engine's seed pair equals the independently computed one, and no
/// sphere other than the triangle's own three contains a seed (O(T·V)).
inline Verdict verify_brute_force(const RefinementSnapshot& snap) {
  Verdict v;
  const RefinedSurface& s = snap.surface;
  v.triangles = s.triangles.size();
  for (const Vec3& p : s.vertices)
    if (!is_finite(p)) ++v.non_finite;
  for (double r : s.radius)
    if (!std::isfinite(r) || r < 0) ++v.non_finite;
  std::vector<const SeedPair*> pair_of(s.triangles.size(), nullptr);
  for (const SeedPair& sp : snap.seed_pairs) {
    if (!is_finite(sp.inside) || !is_finite(sp.outside)) ++v.non_finite;
    if (sp.triangle < pair_of.size()) pair_of[sp.triangle] = &sp;
  }
  double scale = 0;
  for (double r : s.radius) scale = std::max(scale, r);
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const auto& tr = s.triangles[t];
    LVec lo, hi;
    if (!pair_of[t] || !brute_seeds(s.vertices[tr[0]], s.radius[tr[0]], s.vertices[tr[1]],
                                    s.radius[tr[1]], s.vertices[tr[2]], s.radius[tr[2]], lo, hi)) {
      ++v.missing_pairs;
      continue;
    }
    const SeedPair& sp = *pair_of[t];
    const LVec in = lv(sp.inside), out = lv(sp.outside);
    long double err = 0;
    for (int k = 0; k < 3; ++k)
      err = std::max(err, std::max(std::fabs(in[k] - lo[k]), std::fabs(out[k] - hi[k])));
    if (err > 1e-9L * scale) ++v.bad_seed_position;
    // Inside = against the outward normal.
    const LVec n = lcross(lsub(lv(s.vertices[tr[1]]), lv(s.vertices[tr[0]])),
                          lsub(lv(s.vertices[tr[2]]), lv(s.vertices[tr[0]])));
    if (!(ldot(lsub(in, out), n) < 0)) ++v.wrong_side;
    for (std::size_t q = 0; q < s.vertices.size(); ++q) {
      if (q == tr[0] || q == tr[1] || q == tr[2] || !(s.radius[q] > 0)) continue;
      const long double r2 = (long double)s.radius[q] * s.radius[q];
      const LVec pq = lv(s.vertices[q]);
      const LVec d1 = lsub(in, pq), d2 = lsub(out, pq);
      if (ldot(d1, d1) <= r2 * (1 + 1e-7L) || ldot(d2, d2) <= r2 * (1 + 1e-7L)) ++v.covered;
    }
  }
  return v;
}

/// Largest distance from a refined vertex to the input surface (brute force).
inline double max_distance_to_input(const RefinementSnapshot& snap, const Domain& d);
/// Closest point on a triangle (independent of the engine's).
inline double point_triangle_distance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Inside the prism: plane distance; else the distance to the nearest edge.
  const Vec3 n = cross(b - a, c - a);
  const double n2 = squared_length(n);
  if (n2 > 0) {
    const Vec3 q = p - n * (dot(p - a, n) / n2);
    const double w0 = dot(cross(b - a, q - a), n), w1 = dot(cross(c - b, q - b), n),
                 w2 = dot(cross(a - c, q - c), n);
    if (w0 >= 0 && w1 >= 0 && w2 >= 0) return distance(p, q);
  }
  auto seg = [&](const Vec3& u, const Vec3& v) {
    const Vec3 e = v - u;
    const double l2 = squared_length(e);
    const double t = l2 > 0 ? std::clamp(dot(p - u, e) / l2, 0.0, 1.0) : 0.0;
    return distance(p, u + e * t);
  };
  return std::min({seg(a, b), seg(b, c), seg(c, a)});
}
inline double max_distance_to_input(const RefinementSnapshot& snap, const Domain& d) {
  double worst = 0;
  const auto& in = d.surface;
  for (const Vec3& p : snap.surface.vertices) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& t : in.triangles)
      best = std::min(
          best, point_triangle_distance(p, in.points[t[0]], in.points[t[1]], in.points[t[2]]));
    worst = std::max(worst, best);
  }
  return worst;
}

/// Input edges that must stay protected: patch boundaries and dihedral > θ.
inline std::vector<std::array<std::uint32_t, 2>> input_feature_edges(const Domain& d,
                                                                     double sharp_deg) {
  const auto& s = d.surface;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> faces;
  for (std::uint32_t t = 0; t < s.triangles.size(); ++t)
    for (int i = 0; i < 3; ++i) {
      std::uint32_t a = s.triangles[t][i], b = s.triangles[t][(i + 1) % 3];
      faces[{std::min(a, b), std::max(a, b)}].push_back(t);
    }
  auto normal = [&](std::uint32_t t) {
    const auto& tr = s.triangles[t];
    return normalized(cross(s.points[tr[1]] - s.points[tr[0]], s.points[tr[2]] - s.points[tr[0]]));
  };
  std::vector<std::array<std::uint32_t, 2>> out;
  for (const auto& [e, f] : faces) {
    if (f.size() != 2) continue;
    const bool patch = s.triangle_patch[f[0]] != s.triangle_patch[f[1]];
    const bool sharp = dot(normal(f[0]), normal(f[1])) < std::cos(sharp_deg * M_PI / 180.0);
    if (patch || sharp) out.push_back({e.first, e.second});
  }
  return out;
}

/// Every input feature edge is covered exactly by a chain of refined
/// protected edges lying on it; returns the number of feature edges that are not.
inline std::size_t broken_feature_chains(const RefinementSnapshot& snap, const Domain& d,
                                         double sharp_deg, double tol) {
  const auto feats = input_feature_edges(d, sharp_deg);
  const auto& P = d.surface.points;
  const auto& V = snap.surface.vertices;
  std::vector<double> covered(feats.size(), 0.0);
  std::size_t stray = 0;
  for (const auto& [u, w] : snap.protected_edges) {
    bool placed = false;
    for (std::size_t f = 0; f < feats.size() && !placed; ++f) {
      const Vec3 a = P[feats[f][0]], b = P[feats[f][1]];
      auto on = [&](const Vec3& x) {
        const Vec3 e = b - a;
        const double t = dot(x - a, e) / squared_length(e);
        return t >= -1e-12 && t <= 1 + 1e-12 && distance(a + e * t, x) <= tol;
      };
      if (on(V[u]) && on(V[w])) {
        covered[f] += distance(V[u], V[w]);
        placed = true;
      }
    }
    if (!placed) ++stray;
  }
  std::size_t broken = stray;
  for (std::size_t f = 0; f < feats.size(); ++f)
    if (std::fabs(covered[f] - distance(P[feats[f][0]], P[feats[f][1]])) > tol) ++broken;
  return broken;
}

}  // namespace urbanvoro::testing

// ------------------------------------------------------------ file domains
#include <filesystem>
#include <stdexcept>

#include "core/io/read.h"

namespace urbanvoro::testing {

/// Reads a test surface and validates it (closed, 2-manifold, oriented
/// with normals out of the fluid); fails loudly when the file is not valid.
inline Domain load_domain(const std::filesystem::path& path) {
  ValidationResult res = validate(read_surface({path}));
  if (!res.valid()) {
    std::string what = "invalid domain " + path.string() + ":";
    for (const auto& d : res.diagnostics.items) what += " " + d.kind;
    throw std::runtime_error(what);
  }
  return std::move(res.domain);
}

}  // namespace urbanvoro::testing

// ------------------------------------------------------------ determinism
#include <gtest/gtest.h>

namespace urbanvoro::testing {

/// Issue 3: the same input and parameters give the same result bit for bit
/// whatever the thread count. Compares two refiners' states: points,
/// triangles, radii, the condition that set each radius, and seed pairs.
inline void expect_identical_states(const Refiner& a, const Refiner& b) {
  const auto sa = a.snapshot(), sb = b.snapshot();
  ASSERT_EQ(sa->surface.vertices.size(), sb->surface.vertices.size());
  EXPECT_EQ(sa->surface.vertices, sb->surface.vertices);
  EXPECT_EQ(sa->surface.triangles, sb->surface.triangles);
  EXPECT_EQ(sa->surface.radius, sb->surface.radius);
  EXPECT_EQ(sa->condition, sb->condition);
  ASSERT_EQ(sa->seed_pairs.size(), sb->seed_pairs.size());
  for (std::size_t k = 0; k < sa->seed_pairs.size(); ++k) {
    EXPECT_EQ(sa->seed_pairs[k].inside, sb->seed_pairs[k].inside);
    EXPECT_EQ(sa->seed_pairs[k].outside, sb->seed_pairs[k].outside);
  }
}

/// Runs `d` to the end with `config` on 1 and on 2 threads; both must
/// converge, in the same iterations, to identical states.
inline void expect_converges_identically_on_one_and_two_threads(const Domain& d,
                                                                CaseConfig config) {
  CaseConfig c1 = config, c2 = config;
  c1.threads = 1;
  c2.threads = 2;
  Refiner a(d, c1), b(d, c2);
  a.run();
  b.run();
  ASSERT_TRUE(a.converged());
  ASSERT_TRUE(b.converged());
  EXPECT_EQ(a.history().size(), b.history().size());
  expect_identical_states(a, b);
}

/// Issue 3's acceptance for one finished run: converged (no uncovered
/// triangle, no covered seed), the seed pairs right by brute force, every
/// vertex on the input within 1e-9 of its diagonal, every sharp or patch
/// edge still a chain of refined edges.
inline void expect_converged_on_the_input(const Refiner& r, const Domain& d,
                                          double sharp_angle_deg) {
  const auto snap = r.snapshot();
  ASSERT_TRUE(r.converged()) << r.stop_reason() << " after " << r.history().size()
                             << " iterations: " << snap->report.triangles << " triangles, "
                             << snap->report.uncovered_triangles << " uncovered, "
                             << snap->report.covered_seeds << " covered seeds";
  const Verdict v = verify_brute_force(*snap);
  EXPECT_TRUE(v.ok()) << "missing pairs " << v.missing_pairs << ", covered " << v.covered
                      << ", misplaced " << v.bad_seed_position << ", wrong side " << v.wrong_side
                      << ", non-finite " << v.non_finite;
  const double D = d.bbox.diagonal();
  EXPECT_LE(max_distance_to_input(*snap, d), 1e-9 * D);
  EXPECT_EQ(broken_feature_chains(*snap, d, sharp_angle_deg, 1e-9 * D), 0u);
}

}  // namespace urbanvoro::testing
