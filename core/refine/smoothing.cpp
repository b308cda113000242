#include "core/refine/smoothing.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/refine/spatial.h"

namespace urbanvoro::refine {

namespace {
constexpr std::uint32_t kNone = UINT32_MAX;
// A ring walk longer than this is not a manifold fan: the vertex stays.
constexpr int kMaxRing = 4096;

enum Outcome : std::uint8_t {
  kStay = 0,
  kMoved,
  kNonFinite,
  kOffSurface,
  kShape,
  kCoverage,
  kEncroach,
};

/// Ordered 1-ring of v: fan triangles (v, ring[k], ring[k+1 mod n]) with the
/// surface's orientation; `chain` gets the neighbours across protected edges.
bool walk_ring(const SmoothingSurface& s, std::uint32_t v, std::vector<std::uint32_t>& ring,
               std::vector<std::uint32_t>& chain, std::vector<std::uint8_t>* link_prot = nullptr) {
  ring.clear();
  chain.clear();
  if (link_prot) link_prot->clear();
  const auto& tris = *s.tris;
  const auto& adj = *s.adj;
  if (v >= s.vtri->size()) return false;
  const std::uint32_t t0 = (*s.vtri)[v];
  if (t0 >= tris.size()) return false;
  std::uint32_t t = t0;
  for (int guard = 0; guard < kMaxRing; ++guard) {
    const auto& tr = tris[t];
    const int i = tr[0] == v ? 0 : (tr[1] == v ? 1 : (tr[2] == v ? 2 : -1));
    if (i < 0) return false;
    const std::uint32_t a = tr[(i + 1) % 3];
    ring.push_back(a);
    if ((*s.prot)[t * 3 + i]) chain.push_back(a);
    if (link_prot) link_prot->push_back((*s.prot)[t * 3 + (i + 1) % 3]);
    const std::uint32_t h = adj[t * 3 + (i + 2) % 3];
    if (h == kNone || h / 3 >= tris.size()) return false;
    t = h / 3;
    if (t == t0) return ring.size() >= 3;
  }
  return false;
}

double corner_angle(const Vec3& p, const Vec3& q, const Vec3& r) {
  const Vec3 u = q - p, w = r - p;
  const double s = length(cross(u, w)), c = dot(u, w);
  if (!(s > 0) || !std::isfinite(s) || !std::isfinite(c)) return 0.0;
  return std::atan2(s, c);
}
}  // namespace

double min_triangle_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  // The smallest angle lies opposite the shortest side (law of sines): one
  // atan2 instead of three (the fan test evaluates this ~12 times per move).
  const double ab = squared_distance(a, b), bc = squared_distance(b, c),
               ca = squared_distance(c, a);
  if (ab <= bc && ab <= ca) return corner_angle(c, a, b);
  if (bc <= ca) return corner_angle(a, b, c);
  return corner_angle(b, c, a);  // also when a length is NaN: corner_angle gives 0
}

bool ring_centroid(const Vec3& p, const Vec3* ring, std::size_t n, Vec3& out) {
  if (n == 0 || !is_finite(p)) return false;
  // Relative to p (rounding scales with the ring, not with the coordinates).
  // Signed areas against the fan's mean normal: the centroid of the ring
  // polygon also when p lies outside its kernel.
  Vec3 normal;
  for (std::size_t k = 0; k < n; ++k) normal += cross(ring[k] - p, ring[(k + 1) % n] - p);
  const Vec3 nn = normalized(normal);
  double area = 0;
  Vec3 moment;
  if (is_finite(nn) && squared_length(nn) > 0.5) {
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3 a = ring[k] - p, b = ring[(k + 1) % n] - p;
      const double w = dot(cross(a, b), nn);
      area += w;
      moment += (a + b) * (w / 3.0);
    }
  }
  if (area > 0 && std::isfinite(area)) {
    const Vec3 c = p + moment / area;
    if (is_finite(c)) {
      out = c;
      return true;
    }
  }
  // No area (collinear or coincident neighbours) or overflow: plain average.
  Vec3 mean;
  for (std::size_t k = 0; k < n; ++k) mean += (ring[k] - p) / static_cast<double>(n);
  const Vec3 c = p + mean;
  if (!is_finite(c)) return false;
  out = c;
  return true;
}

