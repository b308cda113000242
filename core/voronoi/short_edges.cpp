// Collapse of near-zero-length Voronoi edges; see short_edges.h for the
// threshold and the rules.
#include "core/voronoi/short_edges.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <tuple>
#include <utility>
#include <vector>

#include "core/util/huge_pages.h"
#include "core/util/topology.h"

namespace urbanvoro {

namespace {

constexpr std::uint32_t kNone = 0xffffffffu;

/// Every face of the given cells (sorted cell ids), as (cell slot, face,
/// flip): flip for the cell that is the face's neighbour (the face points
/// into it). Parallel scan, sorted: the same list for any thread count.
struct CellFaces {
  std::vector<std::uint32_t> first;                   // per slot, into faces
  std::vector<std::pair<std::uint32_t, bool>> faces;  // (face, flip)
};
CellFaces faces_of_cells(const PolyMesh& mesh, const std::vector<std::uint32_t>& cells) {
  const std::size_t nf = mesh.face_count(), ni = mesh.internal_face_count();
  std::vector<std::uint8_t> wanted(mesh.cell_count, 0);
  for (std::uint32_t c : cells) wanted[c] = 1;
  auto slot = [&](std::int32_t c) {
    return static_cast<std::uint32_t>(
        std::lower_bound(cells.begin(), cells.end(), static_cast<std::uint32_t>(c)) -
        cells.begin());
  };
  using Entry = std::tuple<std::uint32_t, std::uint32_t, bool>;
  tbb::enumerable_thread_specific<std::vector<Entry>> parts;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf, 8192), [&](const auto& r) {
    std::vector<Entry>& local = parts.local();
    for (std::size_t f = r.begin(); f != r.end(); ++f) {
      if (wanted[mesh.owner[f]])
        local.emplace_back(slot(mesh.owner[f]), static_cast<std::uint32_t>(f), false);
      if (f < ni && wanted[mesh.neighbour[f]])
        local.emplace_back(slot(mesh.neighbour[f]), static_cast<std::uint32_t>(f), true);
    }
  });
  std::vector<Entry> all;
  for (auto& p : parts) all.insert(all.end(), p.begin(), p.end());
  std::sort(all.begin(), all.end());
  CellFaces out;
  out.first.assign(cells.size() + 1, 0);
  out.faces.reserve(all.size());
  for (const auto& [s, f, flip] : all) {
    ++out.first[s + 1];
    out.faces.emplace_back(f, flip);
  }
  for (std::size_t i = 0; i < cells.size(); ++i) out.first[i + 1] += out.first[i];
  return out;
}

/// Local cell size of cell slot `i`: cbrt of its volume (divergence theorem
/// about its site, so large coordinates do not cancel; faces in index
/// order). 0 for a non-positive volume or without sites: nothing of such a
/// cell is collapsed.
double cell_size(const PolyMesh& mesh, const CellFaces& cf, std::uint32_t cell, std::size_t i) {
  if (mesh.cell_site.size() != mesh.cell_count) return 0.0;
  const Vec3 s = mesh.cell_site[cell];
  double v = 0;
  for (std::uint32_t k = cf.first[i]; k < cf.first[i + 1]; ++k) {
    const auto [f, flip] = cf.faces[k];
    const std::uint32_t b = mesh.face_offsets[f], e = mesh.face_offsets[f + 1];
    Vec3 c{}, a{};
    for (std::uint32_t j = b; j < e; ++j) {
      const Vec3 u = mesh.points[mesh.face_points[j]] - s;
      const Vec3 w = mesh.points[mesh.face_points[j + 1 < e ? j + 1 : b]] - s;
      c += u;
      a += cross(u, w);
    }
    const double x = dot(c / double(e - b), 0.5 * a) / 3.0;
    v += flip ? -x : x;
  }
  return v > 0 ? std::cbrt(v) : 0.0;
}

