// What assembly cleans after the exact coincidences (issue 5, "Clean what is
// left"): detecting raw City4CFD output, closing small planar gaps, and
// collapsing edges far below the feature size. Topology by sorted key arrays;
// no CGAL here (compile time).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <numeric>
#include <unordered_map>

#include "core/assemble/assemble.h"
#include "core/util/topology.h"

namespace urbanvoro {
namespace {

constexpr double kPi = 3.14159265358979323846;

BoundingBox bbox_of(const std::vector<Vec3>& p) {
  BoundingBox b;
  for (const auto& x : p) b.add(x);
  return b;
}

Vec3 face_normal_raw(const std::vector<Vec3>& P, const Triangle& t) {
  return cross(P[t[1]] - P[t[0]], P[t[2]] - P[t[0]]);
}

double smallest_angle_deg(const std::vector<Vec3>& P, const Triangle& t) {
  double best = 180;
  for (int k = 0; k < 3; ++k) {
    const Vec3 a = P[t[(k + 1) % 3]] - P[t[k]], b = P[t[(k + 2) % 3]] - P[t[k]];
    const double la = length(a), lb = length(b);
    if (la == 0 || lb == 0) return 0;
    const double c = std::clamp(dot(a, b) / (la * lb), -1.0, 1.0);
    best = std::min(best, std::acos(c) * 180 / kPi);
  }
  return best;
}

void edge_and_angle_extremes(const TriangleSoup& s, double& shortest, double& smallest_angle) {
  shortest = INFINITY;
  smallest_angle = 180;
  for (const auto& t : s.triangles) {
    for (int k = 0; k < 3; ++k)
      shortest = std::min(shortest, length(s.points[t[(k + 1) % 3]] - s.points[t[k]]));
    smallest_angle = std::min(smallest_angle, smallest_angle_deg(s.points, t));
  }
  if (s.triangles.empty()) shortest = 0;
}

double volume_of(const TriangleSoup& s) {
  double v = 0;
  for (const auto& t : s.triangles)
    v += dot(s.points[t[0]], cross(s.points[t[1]], s.points[t[2]])) / 6.0;
  return v;
}

}  // namespace

RawInputSigns detect_raw_city4cfd(const TriangleSoup& soup) {
  // Points are compared by coordinate, not index: City4CFD's grouped OBJ
  // repeats vertices per group and its output_separately set numbers each
  // file on its own.
  const auto& P = soup.points;
  std::vector<std::uint32_t> order(P.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    if (P[a].x != P[b].x) return P[a].x < P[b].x;
    if (P[a].y != P[b].y) return P[a].y < P[b].y;
    return P[a].z < P[b].z;
  });
  std::vector<std::uint32_t> rep(P.size());
  for (std::size_t i = 0; i < order.size();) {
    std::size_t j = i;
    while (j < order.size() && P[order[j]] == P[order[i]]) ++j;
    for (std::size_t k = i; k < j; ++k) rep[order[k]] = order[i];
    i = j;
  }
  std::vector<Triangle> keys;
  keys.reserve(soup.triangles.size());
  for (const auto& t : soup.triangles) {
    bool ok = true;
    Triangle k;
    for (int c = 0; c < 3; ++c) {
      if (t[c] >= P.size()) ok = false;
      k[c] = ok ? rep[t[c]] : 0;
    }
    if (!ok) continue;  // validation names bad indices
    std::sort(k.begin(), k.end());
    if (k[0] == k[1] || k[1] == k[2]) continue;  // degenerate: validation's business
    keys.push_back(k);
  }
  std::sort(keys.begin(), keys.end());
  RawInputSigns signs;
  for (std::size_t i = 0; i < keys.size();) {
    std::size_t j = i + 1;
    while (j < keys.size() && keys[j] == keys[i]) ++j;
    if (j - i > 1) signs.coincident_faces += j - i;
    i = j;
  }
  return signs;
}

// ---------------------------------------------------------------------------
// Planar gaps (LoD2.2's open ground edges).