bool fan_move_keeps_shape(const Vec3& p, const Vec3& q, const Vec3* ring, std::size_t n) {
  if (!is_finite(q) || !is_finite(p) || n < 3) return false;
  double old_min = std::numeric_limits<double>::infinity();
  double new_min = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3& a = ring[k];
    const Vec3& b = ring[(k + 1) % n];
    const Vec3 n_old = cross(a - p, b - p), n_new = cross(a - q, b - q);
    const double d = dot(n_old, n_new);
    if (!(d > 0) || !std::isfinite(d)) return false;  // flips or degenerates
    old_min = std::min(old_min, min_triangle_angle(p, a, b));
    new_min = std::min(new_min, min_triangle_angle(q, a, b));
  }
  return new_min >= old_min && new_min > 0;
}

SurfaceSmoother::SurfaceSmoother(const SmoothingPLC& plc) : plc_(plc) {
  const std::uint32_t nr = plc.region_count;
  flat_.assign(nr, 0);
  region_normal_.assign(nr, Vec3{});
  region_origin_.assign(nr, Vec3{});
  std::vector<std::uint8_t> seen(nr, 0);
  const auto& P = *plc.points;
  const auto& T = *plc.triangles;
  const auto& R = *plc.region;
  for (std::size_t t = 0; t < T.size(); ++t) {
    const std::uint32_t r = R[t];
    region_normal_[r] += cross(P[T[t][1]] - P[T[t][0]], P[T[t][2]] - P[T[t][0]]);
    if (!seen[r]) {
      seen[r] = 1;
      region_origin_[r] = P[T[t][0]];
    }
  }
  for (std::uint32_t r = 0; r < nr; ++r) {
    region_normal_[r] = normalized(region_normal_[r]);
    flat_[r] = is_finite(region_normal_[r]) && squared_length(region_normal_[r]) > 0.5;
  }
  // A closed region (a sphere) sums to no normal: curved. Otherwise flat only
  // when every vertex lies on the plane.
  const double tol = 1e-12 * plc.diagonal;
  for (std::size_t t = 0; t < T.size(); ++t) {
    const std::uint32_t r = R[t];
    if (!flat_[r]) continue;
    for (int i = 0; i < 3; ++i)
      if (std::fabs(dot(P[T[t][i]] - region_origin_[r], region_normal_[r])) > tol) flat_[r] = 0;
  }
}

