// Collapse of near-zero-length Voronoi edges; see short_edges.h for the
// threshold and the rules.
#include "core/voronoi/short_edges.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <utility>
#include <vector>

#include "core/util/topology.h"

namespace urbanvoro {

namespace {

constexpr std::uint32_t kNone = 0xffffffffu;

/// Local cell size per cell, cbrt of its volume (divergence theorem about
/// its site, so large coordinates do not cancel; faces summed in face order,
/// whatever the thread count). Non-positive volumes give 0: nothing of such
/// a cell is collapsed.
std::vector<double> cell_size(const PolyMesh& mesh) {
  const std::size_t nf = mesh.face_count(), ni = mesh.internal_face_count();
  if (mesh.cell_site.size() != mesh.cell_count) return std::vector<double>(mesh.cell_count, 0.0);
  std::vector<double> v(mesh.cell_count, 0.0);
  // Per face in parallel, summed per cell in face order, a chunk at a time
  // (a bounded buffer, not two doubles for every face of the mesh).
  constexpr std::size_t kChunk = 1 << 16;
  std::vector<std::array<double, 2>> part(std::min(nf, kChunk));
  for (std::size_t c0 = 0; c0 < nf; c0 += kChunk) {
    const std::size_t c1 = std::min(nf, c0 + kChunk);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(c0, c1, 4096), [&](const auto& r) {
      for (std::size_t f = r.begin(); f != r.end(); ++f) {
        const std::uint32_t b = mesh.face_offsets[f], e = mesh.face_offsets[f + 1];
        const Vec3 o = mesh.cell_site[mesh.owner[f]];
        Vec3 c{}, a{};
        for (std::uint32_t i = b; i < e; ++i) {
          const Vec3 u = mesh.points[mesh.face_points[i]] - o;
          const Vec3 w = mesh.points[mesh.face_points[i + 1 < e ? i + 1 : b]] - o;
          c += u;
          a += cross(u, w);
        }
        c = c / double(e - b);  // relative to the owner's site
        a = 0.5 * a;
        part[f - c0][0] = dot(c, a) / 3.0;
        if (f < ni) part[f - c0][1] = -dot(c - (mesh.cell_site[mesh.neighbour[f]] - o), a) / 3.0;
      }
    });
    for (std::size_t f = c0; f < c1; ++f) {
      v[mesh.owner[f]] += part[f - c0][0];
      if (f < ni) v[mesh.neighbour[f]] += part[f - c0][1];
    }
  }
  for (double& x : v) x = x > 0 ? std::cbrt(x) : 0.0;
  return v;
}

double face_size(const PolyMesh& mesh, const std::vector<double>& h, std::size_t f) {
  double x = h[mesh.owner[f]];
  if (f < mesh.internal_face_count()) x = std::min(x, h[mesh.neighbour[f]]);
  return x;
}

/// Shortest edge over its face's cell size, all faces (parallel, exact
/// minimum: the result does not depend on the thread count).
double min_edge_relative(const PolyMesh& mesh, const std::vector<double>& h) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, mesh.face_count(), 4096),
      std::numeric_limits<double>::infinity(),
      [&](const auto& r, double m) {
        for (std::size_t f = r.begin(); f != r.end(); ++f) {
          const double hf = face_size(mesh, h, f);
          if (hf <= 0) continue;
          const std::uint32_t b = mesh.face_offsets[f], e = mesh.face_offsets[f + 1];
          double d2 = std::numeric_limits<double>::infinity();
          for (std::uint32_t i = b; i < e; ++i)
            d2 = std::min(d2,
                          squared_distance(mesh.points[mesh.face_points[i]],
                                           mesh.points[mesh.face_points[i + 1 < e ? i + 1 : b]]));
          m = std::min(m, std::sqrt(d2) / hf);
        }
        return m;
      },
      [](double a, double b) { return std::min(a, b); });
}

/// `loop` with its points mapped through `to` and cyclically repeated
/// consecutive points removed. True when a point still repeats (pinched).
bool mapped_loop(const PolyMesh& mesh, std::size_t f, const std::vector<std::uint32_t>& to,
                 std::vector<std::uint32_t>& out) {
  out.clear();
  for (std::uint32_t i = mesh.face_offsets[f]; i < mesh.face_offsets[f + 1]; ++i) {
    const std::uint32_t p = to[mesh.face_points[i]];
    if (out.empty() || out.back() != p) out.push_back(p);
  }
  while (out.size() > 1 && out.back() == out.front()) out.pop_back();
  if (out.size() < 3) {
    out.clear();
    return false;
  }
  for (std::size_t i = 0; i < out.size(); ++i)
    for (std::size_t j = i + 1; j < out.size(); ++j)
      if (out[i] == out[j]) return true;
  return false;
}

}  // namespace