std::vector<HoleReport> close_planar_holes(TriangleSoup& soup, int max_edges,
                                           const std::string& where, std::size_t* faces_added,
                                           bool height_field) {
  std::vector<HoleReport> holes;
  if (faces_added) *faces_added = 0;
  const auto& P = soup.points;
  const double diag = bbox_of(P).diagonal();
  // Directed edges; an undirected edge used once is open, and the gap runs
  // against the face's direction there.
  std::unordered_map<std::uint64_t, std::uint32_t> use;
  auto count_uses = [&] {
    use.clear();
    use.reserve(3 * soup.triangles.size());
    for (const auto& t : soup.triangles)
      for (int k = 0; k < 3; ++k) ++use[edge_key(t[k], t[(k + 1) % 3])];
  };
  count_uses();
  if (height_field) {
    // A loose triangle (no edge shared with another face) lying on the
    // terrain: LoD2.2 has one over a fold of the terrain near a building.
    // It bounds no gap; it is removed (and reported).
    std::vector<char> loose(soup.triangles.size(), 0);
    bool any = false;
    for (std::size_t f = 0; f < soup.triangles.size(); ++f) {
      const auto& t = soup.triangles[f];
      loose[f] = use[edge_key(t[0], t[1])] == 1 && use[edge_key(t[1], t[2])] == 1 &&
                 use[edge_key(t[2], t[0])] == 1;
      any |= loose[f] != 0;
    }
    if (any) {
      soup.remove_triangles_if([&](std::size_t f) {
        if (!loose[f]) return false;
        const auto& t = soup.triangles[f];
        HoleReport h;
        h.where = where;
        h.edges = 3;
        h.location = (P[t[0]] + P[t[1]] + P[t[2]]) / 3.0 + soup.origin;
        for (int e = 0; e < 3; ++e) {
          h.perimeter += length(P[t[(e + 1) % 3]] - P[t[e]]);
          h.extent = std::max(h.extent, length(P[t[e]] + soup.origin - h.location));
        }
        h.closed = true;
        h.closed_as = "loose face removed";
        holes.push_back(h);
        return true;
      });
      count_uses();
    }
  }
  std::unordered_multimap<std::uint32_t, std::pair<std::uint32_t, std::uint32_t>>
      next;  // v -> (w, face)
  std::size_t open = 0;
  for (std::uint32_t f = 0; f < soup.triangles.size(); ++f) {
    const auto& t = soup.triangles[f];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      if (use[edge_key(a, b)] != 1) continue;
      next.emplace(b, std::make_pair(a, f));  // hole half-edge b -> a
      ++open;
    }
  }
  if (open == 0) return holes;
  const double plane_tol = 1e-6 * diag;
  std::unordered_map<std::uint64_t, char> taken;  // hole half-edges traced
  auto hkey = [](std::uint32_t a, std::uint32_t b) {
    return (static_cast<std::uint64_t>(a) << 32) | b;
  };
  // A crack of the terrain (City4CFD LoD2.2: the rims of a gap under a
  // building run within millimetres of each other and cross, so no fill
  // exists): stitch it, rim point onto the other rim's edge (the face is
  // split there) or onto a point of it (merged), within zip_tol. Returns
  // false (and changes nothing) unless every vertex of the gap lies within
  // zip_tol of the line through its two farthest points; else `rest` gets
  // what remains open (loops with their faces), usually nothing.
  const double zip_tol = 1e-4 * diag;
  auto stitch_crack =
      [&](std::vector<std::uint32_t> L, std::vector<std::uint32_t> Fh,
          std::vector<std::pair<std::vector<std::uint32_t>, std::vector<std::uint32_t>>>& rest) {
        std::size_t far_a = 0, far_b = 0;
        double far = -1;
        for (std::size_t i = 0; i < L.size(); ++i)
          for (std::size_t j = i + 1; j < L.size(); ++j) {
            const double d = length(P[L[i]] - P[L[j]]);
            if (d > far) far = d, far_a = i, far_b = j;
          }
        auto seg_dist = [&](const Vec3& x, const Vec3& a, const Vec3& b, double* t) {
          const Vec3 ab = b - a;
          const double l2 = dot(ab, ab);
          const double s = l2 > 0 ? std::clamp(dot(x - a, ab) / l2, 0.0, 1.0) : 0.0;
          if (t) *t = s;
          return length(x - (a + ab * s));
        };
        for (auto x : L)
          if (seg_dist(P[x], P[L[far_a]], P[L[far_b]], nullptr) > zip_tol) return false;
        std::vector<Triangle> tris = soup.triangles;
        std::vector<std::uint32_t> patch = soup.triangle_patch;
        std::vector<SourceLocation> source = soup.triangle_source;
        const bool have_source = source.size() == tris.size();
        for (int guard = 0; guard < 4 * static_cast<int>(L.size()) + 16; ++guard) {
          bool changed = false;
          // A rim point inside another rim edge: split that edge's face there.
          for (std::size_t i = 0; i < L.size() && !changed; ++i) {
            const std::uint32_t a = L[i], b = L[(i + 1) % L.size()];
            const double len = length(P[b] - P[a]);
            for (std::size_t j = 0; j < L.size() && !changed; ++j) {
              const std::uint32_t v = L[j];
              if (v == a || v == b) continue;
              double t = 0;
              const double d = seg_dist(P[v], P[a], P[b], &t);
              if (d > zip_tol || t * len <= zip_tol || (1 - t) * len <= zip_tol) continue;
              // The face along this rim edge (found afresh: stitching a
              // neighbouring crack may have split the one traced).
              std::uint32_t face = UINT32_MAX;
              int k = 0;
              for (std::uint32_t g = 0; g < tris.size() && face == UINT32_MAX; ++g)
                for (int e = 0; e < 3; ++e)
                  if (tris[g][e] == b && tris[g][(e + 1) % 3] == a) {
                    face = g;
                    k = e;
                    break;
                  }
              if (face == UINT32_MAX) return false;
              Fh[i] = face;
              Triangle& f = tris[face];
              const std::uint32_t c = f[(k + 2) % 3];
              f = {b, v, c};
              tris.push_back({v, a, c});
              patch.push_back(patch[Fh[i]]);
              if (have_source) source.push_back(source[Fh[i]]);
              const std::uint32_t nf = static_cast<std::uint32_t>(tris.size() - 1);
              const std::uint32_t of = Fh[i];
              // Hole edges a -> v (new face) and v -> b (old face).
              L.insert(L.begin() + static_cast<std::ptrdiff_t>(i + 1), v);
              Fh[i] = nf;
              Fh.insert(Fh.begin() + static_cast<std::ptrdiff_t>(i + 1), of);
              // Another rim edge of the split face may now be the new face's.
              auto has = [&](std::uint32_t face, std::uint32_t x, std::uint32_t y) {
                const auto& t = tris[face];
                for (int e = 0; e < 3; ++e)
                  if (t[e] == x && t[(e + 1) % 3] == y) return true;
                return false;
              };
              for (std::size_t q = 0; q < L.size(); ++q)
                if (Fh[q] == of && !has(of, L[(q + 1) % L.size()], L[q])) Fh[q] = nf;
              changed = true;
            }
          }
          // Two rim points closer than zip_tol: merge the second into the first.
          for (std::size_t i = 0; i < L.size() && !changed; ++i)
            for (std::size_t j = 0; j < L.size() && !changed; ++j) {
              const std::uint32_t v = L[i], w = L[j];
              if (v == w || length(P[v] - P[w]) > zip_tol) continue;
              for (auto& t : tris)
                for (auto& x : t)
                  if (x == w) x = v;
              for (auto& x : L)
                if (x == w) x = v;
              // A rim edge v -> w that collapsed leaves the loop.
              for (std::size_t k = 0; k < L.size() && L.size() > 1;) {
                if (L[k] == L[(k + 1) % L.size()]) {
                  L.erase(L.begin() + static_cast<std::ptrdiff_t>(k));
                  Fh.erase(Fh.begin() + static_cast<std::ptrdiff_t>(k));
                } else {
                  ++k;
                }
              }
              changed = true;
            }
          if (!changed) break;
        }
        // Faces whose edge collapsed go (an edge collapse: the two other
        // edges of such a face become one).
        std::vector<std::uint32_t> remap(tris.size(), UINT32_MAX);
        {
          std::size_t k = 0;
          for (std::size_t f = 0; f < tris.size(); ++f) {
            const auto& t = tris[f];
            if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
            remap[f] = static_cast<std::uint32_t>(k);
            tris[k] = tris[f];
            patch[k] = patch[f];
            if (have_source) source[k] = source[f];
            ++k;
          }
          tris.resize(k);
          patch.resize(k);
          if (have_source) source.resize(k);
          std::uint32_t any = 0;
          for (auto f : Fh)
            if (remap[f] != UINT32_MAX) any = remap[f];
          for (auto& f : Fh) f = remap[f] != UINT32_MAX ? remap[f] : any;
        }
        // What is left: the loop split where it passes a point twice; a loop of
        // two opposite edges is stitched.
        std::vector<std::pair<std::uint32_t, std::uint32_t>> stack;  // (from, face)
        std::unordered_map<std::uint32_t, std::size_t> at;
        auto emit = [&](std::size_t from) {
          std::vector<std::uint32_t> l, fs;
          for (std::size_t k = from; k < stack.size(); ++k) {
            l.push_back(stack[k].first);
            fs.push_back(stack[k].second);
          }
          if (l.size() > 2) rest.emplace_back(l, fs);
        };
        for (std::size_t i = 0; i < L.size(); ++i) {
          const std::uint32_t v = L[i];
          auto it = at.find(v);
          if (it != at.end()) {
            const std::size_t p = it->second;
            emit(p);
            for (std::size_t k = p; k < stack.size(); ++k) at.erase(stack[k].first);
            stack.resize(p);
          }
          at[v] = stack.size();
          stack.emplace_back(v, Fh[i]);
        }
        emit(0);
        soup.triangles = std::move(tris);
        soup.triangle_patch = std::move(patch);
        if (have_source) soup.triangle_source = std::move(source);
        return true;
      };

  std::function<void(const std::vector<std::uint32_t>&, const std::vector<std::uint32_t>&, bool,
                     int)>
      close_one;
  close_one = [&](const std::vector<std::uint32_t>& loop,
                  const std::vector<std::uint32_t>& loop_faces, bool closed, int depth) {
    HoleReport h;
    h.where = where;
    h.edges = loop_faces.size();
    Vec3 c{};
    for (auto x : loop) c += P[x];
    c = c / static_cast<double>(loop.size());
    h.location = c + soup.origin;
    Vec3 n{};  // Newell's normal: the loop's plane, oriented with the loop
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const Vec3& a = P[loop[i]];
      const Vec3& b = P[loop[(i + 1) % loop.size()]];
      if (closed || i + 1 < loop.size()) h.perimeter += length(b - a);
      n += cross(a, b);
      h.extent = std::max(h.extent, length(a - c));
    }
    const double nl = length(n);
    if (nl > 0) n = n / nl;
    for (auto x : loop) h.plane_deviation = std::max(h.plane_deviation, std::abs(dot(P[x] - c, n)));
    auto refuse = [&](const std::string& why) {
      h.what = why;
      holes.push_back(h);
    };
    if (!closed) {
      std::vector<std::string> names;
      for (auto f : loop_faces) names.push_back(soup.patch_names[soup.triangle_patch[f]]);
      std::sort(names.begin(), names.end());
      names.erase(std::unique(names.begin(), names.end()), names.end());
      std::string list;
      for (const auto& x : names) list += (list.empty() ? "" : ", ") + x;
      refuse(std::to_string(loop_faces.size()) + " open edges of " + list +
             " that do not form a loop: the parts are not stitched there (a point of one part "
             "lies on an edge of the other, or a face is missing next to a non-manifold point)");
      return;
    }
    if (max_edges <= 0 || static_cast<int>(loop.size()) > max_edges) {
      refuse("larger than close_holes_max_edges (" + std::to_string(max_edges) + ")");
      return;
    }
    // Ear clipping of the loop's 2-D image; the new faces run along the
    // loop, so every open edge gets its opposite half-edge, whatever the
    // image's orientation.
    auto ear_clip = [&](const std::vector<double>& X, const std::vector<double>& Y,
                        std::vector<Triangle>& fill) {
      fill.clear();
      double area2 = 0;
      for (std::size_t i = 0; i < loop.size(); ++i) {
        const std::size_t j = (i + 1) % loop.size();
        area2 += X[i] * Y[j] - X[j] * Y[i];
      }
      if (area2 == 0) return false;
      const double sgn = area2 > 0 ? 1.0 : -1.0;
      auto cross2 = [&](std::size_t a, std::size_t b, std::size_t q) {
        return sgn * ((X[b] - X[a]) * (Y[q] - Y[a]) - (Y[b] - Y[a]) * (X[q] - X[a]));
      };
      const double area_tol = 1e-12 * h.extent * h.extent;
      std::vector<std::size_t> idx(loop.size());
      std::iota(idx.begin(), idx.end(), std::size_t{0});
      while (idx.size() > 3) {
        bool clipped = false;
        for (std::size_t i = 0; i < idx.size() && !clipped; ++i) {
          const std::size_t a = idx[(i + idx.size() - 1) % idx.size()], b = idx[i],
                            q = idx[(i + 1) % idx.size()];
          if (cross2(a, b, q) <= area_tol) continue;  // reflex or flat
          bool inside = false;
          for (std::size_t r : idx) {
            if (r == a || r == b || r == q) continue;
            if (cross2(a, b, r) >= 0 && cross2(b, q, r) >= 0 && cross2(q, a, r) >= 0) {
              inside = true;
              break;
            }
          }
          if (inside) continue;
          fill.push_back({loop[a], loop[b], loop[q]});
          idx.erase(idx.begin() + static_cast<std::ptrdiff_t>(i));
          clipped = true;
        }
        if (!clipped) return false;
      }
      if (cross2(idx[0], idx[1], idx[2]) <= area_tol) return false;
      fill.push_back({loop[idx[0]], loop[idx[1]], loop[idx[2]]});
      return true;
    };
    // The faces along the gap face this way; a fill facing the other way
    // would lie on them (the open edges then bound an overlap, not a gap).
    Vec3 along{};
    for (auto f : loop_faces) {
      const Vec3 fn = face_normal_raw(P, soup.triangles[f]);
      const double l = length(fn);
      if (l > 0) along += fn / l;
    }
    std::vector<Triangle> fill;
    const bool planar =
        nl > 0 && h.plane_deviation <= std::max(plane_tol, 0.01 * h.extent) && dot(n, along) > 0;
    bool done = false;
    if (planar) {
      // In the loop's plane (Newell's normal).
      Vec3 u = std::abs(n.x) < 0.9 ? cross(n, Vec3{1, 0, 0}) : cross(n, Vec3{0, 1, 0});
      u = u / length(u);
      const Vec3 vv = cross(n, u);
      std::vector<double> X(loop.size()), Y(loop.size());
      for (std::size_t i = 0; i < loop.size(); ++i) {
        X[i] = dot(P[loop[i]] - c, u);
        Y[i] = dot(P[loop[i]] - c, vv);
      }
      done = ear_clip(X, Y, fill);
      if (done) h.closed_as = "plane";
    }
    if (!done && height_field) {
      // Terrain is a height field: a gap in it is a simple polygon seen from
      // above even when it is a crack a few centimetres wide (whose best
      // plane is ill-defined) or not flat. The fill interpolates its rim.
      std::vector<double> X(loop.size()), Y(loop.size());
      for (std::size_t i = 0; i < loop.size(); ++i) {
        X[i] = P[loop[i]].x - c.x;
        Y[i] = P[loop[i]].y - c.y;
      }
      double area2 = 0;
      for (std::size_t i = 0; i < loop.size(); ++i) {
        const std::size_t j = (i + 1) % loop.size();
        area2 += X[i] * Y[j] - X[j] * Y[i];
      }
      done = area2 * along.z > 0 && ear_clip(X, Y, fill);
      if (done) h.closed_as = "height field";
    }
    if (!done && depth == 0) {
      std::vector<std::pair<std::vector<std::uint32_t>, std::vector<std::uint32_t>>> rest;
      if (stitch_crack(loop, loop_faces, rest)) {
        h.closed = true;
        h.closed_as = "stitched crack";
        holes.push_back(h);
        for (const auto& [l, fs] : rest) close_one(l, fs, true, depth + 1);
        return;
      }
    }
    if (!done) {
      const bool flat = nl > 0 && h.plane_deviation <= std::max(plane_tol, 0.01 * h.extent);
      char tol[32];
      std::snprintf(tol, sizeof tol, "%.3g", zip_tol);
      if (flat && dot(n, along) <= 0)
        refuse(std::string("its rims cross (a fill would face against the faces around it) and it "
                           "is not a crack narrower than ") +
               tol + " that could be stitched");
      else if (!flat)
        refuse("not planar (points up to " + std::to_string(h.plane_deviation) +
               " from their best plane)" +
               (height_field ? " and not a simple polygon seen from above" : ""));
      else
        refuse("not a simple polygon in its plane (no triangulation without folding)");
      return;
    }
    std::map<std::uint32_t, std::size_t> patch_count;
    for (auto f : loop_faces) ++patch_count[soup.triangle_patch[f]];
    std::uint32_t patch = patch_count.begin()->first;
    for (const auto& [p, k] : patch_count)
      if (k > patch_count[patch]) patch = p;
    const bool have_source = soup.triangle_source.size() == soup.triangles.size();
    for (const auto& t : fill) {
      soup.triangles.push_back(t);
      soup.triangle_patch.push_back(patch);
      if (have_source) soup.triangle_source.push_back(soup.triangle_source[loop_faces[0]]);
    }
    if (faces_added) *faces_added += fill.size();
    h.closed = true;
    holes.push_back(h);
  };

  std::vector<std::uint32_t> starts;
  for (const auto& [v, wf] : next) starts.push_back(v);
  std::sort(starts.begin(), starts.end());
  starts.erase(std::unique(starts.begin(), starts.end()), starts.end());
  for (std::uint32_t s0 : starts) {
    auto range = next.equal_range(s0);
    for (auto it0 = range.first; it0 != range.second; ++it0) {
      if (taken.count(hkey(s0, it0->second.first))) continue;
      // Trace a closed walk along the gap; where the gap touches itself (two
      // ways on at a vertex) the walk is split there into simple loops.
      std::vector<std::array<std::uint32_t, 3>> walk;  // (from, to, face of the open edge)
      bool closed = false;
      std::uint32_t v = s0, w = it0->second.first;
      walk.push_back({s0, w, it0->second.second});
      taken[hkey(s0, w)] = 1;
      for (std::size_t guard = 0; guard <= open; ++guard) {
        if (w == s0) {
          closed = true;
          break;
        }
        v = w;
        auto r = next.equal_range(v);
        std::uint32_t nw = UINT32_MAX, nf = 0;
        for (auto it = r.first; it != r.second; ++it)
          if (!taken.count(hkey(v, it->second.first))) {
            nw = it->second.first;
            nf = it->second.second;
            break;
          }
        if (nw == UINT32_MAX) break;
        taken[hkey(v, nw)] = 1;
        walk.push_back({v, nw, nf});
        w = nw;
      }
      std::vector<std::vector<std::array<std::uint32_t, 3>>> cycles;
      if (closed) {
        std::vector<std::array<std::uint32_t, 3>> stack;
        std::unordered_map<std::uint32_t, std::size_t> at;  // vertex -> stack index of edge from it
        for (const auto& e : walk) {
          auto f = at.find(e[0]);
          if (f != at.end()) {
            // stack[p ..] runs from e[0] back to e[0]: one simple loop.
            const std::size_t p = f->second;
            cycles.emplace_back(stack.begin() + static_cast<std::ptrdiff_t>(p), stack.end());
            for (std::size_t k = p; k < stack.size(); ++k) at.erase(stack[k][0]);
            stack.resize(p);
          }
          at[e[0]] = stack.size();
          stack.push_back(e);
        }
        if (!stack.empty()) cycles.push_back(stack);
      } else {
        cycles.push_back(walk);
      }
      for (const auto& cyc : cycles) {
        std::vector<std::uint32_t> loop, loop_faces;
        for (const auto& e : cyc) {
          loop.push_back(e[0]);
          loop_faces.push_back(e[2]);
        }
        if (!closed) loop.push_back(cyc.back()[1]);  // an open chain keeps its last point
        close_one(loop, loop_faces, closed, 0);
      }
    }
  }
  return holes;
}