SmoothingReport SurfaceSmoother::smooth(SmoothingSurface& s, const SmoothingParams& params) const {
  SmoothingReport rep;
  if (params.sweeps <= 0) return rep;
  auto& pos = *s.pos;
  const std::size_t n = pos.size();
  const auto& P = *plc_.points;
  const double D = plc_.diagonal;
  const double still = 1e-12 * D;  // moves shorter than this are not made
  const double one_minus_alpha = 1.0 - params.deep_coverage_alpha;
  const std::vector<double>* radius = s.radius && !s.radius->empty() ? s.radius : nullptr;

  // Movable vertices and a greedy colouring (sequential, in index order:
  // deterministic). Neighbours get different colours, so a colour class
  // moves at once, each vertex against fixed neighbours.
  std::vector<std::uint32_t> colour(n, kNone);
  std::vector<std::uint32_t> ring, chain;
  std::vector<std::uint8_t> used_colour;
  std::uint32_t colours = 0;
  for (std::uint32_t v = 0; v < n; ++v) {
    const std::uint8_t k = s.kind[v];
    if (k != kEdgeVertex && k != kFaceVertex) continue;
    if (!walk_ring(s, v, ring, chain)) continue;
    if (k == kEdgeVertex && chain.size() != 2) continue;
    used_colour.assign(colours + 1, 0);
    for (std::uint32_t u : ring)
      if (colour[u] != kNone) used_colour[colour[u]] = 1;
    std::uint32_t c = 0;
    while (used_colour[c]) ++c;
    colour[v] = c;
    colours = std::max(colours, c + 1);
  }
  std::vector<std::uint32_t> start(colours + 1, 0), order;
  for (std::uint32_t v = 0; v < n; ++v)
    if (colour[v] != kNone) ++start[colour[v] + 1];
  for (std::uint32_t c = 0; c < colours; ++c) start[c + 1] += start[c];
  order.resize(start[colours]);
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::uint32_t v = 0; v < n; ++v)
      if (colour[v] != kNone) order[fill[colour[v]]++] = v;
  }

  std::vector<std::uint8_t> outcome(n, kStay);
  std::vector<double> moved_by(n, 0.0);

  // The move of one vertex; writes only pos[v] and param[v].
  auto move_vertex = [&](std::uint32_t v, std::vector<std::uint32_t>& rg,
                         std::vector<std::uint32_t>& ch, std::vector<std::uint8_t>& lp,
                         std::vector<Vec3>& pts) -> Outcome {
    if (!walk_ring(s, v, rg, ch, &lp)) return kStay;
    pts.resize(rg.size());
    for (std::size_t k = 0; k < rg.size(); ++k) pts[k] = pos[rg[k]];
    const Vec3 p = pos[v];
    Vec3 q;
    double t_new = 0;
    if (s.kind[v] == kEdgeVertex) {
      // Slide along the input edge to the middle of the chain neighbours.
      if (ch.size() != 2) return kStay;
      const std::uint32_t e = (*s.host)[v];
      const auto [ea, eb] = (*plc_.edges)[e];
      auto param_on = [&](std::uint32_t u, double& t) {
        if (s.kind[u] == kEdgeVertex && (*s.host)[u] == e) {
          t = (*s.param)[u];
          return true;
        }
        if (s.kind[u] == kInputVertex && ((*s.host)[u] == ea || (*s.host)[u] == eb)) {
          t = (*s.host)[u] == ea ? 0.0 : 1.0;
          return true;
        }
        return false;
      };
      double t0 = 0, t1 = 0;
      if (!param_on(ch[0], t0) || !param_on(ch[1], t1)) return kStay;
      t_new = 0.5 * (t0 + t1);
      const double lo = std::min(t0, t1), hi = std::max(t0, t1);
      if (!std::isfinite(t_new)) return kNonFinite;
      if (!(t_new > lo && t_new < hi)) return kStay;
      // The refiner's own parameterisation: the vertex is exactly on the edge.
      q = P[ea] + (P[eb] - P[ea]) * t_new;
      if (!is_finite(q)) return kNonFinite;
    } else {
      Vec3 c;
      if (!ring_centroid(p, pts.data(), pts.size(), c)) return kNonFinite;
      const std::uint32_t r = (*s.host)[v];
      if (region_is_flat(r)) {
        // Flat boundaries (§4.2.4): the centroid of coplanar points; the
        // plane projection only removes rounding. The fan test below keeps q
        // inside the ring, hence inside the region.
        const Vec3& nr = region_normal_[r];
        q = c - nr * dot(c - region_origin_[r], nr);
      } else {
        // Curved boundaries: tangential part of the move, then back onto
        // the input triangles of the same smooth region (§2.6: the normal
        // part of a centroid move is shrinkage).
        Vec3 normal;
        for (std::size_t k = 0; k < pts.size(); ++k)
          normal += cross(pts[k] - p, pts[(k + 1) % pts.size()] - p);
        const Vec3 nn = normalized(normal);
        Vec3 d = c - p;
        if (is_finite(nn) && squared_length(nn) > 0.5) d = d - nn * dot(d, nn);
        const Vec3 target = p + d;
        if (!is_finite(target)) return kNonFinite;
        const auto hit =
            plc_.tree->closest(target, [&](std::uint32_t t) { return (*plc_.region)[t] == r; });
        if (hit.triangle == kNone || !is_finite(hit.point)) return kNonFinite;
        // A projection far from the target means the target left the region
        // (a thin part, the other side of a cylinder): no move.
        if (std::sqrt(hit.sqdist) > 0.5 * length(d) + 1e-12 * D) return kOffSurface;
        q = hit.point;
      }
      if (!is_finite(q)) return kNonFinite;
    }
    const double step = distance(p, q);
    if (!(step > still)) return kStay;
    if (!fan_move_keeps_shape(p, q, pts.data(), pts.size())) return kShape;
    // Ruppert's encroachment rule, which the refiner's insertion follows
    // (refiner.cpp, split()): no vertex may newly enter the diametral ball of
    // a protected edge. Without it, smoothing pulled face vertices towards
    // protected edges of faceted curved regions, where the spheres of the
    // two sides limit each other (C2) and shrank to the radius floor
    // (measured on u.off: not converged, 11 424 triangles, against 5 234
    // without smoothing).
    auto in_ball = [](const Vec3& x, const Vec3& a, const Vec3& b) {
      return squared_distance(x, (a + b) * 0.5) < 0.25 * squared_distance(a, b);
    };
    const std::size_t nr = rg.size();
    if (s.kind[v] == kFaceVertex) {
      for (std::size_t k = 0; k < nr; ++k) {
        if (!lp[k]) continue;
        const Vec3 &a = pts[k], &b = pts[(k + 1) % nr];
        if (in_ball(q, a, b) && !in_ball(p, a, b)) return kEncroach;
      }
    } else {
      for (std::uint32_t c : ch)
        for (std::size_t k = 0; k < nr; ++k) {
          if (rg[k] == ch[0] || rg[k] == ch[1]) continue;
          if (in_ball(pts[k], q, pos[c]) && !in_ball(pts[k], p, pos[c])) return kEncroach;
        }
    }
    if (s.kind[v] == kFaceVertex) {
      // C1 (§3.2.3): a sphere must not reach a surface that is not co-smooth,
      // so moving closer to one shrinks it. Within the sphere's reach (its
      // last radius, else the longest ring edge) a move may not get closer.
      double reach = 0;
      if (radius && v < radius->size()) reach = (*radius)[v];
      if (!(reach > 0))
        for (const Vec3& x : pts) reach = std::max(reach, distance(x, p));
      const std::uint32_t r = (*s.host)[v];
      auto other = [&](std::uint32_t t) { return (*plc_.region)[t] != r; };
      const auto hq = plc_.tree->closest(q, other, reach * reach);
      if (hq.triangle != kNone) {
        const auto hp = plc_.tree->closest(p, other, reach * reach);
        if (hq.sqdist < hp.sqdist) return kEncroach;
      }
    }
    if (radius) {
      // §6.1: never drift (deeper) into a neighbour's α-deep ball.
      for (std::uint32_t u : rg) {
        if (u >= radius->size()) continue;
        const double deep = one_minus_alpha * (*radius)[u];
        const double dq = distance(q, pos[u]);
        if (!std::isfinite(deep)) return kCoverage;
        if (dq < deep && dq < distance(p, pos[u])) return kCoverage;
      }
    }
    pos[v] = q;
    if (s.kind[v] == kEdgeVertex) (*s.param)[v] = t_new;
    moved_by[v] = step;
    return kMoved;
  };

  for (int sweep = 0; sweep < params.sweeps; ++sweep) {
    std::size_t moved_this_sweep = 0;
    for (std::uint32_t c = 0; c < colours; ++c) {
      const std::uint32_t b = start[c], e = start[c + 1];
      tbb::parallel_for(tbb::blocked_range<std::uint32_t>(b, e, 512),
                        [&](const tbb::blocked_range<std::uint32_t>& range) {
                          std::vector<std::uint32_t> rg, ch;
                          std::vector<std::uint8_t> lp;
                          std::vector<Vec3> pts;
                          for (std::uint32_t k = range.begin(); k != range.end(); ++k) {
                            const std::uint32_t v = order[k];
                            outcome[v] = move_vertex(v, rg, ch, lp, pts);
                          }
                        });
      for (std::uint32_t k = b; k < e; ++k) {
        const std::uint32_t v = order[k];
        switch (outcome[v]) {
          case kMoved:
            ++rep.moved;
            ++moved_this_sweep;
            rep.max_move = std::max(rep.max_move, moved_by[v]);
            break;
          case kNonFinite:
            ++rep.rejected_non_finite;
            break;
          case kOffSurface:
            ++rep.rejected_off_surface;
            break;
          case kShape:
            ++rep.rejected_shape;
            break;
          case kCoverage:
            ++rep.rejected_coverage;
            break;
          case kEncroach:
            ++rep.rejected_encroaching;
            break;
          default:
            break;
        }
      }
    }
    if (moved_this_sweep == 0) break;
  }
  return rep;
}

}  // namespace urbanvoro::refine