ShortEdgeCleanup collapse_short_dual_edges(PolyMesh& mesh, double relative) {
  const auto t0 = std::chrono::steady_clock::now();
  ShortEdgeCleanup out;
  const std::size_t nf = mesh.face_count(), ni = mesh.internal_face_count();
  const std::size_t np = mesh.points.size();
  if (nf == 0 || relative <= 0) return out;
  const std::vector<double> h = cell_size(mesh);

  // 1. The short edges (parallel scan; sorted afterwards, so their order
  // does not depend on the threads).
  // The shortest edge over its face's cell size comes with it: the result
  // when nothing is collapsed (an exact minimum, the same for any threads).
  struct Part {
    std::vector<std::uint64_t> edges;
    double min_relative = std::numeric_limits<double>::infinity();
  };
  tbb::enumerable_thread_specific<Part> parts;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf, 4096), [&](const auto& r) {
    Part& local = parts.local();
    for (std::size_t f = r.begin(); f != r.end(); ++f) {
      const double hf = face_size(mesh, h, f);
      const double t = relative * hf;
      const double t2 = t * t;
      const std::uint32_t b = mesh.face_offsets[f], e = mesh.face_offsets[f + 1];
      double d2min = std::numeric_limits<double>::infinity();
      for (std::uint32_t i = b; i < e; ++i) {
        const std::uint32_t u = mesh.face_points[i], v = mesh.face_points[i + 1 < e ? i + 1 : b];
        const double d2 = squared_distance(mesh.points[u], mesh.points[v]);
        d2min = std::min(d2min, d2);
        if (d2 < t2) local.edges.push_back(edge_key(u, v));
      }
      if (hf > 0) local.min_relative = std::min(local.min_relative, std::sqrt(d2min) / hf);
    }
  });
  std::vector<std::uint64_t> edges;
  double min_before = std::numeric_limits<double>::infinity();
  for (auto& p : parts) {
    edges.insert(edges.end(), p.edges.begin(), p.edges.end());
    min_before = std::min(min_before, p.min_relative);
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  out.edges_below_threshold = edges.size();
  auto done = [&](double min_relative) {
    out.min_edge_relative = std::isfinite(min_relative) ? min_relative : 0.0;
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
  if (edges.empty()) return done(min_before);

  // 2. Classes of their end points (union-find on the involved points only;
  // the root is the lowest point index, whatever the order of unions).
  std::vector<std::uint32_t> verts;
  verts.reserve(2 * edges.size());
  for (std::uint64_t k : edges) {
    verts.push_back(static_cast<std::uint32_t>(k >> 32));
    verts.push_back(static_cast<std::uint32_t>(k & 0xffffffffu));
  }
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  auto local_of = [&](std::uint32_t p) {
    auto it = std::lower_bound(verts.begin(), verts.end(), p);
    return it != verts.end() && *it == p ? static_cast<std::uint32_t>(it - verts.begin()) : kNone;
  };
  UnionFind uf(verts.size());
  for (std::uint64_t k : edges)
    uf.unite(local_of(static_cast<std::uint32_t>(k >> 32)),
             local_of(static_cast<std::uint32_t>(k & 0xffffffffu)));
  const std::size_t nv = verts.size();
  std::vector<std::uint32_t> root(nv);
  for (std::size_t i = 0; i < nv; ++i) root[i] = uf.find(static_cast<std::uint32_t>(i));

  // 3. The boundary faces each involved point lies on (boundary faces are
  // few and the involved points fewer: a sorted list of pairs).
  std::vector<std::pair<std::uint32_t, std::uint32_t>> on_boundary;  // (local point, face)
  for (std::size_t f = ni; f < nf; ++f)
    for (std::uint32_t i = mesh.face_offsets[f]; i < mesh.face_offsets[f + 1]; ++i) {
      const std::uint32_t l = local_of(mesh.face_points[i]);
      if (l != kNone) on_boundary.emplace_back(l, static_cast<std::uint32_t>(f));
    }
  std::sort(on_boundary.begin(), on_boundary.end());
  auto faces_of = [&](std::uint32_t l) {
    auto lo = std::lower_bound(on_boundary.begin(), on_boundary.end(), std::make_pair(l, 0u));
    auto hi = std::lower_bound(on_boundary.begin(), on_boundary.end(), std::make_pair(l + 1, 0u));
    return std::make_pair(lo, hi);
  };

  // 4. The representative of each class (see the header): the target of
  // every point, identity for points not involved or in kept classes.
  std::vector<std::vector<std::uint32_t>> members(nv);
  for (std::size_t i = 0; i < nv; ++i) members[root[i]].push_back(static_cast<std::uint32_t>(i));
  std::vector<std::uint32_t> to(np);
  for (std::size_t p = 0; p < np; ++p) to[p] = static_cast<std::uint32_t>(p);
  std::vector<std::uint8_t> kept(nv, 0);  // per class root: not collapsed
  for (std::size_t r = 0; r < nv; ++r) {
    if (root[r] != r) continue;
    const auto& m = members[r];
    std::vector<std::uint32_t> all;  // boundary faces of any member
    for (std::uint32_t l : m) {
      auto [lo, hi] = faces_of(l);
      for (auto it = lo; it != hi; ++it) all.push_back(it->second);
    }
    std::sort(all.begin(), all.end());
    all.erase(std::unique(all.begin(), all.end()), all.end());
    std::uint32_t rep = kNone;
    if (all.empty()) {
      rep = m.front();  // lowest point index
    } else {
      for (std::uint32_t l : m) {
        auto [lo, hi] = faces_of(l);
        if (static_cast<std::size_t>(hi - lo) == all.size()) {
          rep = l;
          break;
        }
      }
    }
    if (rep == kNone) {
      kept[r] = 1;
      continue;
    }
    for (std::uint32_t l : m) to[verts[l]] = verts[rep];
  }
  auto keep_class = [&](std::uint32_t point) {
    const std::uint32_t l = local_of(point);
    if (l == kNone || kept[root[l]]) return false;
    kept[root[l]] = 1;
    for (std::uint32_t x : members[root[l]]) to[verts[x]] = verts[x];
    return true;
  };

  // 5. Faces with a moved point, and their cells.
  std::vector<std::uint32_t> affected;
  for (std::size_t f = 0; f < nf; ++f)
    for (std::uint32_t i = mesh.face_offsets[f]; i < mesh.face_offsets[f + 1]; ++i)
      if (to[mesh.face_points[i]] != mesh.face_points[i]) {
        affected.push_back(static_cast<std::uint32_t>(f));
        break;
      }
  std::vector<std::uint32_t> cells;
  for (std::uint32_t f : affected) {
    cells.push_back(static_cast<std::uint32_t>(mesh.owner[f]));
    if (f < ni) cells.push_back(static_cast<std::uint32_t>(mesh.neighbour[f]));
  }
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  // Every face of those cells (CSR by position in `cells`), as (face, flip).
  std::vector<std::uint32_t> cell_first(cells.size() + 1, 0);
  std::vector<std::pair<std::uint32_t, bool>> cell_faces;
  {
    std::vector<std::uint32_t> slot(mesh.cell_count, kNone);
    for (std::size_t i = 0; i < cells.size(); ++i) slot[cells[i]] = static_cast<std::uint32_t>(i);
    std::vector<std::pair<std::uint32_t, std::pair<std::uint32_t, bool>>> tmp;
    for (std::size_t f = 0; f < nf; ++f) {
      const std::uint32_t so = slot[mesh.owner[f]];
      if (so != kNone) tmp.push_back({so, {static_cast<std::uint32_t>(f), false}});
      if (f < ni) {
        const std::uint32_t sn = slot[mesh.neighbour[f]];
        if (sn != kNone) tmp.push_back({sn, {static_cast<std::uint32_t>(f), true}});
      }
    }
    std::sort(tmp.begin(), tmp.end());
    for (const auto& [s, fe] : tmp) {
      ++cell_first[s + 1];
      cell_faces.push_back(fe);
    }
    for (std::size_t i = 0; i < cells.size(); ++i) cell_first[i + 1] += cell_first[i];
  }

  // 6. Keep the classes that would pinch a face or open a cell, until none
  // does (keeping a class restores its points, so it never breaks a face or
  // cell that was fine: a few rounds at most).
  std::vector<std::uint32_t> loop;
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (bool changed = true; changed;) {
    changed = false;
    for (std::uint32_t f : affected)
      if (mapped_loop(mesh, f, to, loop)) {
        for (std::uint32_t i = mesh.face_offsets[f]; i < mesh.face_offsets[f + 1]; ++i)
          changed |= keep_class(mesh.face_points[i]);
      }
    if (changed) continue;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      directed.clear();
      for (std::uint32_t i = cell_first[c]; i < cell_first[c + 1]; ++i) {
        const auto [f, flip] = cell_faces[i];
        mapped_loop(mesh, f, to, loop);
        if (flip) std::reverse(loop.begin(), loop.end());
        for (std::size_t j = 0; j < loop.size(); ++j)
          ++directed[{loop[j], loop[(j + 1) % loop.size()]}];
      }
      bool closed = true;
      for (const auto& [e, count] : directed) {
        auto back = directed.find({e.second, e.first});
        if (count != 1 || back == directed.end() || back->second != 1) {
          closed = false;
          break;
        }
      }
      if (closed) continue;
      for (std::uint32_t i = cell_first[c]; i < cell_first[c + 1]; ++i) {
        const std::uint32_t f = cell_faces[i].first;
        for (std::uint32_t j = mesh.face_offsets[f]; j < mesh.face_offsets[f + 1]; ++j)
          changed |= keep_class(mesh.face_points[j]);
      }
    }
  }
  for (std::uint64_t k : edges) {
    const auto u = static_cast<std::uint32_t>(k >> 32), v = static_cast<std::uint32_t>(k);
    if (to[u] == to[v]) ++out.edges_collapsed;
  }
  out.edges_kept = out.edges_below_threshold - out.edges_collapsed;

  // 7. The mesh rewritten: faces in their order, those left with fewer than
  // three points dropped, points renumbered by first use.
  if (out.edges_collapsed > 0) {
    PolyMesh m;
    m.cell_count = mesh.cell_count;
    m.cell_site = std::move(mesh.cell_site);
    m.origin = mesh.origin;
    m.patches = mesh.patches;
    m.face_points.reserve(mesh.face_points.size());
    m.owner.reserve(nf);
    m.neighbour.reserve(ni);
    m.face_offsets.reserve(nf + 1);
    std::vector<std::uint32_t> number(np, kNone);
    m.points.reserve(np);
    std::size_t p_index = 0;
    for (std::size_t f = 0; f < nf; ++f) {
      // Patch starts follow the kept faces.
      while (p_index < mesh.patches.size() && f >= ni &&
             f == mesh.patches[p_index].start + mesh.patches[p_index].size)
        ++p_index;
      bool touched = false;
      for (std::uint32_t i = mesh.face_offsets[f]; i < mesh.face_offsets[f + 1] && !touched; ++i)
        touched = to[mesh.face_points[i]] != mesh.face_points[i];
      if (touched) {
        mapped_loop(mesh, f, to, loop);
      } else {
        loop.assign(mesh.face_points.begin() + mesh.face_offsets[f],
                    mesh.face_points.begin() + mesh.face_offsets[f + 1]);
      }
      if (loop.empty()) {
        ++out.faces_removed;
        if (f >= ni && p_index < mesh.patches.size()) --m.patches[p_index].size;
        continue;
      }
      for (std::uint32_t p : loop) {
        if (number[p] == kNone) {
          number[p] = static_cast<std::uint32_t>(m.points.size());
          m.points.push_back(mesh.points[p]);
        }
        m.face_points.push_back(number[p]);
      }
      m.face_offsets.push_back(static_cast<std::uint32_t>(m.face_points.size()));
      m.owner.push_back(mesh.owner[f]);
      if (f < ni) m.neighbour.push_back(mesh.neighbour[f]);
    }
    std::size_t start = m.neighbour.size();
    for (auto& p : m.patches) {
      p.start = start;
      start += p.size;
    }
    out.points_merged = np - m.points.size();
    mesh = std::move(m);
  }
  return done(out.edges_collapsed > 0 ? min_edge_relative(mesh, h) : min_before);
}

}  // namespace urbanvoro