// ---------------------------------------------------------------------------
// Short edges (needles, slivers' short sides).

CollapseReport collapse_short_edges(TriangleSoup& surface, double max_length,
                                    double sharp_angle_deg, const ValidationOptions& validation,
                                    ValidationResult* validated, double corner_length) {
  CollapseReport rep;
  rep.max_length = max_length;
  edge_and_angle_extremes(surface, rep.shortest_edge_before, rep.smallest_angle_deg_before);
  rep.shortest_edge_after = rep.shortest_edge_before;
  rep.smallest_angle_deg_after = rep.smallest_angle_deg_before;
  if (!(max_length > 0) || surface.triangles.empty()) return rep;
  const double volume_before = volume_of(surface);

  TriangleSoup work = surface;
  auto& T = work.triangles;
  const auto& P = work.points;
  const std::size_t nv = P.size();
  std::vector<char> dead(T.size(), 0);
  // Vertex -> faces (kept current as faces change).
  std::vector<std::vector<std::uint32_t>> vf(nv);
  for (std::uint32_t f = 0; f < T.size(); ++f)
    for (auto v : T[f]) vf[v].push_back(f);

  const double cos_sharp = std::cos(sharp_angle_deg * kPi / 180);
  // A collapse may tilt a face by at most this much (so no new sharp edge
  // appears and the surface stays where it was to within the edge length).
  const double cos_tilt = std::cos(2.0 * kPi / 180);

  auto unit_normal = [&](const Triangle& t) {
    const Vec3 n = face_normal_raw(P, t);
    const double l = length(n);
    return l > 0 ? n / l : Vec3{};
  };
  // The two live faces of edge {a, b} (closed 2-manifold input).
  auto edge_faces = [&](std::uint32_t a, std::uint32_t b, std::uint32_t out[2]) {
    int k = 0;
    for (auto f : vf[a]) {
      if (dead[f]) continue;
      const auto& t = T[f];
      if (t[0] == b || t[1] == b || t[2] == b) {
        if (k < 2) out[k] = f;
        ++k;
      }
    }
    return k;
  };
  auto is_feature = [&](std::uint32_t a, std::uint32_t b) {
    std::uint32_t f[2];
    if (edge_faces(a, b, f) != 2) return true;
    if (work.triangle_patch[f[0]] != work.triangle_patch[f[1]]) return true;
    return dot(unit_normal(T[f[0]]), unit_normal(T[f[1]])) < cos_sharp;
  };
  auto neighbours = [&](std::uint32_t v) {
    std::vector<std::uint32_t> n;
    for (auto f : vf[v]) {
      if (dead[f]) continue;
      for (auto w : T[f])
        if (w != v) n.push_back(w);
    }
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
    return n;
  };
  // Feature edges at v, as the other endpoints.
  auto feature_neighbours = [&](std::uint32_t v) {
    std::vector<std::uint32_t> out;
    for (auto w : neighbours(v))
      if (is_feature(v, w)) out.push_back(w);
    return out;
  };
  auto point_segment = [](const Vec3& p, const Vec3& a, const Vec3& b) {
    const Vec3 ab = b - a;
    const double l2 = dot(ab, ab);
    const double s = l2 > 0 ? std::clamp(dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
    return length(p - (a + ab * s));
  };
  const double line_tol = 1e-6 * bbox_of(P).diagonal();

  // May `b` move onto `a` (edge a–b)? Feature rule first, then geometry and
  // the link condition (the collapse keeps a 2-manifold).
  auto can_move = [&](std::uint32_t b, std::uint32_t a, bool& feature_block) -> bool {
    feature_block = false;
    // An edge shorter than corner_length may move a corner or leave a
    // feature line: by less than that, far below any accuracy.
    const bool free = length(P[a] - P[b]) < corner_length;
    const auto fb = free ? std::vector<std::uint32_t>{} : feature_neighbours(b);
    if (!fb.empty()) {
      // b lies on a feature line: it may only slide along it, onto a, and
      // only where the line runs straight through b (it then stays put).
      if (fb.size() != 2 || (fb[0] != a && fb[1] != a)) {
        feature_block = true;
        return false;
      }
      const std::uint32_t c = fb[0] == a ? fb[1] : fb[0];
      if (point_segment(P[b], P[a], P[c]) > line_tol) {
        feature_block = true;
        return false;
      }
    }
    // Link condition: a and b share exactly the two opposite vertices.
    const auto na = neighbours(a), nb = neighbours(b);
    std::vector<std::uint32_t> common;
    std::set_intersection(na.begin(), na.end(), nb.begin(), nb.end(), std::back_inserter(common));
    if (common.size() != 2) return false;
    std::uint32_t ef[2];
    if (edge_faces(a, b, ef) != 2) return false;
    // Faces of b that remain: a replaces b; none may flip, tilt or vanish.
    for (auto f : vf[b]) {
      if (dead[f] || f == ef[0] || f == ef[1]) continue;
      Triangle t = T[f];
      const Vec3 n0 = unit_normal(t);
      for (auto& x : t)
        if (x == b) x = a;
      const Vec3 raw = face_normal_raw(P, t);
      const double l = length(raw);
      if (!(l > 0)) return false;
      // Not thinner than the sliver it replaces: area relative to the
      // squared longest edge must stay meaningful.
      double longest = 0;
      for (int k = 0; k < 3; ++k) longest = std::max(longest, length(P[t[(k + 1) % 3]] - P[t[k]]));
      if (l < 1e-12 * longest * longest) return false;
      if (dot(raw / l, n0) < cos_tilt) return false;
    }
    return true;
  };

  // Shortest candidates first, so a cluster of tiny edges shrinks to one point.
  std::vector<std::pair<double, std::uint64_t>> cand;
  for (const auto& t : T)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      if (a < b) {
        const double l = length(P[a] - P[b]);
        if (l < max_length) cand.emplace_back(l, edge_key(a, b));
      }
    }
  std::sort(cand.begin(), cand.end());
  rep.candidates = cand.size();
  std::vector<std::uint32_t> alias(nv);
  std::iota(alias.begin(), alias.end(), 0u);
  for (const auto& [len, key] : cand) {
    std::uint32_t a = static_cast<std::uint32_t>(key >> 32), b = static_cast<std::uint32_t>(key);
    if (alias[a] != a || alias[b] != b) continue;  // an endpoint went away
    std::uint32_t ef[2];
    if (edge_faces(a, b, ef) != 2) continue;  // the edge went away
    bool block_ab = false, block_ba = false;
    std::uint32_t from = b, to = a;
    if (!can_move(b, a, block_ab)) {
      if (!can_move(a, b, block_ba)) {
        (block_ab && block_ba ? rep.kept_feature : rep.kept_geometry) += 1;
        continue;
      }
      from = a;
      to = b;
    }
    dead[ef[0]] = dead[ef[1]] = 1;
    for (auto f : vf[from]) {
      if (dead[f]) continue;
      for (auto& x : T[f])
        if (x == from) x = to;
      vf[to].push_back(f);
    }
    vf[from].clear();
    alias[from] = to;
    ++rep.collapsed;
  }
  if (rep.collapsed == 0) return rep;

  TriangleSoup out;
  out.origin = work.origin;
  out.patch_names = work.patch_names;
  out.source_files = work.source_files;
  const bool have_source = work.triangle_source.size() == T.size();
  std::vector<std::uint32_t> index(nv, UINT32_MAX);
  for (std::uint32_t f = 0; f < T.size(); ++f) {
    if (dead[f]) continue;
    Triangle t = T[f];
    for (auto& x : t) {
      if (index[x] == UINT32_MAX) {
        index[x] = static_cast<std::uint32_t>(out.points.size());
        out.points.push_back(P[x]);
      }
      x = index[x];
    }
    out.triangles.push_back(t);
    out.triangle_patch.push_back(work.triangle_patch[f]);
    if (have_source) out.triangle_source.push_back(work.triangle_source[f]);
  }
  ValidationResult v = validate(out, validation);
  if (!v.valid()) {
    rep.reverted = true;
    std::string why;
    for (const auto& d : v.diagnostics.items)
      if (d.severity == Severity::error) {
        why = d.kind + ": " + d.message;
        break;
      }
    rep.note = "collapsing " + std::to_string(rep.collapsed) +
               " short edges would make the domain invalid (" + why + "); none collapsed";
    rep.collapsed = 0;
    return rep;
  }
  surface = v.domain.surface;
  rep.volume_change = volume_of(surface) - volume_before;
  edge_and_angle_extremes(surface, rep.shortest_edge_after, rep.smallest_angle_deg_after);
  if (validated) *validated = std::move(v);
  return rep;
}

}  // namespace urbanvoro