/// `loop` with its points mapped through `to` and cyclically repeated
/// consecutive points removed. True when a point still repeats (pinched).
bool mapped_loop(const PolyMesh& mesh, std::uint32_t begin, std::uint32_t end,
                 const std::vector<std::uint32_t>& to, std::vector<std::uint32_t>& out) {
  out.clear();
  for (std::uint32_t i = begin; i < end; ++i) {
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
  auto done = [&] {
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
  const std::size_t nf = mesh.face_count(), ni = mesh.internal_face_count();
  const std::size_t np = mesh.points.size();
  if (nf == 0 || np == 0 || !(relative > 0)) return done();

  // 1. Candidates: edges shorter than `relative` times the bounding box's
  // diagonal, which bounds every cell's size (one parallel scan; usually
  // none, and then nothing else runs). Sorted, so nothing below depends on
  // the threads.
  BoundingBox box;
  for (const Vec3& p : mesh.points) box.add(p);
  const double bound = relative * box.diagonal(), bound2 = bound * bound;
  struct Candidate {
    std::uint64_t edge;
    std::uint32_t face;
    double d2;
    bool operator<(const Candidate& o) const {
      return edge != o.edge ? edge < o.edge : face < o.face;
    }
  };
  tbb::enumerable_thread_specific<std::vector<Candidate>> parts;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf, 4096), [&](const auto& r) {
    std::vector<Candidate>& local = parts.local();
    for (std::size_t f = r.begin(); f != r.end(); ++f) {
      const std::uint32_t b = mesh.face_offsets[f], e = mesh.face_offsets[f + 1];
      for (std::uint32_t i = b; i < e; ++i) {
        const std::uint32_t u = mesh.face_points[i], v = mesh.face_points[i + 1 < e ? i + 1 : b];
        const double d2 = squared_distance(mesh.points[u], mesh.points[v]);
        if (d2 < bound2) local.push_back({edge_key(u, v), static_cast<std::uint32_t>(f), d2});
      }
    }
  });
  std::vector<Candidate> candidates;
  for (auto& p : parts) candidates.insert(candidates.end(), p.begin(), p.end());
  if (candidates.empty()) return done();
  std::sort(candidates.begin(), candidates.end());

  // The short edges among them: shorter than `relative` times the size h of
  // a cell of one of their faces (h = cbrt of the cell's volume).
  std::vector<std::uint64_t> edges;
  {
    std::vector<std::uint32_t> cells;
    for (const Candidate& c : candidates) {
      cells.push_back(static_cast<std::uint32_t>(mesh.owner[c.face]));
      if (c.face < ni) cells.push_back(static_cast<std::uint32_t>(mesh.neighbour[c.face]));
    }
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    const CellFaces cf = faces_of_cells(mesh, cells);
    std::vector<double> h(cells.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells.size(), 16), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) h[i] = cell_size(mesh, cf, cells[i], i);
    });
    auto size_of = [&](std::int32_t c) {
      return h[std::lower_bound(cells.begin(), cells.end(), static_cast<std::uint32_t>(c)) -
               cells.begin()];
    };
    for (const Candidate& c : candidates) {
      double hf = size_of(mesh.owner[c.face]);
      if (c.face < ni) hf = std::min(hf, size_of(mesh.neighbour[c.face]));
      const double t = relative * hf;
      if (c.d2 < t * t && (edges.empty() || edges.back() != c.edge)) edges.push_back(c.edge);
    }
  }
  out.edges_below_threshold = edges.size();
  if (edges.empty()) return done();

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
  // Per-point arrays (the mesh's size) on huge pages: on this project's
  // virtual machine their page faults and TLB misses were a large part of
  // the pass (README, "Voronoi stage").
  std::vector<std::uint32_t> to = huge_page_vector<std::uint32_t>(np);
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

  // 5. Faces with a moved point (parallel scan, sorted), and all faces of
  // their cells.
  std::vector<std::uint32_t> affected;
  {
    tbb::enumerable_thread_specific<std::vector<std::uint32_t>> found;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf, 8192), [&](const auto& r) {
      std::vector<std::uint32_t>& local = found.local();
      for (std::size_t f = r.begin(); f != r.end(); ++f)
        for (std::uint32_t i = mesh.face_offsets[f]; i < mesh.face_offsets[f + 1]; ++i)
          if (to[mesh.face_points[i]] != mesh.face_points[i]) {
            local.push_back(static_cast<std::uint32_t>(f));
            break;
          }
    });
    for (auto& p : found) affected.insert(affected.end(), p.begin(), p.end());
    std::sort(affected.begin(), affected.end());
  }
  std::vector<std::uint32_t> cells;
  for (std::uint32_t f : affected) {
    cells.push_back(static_cast<std::uint32_t>(mesh.owner[f]));
    if (f < ni) cells.push_back(static_cast<std::uint32_t>(mesh.neighbour[f]));
  }
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  const CellFaces cf = faces_of_cells(mesh, cells);
  const std::vector<std::uint32_t>& cell_first = cf.first;
  const std::vector<std::pair<std::uint32_t, bool>>& cell_faces = cf.faces;

  // 6. Keep the classes that would pinch a face or open a cell (or leave it
  // fewer than 4 faces), checked again until nothing changes: classes are
  // only ever kept, so this ends (a few rounds at most).
  std::vector<std::uint32_t> loop;
  for (bool changed = true; changed;) {
    changed = false;
    for (std::uint32_t f : affected)
      if (mapped_loop(mesh, mesh.face_offsets[f], mesh.face_offsets[f + 1], to, loop)) {
        for (std::uint32_t i = mesh.face_offsets[f]; i < mesh.face_offsets[f + 1]; ++i)
          changed |= keep_class(mesh.face_points[i]);
      }
    if (changed) continue;
    // Each cell closed: every directed edge of its (oriented) faces once,
    // and its reverse too. Checked in parallel, kept in cell order.
    std::vector<std::uint8_t> open(cells.size(), 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells.size(), 64), [&](const auto& r) {
      std::vector<std::uint32_t> cell_loop;
      std::vector<std::uint64_t> directed;
      for (std::size_t c = r.begin(); c != r.end(); ++c) {
        directed.clear();
        std::size_t faces = 0;
        for (std::uint32_t i = cell_first[c]; i < cell_first[c + 1]; ++i) {
          const auto [f, flip] = cell_faces[i];
          mapped_loop(mesh, mesh.face_offsets[f], mesh.face_offsets[f + 1], to, cell_loop);
          faces += !cell_loop.empty();
          if (flip) std::reverse(cell_loop.begin(), cell_loop.end());
          for (std::size_t j = 0; j < cell_loop.size(); ++j)
            directed.push_back(std::uint64_t(cell_loop[j]) << 32 |
                               cell_loop[(j + 1) % cell_loop.size()]);
        }
        std::sort(directed.begin(), directed.end());
        bool closed =
            faces >= 4 && std::adjacent_find(directed.begin(), directed.end()) == directed.end();
        for (std::size_t j = 0; j < directed.size() && closed; ++j) {
          const std::uint64_t back = (directed[j] << 32) | (directed[j] >> 32);
          closed = std::binary_search(directed.begin(), directed.end(), back);
        }
        open[c] = !closed;
      }
    });
    for (std::size_t c = 0; c < cells.size(); ++c) {
      if (!open[c]) continue;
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

  // 7. The mesh rewritten in place (faces only shrink, so every write is
  // at or before its read): faces in their order, those left with fewer
  // than three points dropped, points renumbered by first use.
  if (out.edges_collapsed > 0) {
    std::vector<std::uint32_t> number = huge_page_vector<std::uint32_t>(np, kNone);
    std::vector<Vec3> points;
    reserve_huge_pages(points, np);
    std::vector<std::size_t> patch_size(mesh.patches.size(), 0);
    std::size_t patch = 0, wf = 0, internal = 0;
    std::uint32_t wp = 0, begin = 0;
    for (std::size_t f = 0; f < nf; ++f) {
      const std::uint32_t end = mesh.face_offsets[f + 1];
      while (f >= ni && patch < mesh.patches.size() &&
             f >= mesh.patches[patch].start + mesh.patches[patch].size)
        ++patch;
      bool touched = false;
      for (std::uint32_t i = begin; i < end && !touched; ++i)
        touched = to[mesh.face_points[i]] != mesh.face_points[i];
      auto number_of = [&](std::uint32_t p) {
        if (number[p] == kNone) {
          number[p] = static_cast<std::uint32_t>(points.size());
          points.push_back(mesh.points[p]);
        }
        return number[p];
      };
      if (touched) {
        mapped_loop(mesh, begin, end, to, loop);  // face_offsets[f] may be rewritten
        begin = end;
        if (loop.empty()) {
          ++out.faces_removed;
          continue;
        }
        for (std::uint32_t p : loop) mesh.face_points[wp++] = number_of(p);
      } else {
        // Read at i, written at wp <= i.
        for (std::uint32_t i = begin; i < end; ++i)
          mesh.face_points[wp++] = number_of(mesh.face_points[i]);
        begin = end;
      }
      mesh.face_offsets[wf + 1] = wp;
      mesh.owner[wf] = mesh.owner[f];
      if (f < ni) mesh.neighbour[internal++] = mesh.neighbour[f];
      if (f >= ni && patch < mesh.patches.size()) ++patch_size[patch];
      ++wf;
    }
    mesh.face_points.resize(wp);
    mesh.face_offsets.resize(wf + 1);
    mesh.owner.resize(wf);
    mesh.neighbour.resize(internal);
    std::size_t start = internal;
    for (std::size_t p = 0; p < mesh.patches.size(); ++p) {
      mesh.patches[p].start = start;
      mesh.patches[p].size = patch_size[p];
      start += patch_size[p];
    }
    out.points_merged = np - points.size();
    mesh.points = std::move(points);
  }
  return done();
}

}  // namespace urbanvoro
