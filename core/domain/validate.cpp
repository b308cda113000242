// Validation of a PLC (issue 2, "Validating a PLC"; thesis §4.1 assumes a
// closed 2-manifold whose faces are consistently oriented). Every row of the
// issue's table is checked here; only repairs that cannot change the geometry
// are made (exact point merging, duplicate removal, zero-area triangle
// removal, re-orientation) and each is reported as a warning.
//
// Topology is computed on sorted edge arrays and union-find structures, so a
// 1-million-triangle surface validates in seconds (tests/bench/domain_bench.cpp);
// the geometric tests (face-pair intersections, shell nesting) live in the two
// CGAL translation units behind core/domain/geometry_tests.h.
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>
#include <set>
#include <sstream>
#include <unordered_map>

#include "core/domain/domain.h"
#include "core/domain/geometry_tests.h"
#include "core/util/topology.h"

namespace urbanvoro {
namespace {

std::string plural(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

std::string join(const std::set<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

class Validator {
 public:
  Validator(TriangleSoup& soup, const ValidationOptions& options, ValidationResult& result)
      : soup_(soup), opt_(options), out_(result) {}

  void run() {
    normalise_patches();
    if (!check_indices_and_coordinates()) return finish_partial();
    merge_coincident_points();
    remove_duplicate_faces();
    remove_degenerate_triangles();
    compact();
    analyse_topology();
    if (opt_.check_self_intersections) check_intersections();
    orient_and_measure();
    if (!has_errors()) warn_sharp_folds();
    fill_domain();
  }

 private:
  // ---- reporting -----------------------------------------------------------
  Diagnostic& add(Severity s, std::string kind, std::string message, std::size_t count) {
    Diagnostic d;
    d.severity = s;
    d.kind = std::move(kind);
    d.message = std::move(message);
    d.count = count;
    out_.diagnostics.items.push_back(std::move(d));
    return out_.diagnostics.items.back();
  }
  bool room(const Diagnostic& d) const { return d.where.size() < opt_.max_locations; }

  const std::string& patch_name_of_original(std::uint32_t o) const {
    return soup_.patch_names[soup_.triangle_patch[o]];
  }
  /// Location of triangle `t` of the current working set.
  DiagnosticLocation face_location(std::uint32_t t) const {
    DiagnosticLocation l;
    const std::uint32_t o = orig_[t];
    l.source = soup_.describe_source(o);
    l.face = o;
    l.patch = patch_name_of_original(o);
    const Triangle& tr = tris_[t];
    l.has_point = true;
    l.point = (pts_[tr[0]] + pts_[tr[1]] + pts_[tr[2]]) / 3.0 + soup_.origin;
    return l;
  }
  Vec3 user(std::uint32_t v) const { return pts_[v] + soup_.origin; }
  bool has_errors() const { return out_.diagnostics.has_errors(); }

  // ---- input sanity --------------------------------------------------------
  void normalise_patches() {
    const std::size_t n = soup_.triangles.size();
    bool need_default = soup_.triangle_patch.size() != n;
    for (std::size_t t = 0; !need_default && t < n; ++t)
      need_default = soup_.triangle_patch[t] >= soup_.patch_names.size();
    if (!need_default) return;
    const std::uint32_t def = soup_.patch_index("default");
    soup_.triangle_patch.resize(n, def);
    for (auto& p : soup_.triangle_patch)
      if (p >= soup_.patch_names.size()) p = def;
  }

  // Readers already reject these; validate() is also called on soups built in
  // code, so it checks again rather than index out of bounds.
  bool check_indices_and_coordinates() {
    const std::size_t n = soup_.triangles.size();
    if (n == 0) {
      add(Severity::error, "empty_surface",
          "the surface has no triangles: check that the file is the domain boundary "
          "(OBJ with f lines, STL facets or OFF faces)",
          0);
      return false;
    }
    std::vector<std::uint32_t> bad_index, bad_coord;
    for (std::uint32_t t = 0; t < n; ++t) {
      const Triangle& tr = soup_.triangles[t];
      bool in_range = true, finite = true;
      for (int k = 0; k < 3; ++k) {
        if (tr[k] >= soup_.points.size())
          in_range = false;
        else if (!is_finite(soup_.points[tr[k]]))
          finite = false;
      }
      if (!in_range) bad_index.push_back(t);
      if (in_range && !finite) bad_coord.push_back(t);
    }
    auto locate = [&](Diagnostic& d, const std::vector<std::uint32_t>& faces) {
      for (std::uint32_t t : faces) {
        if (!room(d)) break;
        DiagnosticLocation l;
        l.source = soup_.describe_source(t);
        l.face = t;
        l.patch = patch_name_of_original(t);
        d.where.push_back(std::move(l));
      }
    };
    if (!bad_index.empty())
      locate(add(Severity::error, "index_out_of_range",
                 plural(bad_index.size(), "face refers", "faces refer") +
                     " to a vertex that does not exist (the file has " +
                     std::to_string(soup_.points.size()) + " vertices): fix the face lines",
                 bad_index.size()),
             bad_index);
    if (!bad_coord.empty())
      locate(add(Severity::error, "non_finite_coordinate",
                 plural(bad_coord.size(), "face uses", "faces use") +
                     " a vertex with a NaN or infinite coordinate: fix the vertex lines",
                 bad_coord.size()),
             bad_coord);
    return bad_index.empty() && bad_coord.empty();
  }

  void finish_partial() {
    Domain& d = out_.domain;
    d.surface.patch_names = soup_.patch_names;
    d.surface.source_files = soup_.source_files;
    d.surface.origin = soup_.origin;
  }

  // ---- exact coincidences --------------------------------------------------
  void merge_coincident_points() {
    const std::size_t np = soup_.points.size();
    pts_ = soup_.points;
    tris_ = soup_.triangles;
    // Only referenced points take part: an unused vertex may be anything,
    // even NaN, which would break the ordering.
    std::vector<char> used(np, 0);
    for (const Triangle& tr : tris_)
      for (auto v : tr) used[v] = 1;
    std::vector<std::uint32_t> order;
    order.reserve(np);
    for (std::uint32_t v = 0; v < np; ++v)
      if (used[v]) order.push_back(v);
    const auto& P = soup_.points;
    tbb::parallel_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
      if (P[a].x != P[b].x) return P[a].x < P[b].x;
      if (P[a].y != P[b].y) return P[a].y < P[b].y;
      if (P[a].z != P[b].z) return P[a].z < P[b].z;
      return a < b;
    });
    std::vector<std::uint32_t> rep(np);
    std::iota(rep.begin(), rep.end(), std::uint32_t{0});
    for (std::size_t i = 0; i < order.size();) {
      std::size_t j = i;
      while (j < order.size() && P[order[j]] == P[order[i]]) ++j;
      for (std::size_t k = i; k < j; ++k) rep[order[k]] = order[i];  // smallest index of the group
      i = j;
    }
    std::size_t merged = 0;
    std::vector<char> rep_used(np, 0);
    std::vector<std::uint32_t> example;
    for (std::size_t v = 0; v < np; ++v) {
      if (!used[v]) continue;
      if (rep_used[rep[v]]) {
        ++merged;
        if (example.size() < opt_.max_locations) example.push_back(static_cast<std::uint32_t>(v));
      }
      rep_used[rep[v]] = 1;
    }
    for (Triangle& tr : tris_)
      for (auto& v : tr) v = rep[v];
    orig_.resize(tris_.size());
    std::iota(orig_.begin(), orig_.end(), std::uint32_t{0});
    removed_.assign(tris_.size(), 0);
    if (merged > 0) {
      Diagnostic& d = add(Severity::info, "merged_points",
                          plural(merged, "vertex was", "vertices were") +
                              " at exactly the same coordinates as another vertex and were merged "
                              "with it, so faces that touch there are connected",
                          merged);
      for (std::uint32_t v : example) {
        DiagnosticLocation l;
        l.has_point = true;
        l.point = user(v);
        l.detail = "vertex " + std::to_string(v) + " (0-based)";
        d.where.push_back(std::move(l));
      }
    }
  }

  // ---- duplicate and coincident faces --------------------------------------
  static bool repeated(const Triangle& t) { return t[0] == t[1] || t[1] == t[2] || t[0] == t[2]; }
  static bool positive_cycle(const Triangle& t) {
    // Whether (t0, t1, t2) is an even permutation of its sorted order.
    const int inversions = (t[0] > t[1]) + (t[0] > t[2]) + (t[1] > t[2]);
    return inversions % 2 == 0;
  }

  void remove_duplicate_faces() {
    const std::size_t n = tris_.size();
    struct Key {
      std::array<std::uint32_t, 3> v;
      std::uint32_t t;
    };
    std::vector<Key> keys;
    keys.reserve(n);
    for (std::uint32_t t = 0; t < n; ++t) {
      if (repeated(tris_[t])) continue;
      Key k{tris_[t], t};
      std::sort(k.v.begin(), k.v.end());
      keys.push_back(k);
    }
    tbb::parallel_sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
      return a.v != b.v ? a.v < b.v : a.t < b.t;
    });
    std::vector<std::pair<std::uint32_t, std::uint32_t>> dup, coincident;  // (kept, other)
    std::size_t coincident_sets = 0;
    for (std::size_t i = 0; i < keys.size();) {
      std::size_t j = i + 1;
      while (j < keys.size() && keys[j].v == keys[i].v) ++j;
      if (j - i > 1) {
        // Identical copies (same patch, same orientation) are harmless: keep
        // one. Copies that differ in patch or orientation are two surfaces
        // lying on each other (a building bottom on the terrain, a partition
        // wall of two buildings): dropping one would leave a non-manifold or
        // wrongly closed surface, so they are an error for `assemble`.
        std::vector<std::uint32_t> kept;
        for (std::size_t k = i; k < j; ++k) {
          const std::uint32_t t = keys[k].t;
          bool is_copy = false;
          for (std::uint32_t q : kept)
            if (soup_.triangle_patch[orig_[q]] == soup_.triangle_patch[orig_[t]] &&
                positive_cycle(tris_[q]) == positive_cycle(tris_[t])) {
              removed_[t] = 1;
              dup.emplace_back(q, t);
              is_copy = true;
              break;
            }
          if (!is_copy) kept.push_back(t);
        }
        if (kept.size() > 1) {
          ++coincident_sets;
          coincident.emplace_back(kept[0], kept[1]);
        }
      }
      i = j;
    }
    if (!dup.empty()) {
      Diagnostic& d = add(Severity::warning, "duplicate_face",
                          plural(dup.size(), "face was an exact copy", "faces were exact copies") +
                              " of another face of the same patch (same vertices, same "
                              "orientation) and removed",
                          dup.size());
      for (auto [kept, other] : dup) {
        if (!room(d)) break;
        DiagnosticLocation l = face_location(other);
        l.other_face = orig_[kept];
        l.detail = "copy of face " + std::to_string(orig_[kept]) + " at " +
                   soup_.describe_source(orig_[kept]);
        d.where.push_back(std::move(l));
      }
    }
    if (coincident_sets > 0) {
      Diagnostic& d = add(
          Severity::error, "coincident_faces",
          plural(coincident_sets, "set", "sets") +
              " of faces lie exactly on top of each other but belong to different patches or "
              "shells, or face opposite ways (e.g. a building bottom duplicating the terrain "
              "triangle beneath it, or a wall shared by two buildings). Removing one copy would "
              "leave a non-manifold surface: run `urbanvoro assemble` to join the parts",
          coincident_sets);
      for (auto [a, b] : coincident) {
        if (!room(d)) break;
        DiagnosticLocation l = face_location(a);
        l.other_face = orig_[b];
        l.detail = "face " + std::to_string(orig_[a]) + " (" + patch_name_of_original(orig_[a]) +
                   ") and face " + std::to_string(orig_[b]) + " at " +
                   soup_.describe_source(orig_[b]) + " (" + patch_name_of_original(orig_[b]) + ")";
        d.where.push_back(std::move(l));
      }
    }
  }

  // ---- zero-area triangles -------------------------------------------------
  void remove_degenerate_triangles() {
    std::vector<std::uint32_t> collapsed, pending;
    std::vector<char> degenerate(tris_.size(), 0);
    for (std::uint32_t t = 0; t < tris_.size(); ++t) {
      if (removed_[t]) continue;
      const Triangle& tr = tris_[t];
      if (repeated(tr)) {
        // A zero-length edge (two corners at one point after merging): the
        // face covers nothing and its two remaining edges cancel, so removing
        // it collapses the edge without moving anything.
        collapsed.push_back(t);
        removed_[t] = 1;
        continue;
      }
      // Zero area means collinear corners, whatever the triangle's size: a
      // tiny but well-shaped triangle (City4CFD writes edges of microns) is
      // valid input and is left alone. The relative test catches corners
      // that are collinear up to rounding; the exact test the rest.
      const Vec3 &a = pts_[tr[0]], &b = pts_[tr[1]], &c = pts_[tr[2]];
      const double area = 0.5 * length(cross(b - a, c - a));
      const double longest2 =
          std::max({squared_distance(a, b), squared_distance(b, c), squared_distance(c, a)});
      if (area <= opt_.degenerate_relative_area * longest2 || detail::exactly_collinear(a, b, c)) {
        degenerate[t] = 1;
        pending.push_back(t);
      }
    }
    std::vector<std::uint32_t> split;  // needles repaired by splitting the neighbour
    std::vector<DiagnosticLocation> split_where;
    if (opt_.repair_degenerate) {
      // A needle whose middle corner c lies on the opposite (longest) edge ab:
      // split the one face across ab at c, then the needle covers nothing and
      // is dropped; the surface is the same point set (thesis §4.1 needs the
      // PLC's geometry, not its triangulation, to be preserved).
      for (int pass = 0; pass < 16 && !pending.empty(); ++pass) {
        std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> across;
        across.reserve(pending.size() * 2);
        std::vector<std::array<std::uint32_t, 3>> abc(pending.size());
        for (std::size_t i = 0; i < pending.size(); ++i) {
          const Triangle& tr = tris_[pending[i]];
          int longest = 0;
          double best = -1;
          for (int k = 0; k < 3; ++k) {
            const double l2 = squared_distance(pts_[tr[k]], pts_[tr[(k + 1) % 3]]);
            if (l2 > best) best = l2, longest = k;
          }
          abc[i] = {tr[longest], tr[(longest + 1) % 3], tr[(longest + 2) % 3]};
          across[edge_key(abc[i][0], abc[i][1])];
        }
        // Vertices already joined to each middle corner c: splitting at c must
        // not create an edge c–apex that exists elsewhere (a non-manifold edge).
        std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> joined;
        for (const auto& x : abc) joined[x[2]];
        for (std::uint32_t t = 0; t < tris_.size(); ++t) {
          if (removed_[t]) continue;
          const Triangle& tr = tris_[t];
          for (int k = 0; k < 3; ++k) {
            auto it = across.find(edge_key(tr[k], tr[(k + 1) % 3]));
            if (it != across.end()) it->second.push_back(t);
            auto jt = joined.find(tr[k]);
            if (jt != joined.end()) {
              jt->second.push_back(tr[(k + 1) % 3]);
              jt->second.push_back(tr[(k + 2) % 3]);
            }
          }
        }
        std::vector<char> touched(tris_.size(), 0);
        std::vector<std::uint32_t> still;
        for (std::size_t i = 0; i < pending.size(); ++i) {
          const std::uint32_t d = pending[i];
          const auto [a, b, c] = abc[i];
          std::uint32_t neighbour = UINT32_MAX;
          int others = 0;
          for (std::uint32_t q : across[edge_key(a, b)])
            if (q != d && !removed_[q]) {
              ++others;
              neighbour = q;
            }
          if (others != 1 || degenerate[neighbour] || touched[neighbour] || touched[d]) {
            still.push_back(d);
            continue;
          }
          const Triangle nb = tris_[neighbour];
          int k = 0;
          while (!((nb[k] == a && nb[(k + 1) % 3] == b) || (nb[k] == b && nb[(k + 1) % 3] == a)))
            ++k;
          const std::uint32_t x = nb[k], y = nb[(k + 1) % 3], apex = nb[(k + 2) % 3];
          const auto& near_c = joined[c];
          if (std::find(near_c.begin(), near_c.end(), apex) != near_c.end()) {
            still.push_back(d);
            continue;
          }
          DiagnosticLocation l = face_location(d);
          l.detail = "corner at " + soup_.describe_source(orig_[neighbour]) +
                     " split across the needle's long edge";
          split_where.push_back(std::move(l));
          split.push_back(d);
          tris_[neighbour] = {x, c, apex};
          tris_.push_back({c, y, apex});
          orig_.push_back(orig_[neighbour]);
          removed_.push_back(0);
          degenerate.push_back(0);
          touched.push_back(1);
          touched[neighbour] = 1;
          removed_[d] = 1;
        }
        if (still.size() == pending.size()) break;
        pending.swap(still);
      }
    }
    // With repair off, zero-length-edge faces are errors too (still left out
    // of the topology below, where their self-loop edges would only add noise).
    std::vector<std::uint32_t> unrepaired;
    if (!opt_.repair_degenerate) unrepaired.swap(collapsed);
    if (!collapsed.empty() || !split.empty()) {
      Diagnostic& d =
          add(Severity::warning, "degenerate_triangle",
              plural(collapsed.size() + split.size(), "zero-area triangle was",
                     "zero-area triangles were") +
                  " removed without changing the surface (" + std::to_string(collapsed.size()) +
                  " with a zero-length edge, " + std::to_string(split.size()) +
                  " needles whose middle corner lies on the opposite edge: the "
                  "neighbour across that edge was split there)",
              collapsed.size() + split.size());
      for (std::uint32_t t : collapsed) {
        if (!room(d)) break;
        DiagnosticLocation l = face_location(t);
        l.detail = "zero-length edge collapsed";
        d.where.push_back(std::move(l));
      }
      for (auto& l : split_where) {
        if (!room(d)) break;
        d.where.push_back(std::move(l));
      }
    }
    {
      std::vector<std::uint32_t> left = unrepaired;
      for (std::uint32_t t : pending)
        if (!removed_[t]) left.push_back(t);
      if (!left.empty()) {
        Diagnostic& d =
            add(Severity::error, "degenerate_triangle",
                plural(left.size(), "triangle has", "triangles have") +
                    " zero area (collinear corners or a zero-length edge) and could not be removed "
                    "without changing the surface" +
                    std::string(opt_.repair_degenerate
                                    ? " (no single face across the longest edge to split)"
                                    : " (repair is switched off)") +
                    ": remove or re-triangulate them in the modelling tool",
                left.size());
        for (std::uint32_t t : left) {
          if (!room(d)) break;
          d.where.push_back(face_location(t));
        }
      }
    }
  }

  void compact() {
    std::size_t w = 0;
    for (std::size_t t = 0; t < tris_.size(); ++t) {
      if (removed_[t]) continue;
      tris_[w] = tris_[t];
      orig_[w] = orig_[t];
      ++w;
    }
    tris_.resize(w);
    orig_.resize(w);
    removed_.assign(w, 0);
  }

  // ---- topology ------------------------------------------------------------
  std::uint32_t he_source(std::uint32_t he) const { return tris_[he / 3][he % 3]; }
  std::uint32_t he_target(std::uint32_t he) const { return tris_[he / 3][(he % 3 + 1) % 3]; }

  static constexpr std::int64_t kBorder = -1, kNonManifold = -2;

  void analyse_topology() {
    const std::size_t n = tris_.size();
    const std::size_t nh = 3 * n;
    std::vector<std::pair<std::uint64_t, std::uint32_t>> edges(nh);
    for (std::uint32_t h = 0; h < nh; ++h) edges[h] = {edge_key(he_source(h), he_target(h)), h};
    tbb::parallel_sort(edges.begin(), edges.end());
    mate_.assign(nh, kBorder);
    std::vector<std::uint32_t> border, nm_edges;  // one half-edge per edge
    std::vector<char> on_nm_edge(pts_.size(), 0);
    for (std::size_t i = 0; i < nh;) {
      std::size_t j = i + 1;
      while (j < nh && edges[j].first == edges[i].first) ++j;
      const std::size_t k = j - i;
      if (k == 1) {
        border.push_back(edges[i].second);
      } else if (k == 2) {
        mate_[edges[i].second] = edges[i + 1].second;
        mate_[edges[i + 1].second] = edges[i].second;
      } else {
        for (std::size_t q = i; q < j; ++q) mate_[edges[q].second] = kNonManifold;
        nm_edges.push_back(edges[i].second);
        on_nm_edge[he_source(edges[i].second)] = on_nm_edge[he_target(edges[i].second)] = 1;
      }
      i = j;
    }

    if (!border.empty()) report_holes(border);

    if (!nm_edges.empty()) {
      Diagnostic& d = add(
          Severity::error, "non_manifold_edge",
          plural(nm_edges.size(), "edge is", "edges are") +
              " shared by more than two faces (e.g. walls of adjacent buildings meeting on a line, "
              "or a building standing on the terrain without being joined to it): the surface "
              "is not a 2-manifold. Run `urbanvoro assemble` or join the parts in the modelling "
              "tool",
          nm_edges.size());
      for (std::uint32_t h : nm_edges) {
        if (!room(d)) break;
        DiagnosticLocation l = face_location(h / 3);
        const std::uint32_t a = he_source(h), b = he_target(h);
        l.point = (user(a) + user(b)) * 0.5;
        std::size_t faces = 0;
        std::set<std::string> patches;
        const std::uint64_t key = edge_key(a, b);
        auto it = std::lower_bound(edges.begin(), edges.end(), std::make_pair(key, 0u));
        for (; it != edges.end() && it->first == key; ++it) {
          ++faces;
          patches.insert(patch_name_of_original(orig_[it->second / 3]));
          if (it->second / 3 != h / 3 && l.other_face < 0) l.other_face = orig_[it->second / 3];
        }
        l.detail = "edge shared by " + std::to_string(faces) + " faces of " + join(patches);
        d.where.push_back(std::move(l));
      }
    }

    // Shells and a consistent orientation: breadth-first over manifold edges;
    // the neighbour across an edge must run it the other way (thesis §4.1:
    // outward normals are needed to tell the fluid side of every face).
    shell_.assign(n, UINT32_MAX);
    rel_flip_.assign(n, 0);
    shell_count_ = 0;
    std::vector<std::uint32_t> queue;
    queue.reserve(n);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> conflicts;
    for (std::uint32_t seed = 0; seed < n; ++seed) {
      if (shell_[seed] != UINT32_MAX) continue;
      const std::uint32_t s = static_cast<std::uint32_t>(shell_count_++);
      shell_[seed] = s;
      queue.clear();
      queue.push_back(seed);
      for (std::size_t qi = 0; qi < queue.size(); ++qi) {
        const std::uint32_t t = queue[qi];
        for (int k = 0; k < 3; ++k) {
          const std::int64_t m = mate_[3 * t + k];
          if (m < 0) continue;
          const std::uint32_t u = static_cast<std::uint32_t>(m) / 3;
          const bool same_direction =
              he_source(3 * t + k) == he_source(static_cast<std::uint32_t>(m));
          const char want = rel_flip_[t] ^ (same_direction ? 1 : 0);
          if (shell_[u] == UINT32_MAX) {
            shell_[u] = s;
            rel_flip_[u] = want;
            queue.push_back(u);
          }
        }
      }
    }
    for (std::uint32_t h = 0; h < nh; ++h) {
      const std::int64_t m = mate_[h];
      if (m < 0 || static_cast<std::uint32_t>(m) < h) continue;
      const std::uint32_t t = h / 3, u = static_cast<std::uint32_t>(m) / 3;
      const bool same_direction = he_source(h) == he_source(static_cast<std::uint32_t>(m));
      if ((rel_flip_[t] ^ (same_direction ? 1 : 0)) != rel_flip_[u]) conflicts.emplace_back(t, u);
    }
    if (!conflicts.empty()) {
      Diagnostic& d = add(Severity::error, "non_orientable",
                          "the surface cannot be oriented consistently (" +
                              plural(conflicts.size(), "edge", "edges") +
                              " where the two faces disagree whichever way they are flipped, as "
                              "on a Moebius strip): it cannot bound a fluid region",
                          conflicts.size());
      for (auto [a, b] : conflicts) {
        if (!room(d)) break;
        DiagnosticLocation l = face_location(a);
        l.other_face = orig_[b];
        d.where.push_back(std::move(l));
      }
    }

    // Non-manifold vertices: the faces around a vertex must form one fan
    // (connected through manifold edges at that vertex).
    UnionFind corners(nh);
    for (std::uint32_t h = 0; h < nh; ++h) {
      const std::int64_t m = mate_[h];
      if (m < 0 || static_cast<std::uint32_t>(m) < h) continue;
      const std::uint32_t t = h / 3, u = static_cast<std::uint32_t>(m) / 3;
      // Corner c of triangle t sits at he_source(3t + c).
      auto corner_of = [&](std::uint32_t tri, std::uint32_t v) {
        for (std::uint32_t c = 0; c < 3; ++c)
          if (tris_[tri][c] == v) return 3 * tri + c;
        return 3 * tri;
      };
      const std::uint32_t a = he_source(h), b = he_target(h);
      corners.unite(corner_of(t, a), corner_of(u, a));
      corners.unite(corner_of(t, b), corner_of(u, b));
    }
    std::vector<std::uint32_t> fans(pts_.size(), 0), a_face(pts_.size(), 0);
    for (std::uint32_t c = 0; c < nh; ++c)
      if (corners.find(c) == c) {
        const std::uint32_t v = tris_[c / 3][c % 3];
        ++fans[v];
        a_face[v] = c / 3;
      }
    std::vector<std::uint32_t> nm_vertices;
    for (std::uint32_t v = 0; v < pts_.size(); ++v)
      if (fans[v] > 1 && !on_nm_edge[v]) nm_vertices.push_back(v);
    if (!nm_vertices.empty()) {
      Diagnostic& d = add(Severity::error, "non_manifold_vertex",
                          plural(nm_vertices.size(), "vertex joins", "vertices join") +
                              " parts of the surface that share no edge there (e.g. two "
                              "buildings touching at a corner): the surface is not a 2-manifold. "
                              "Separate the parts or join them along a face",
                          nm_vertices.size());
      for (std::uint32_t v : nm_vertices) {
        if (!room(d)) break;
        DiagnosticLocation l = face_location(a_face[v]);
        l.point = user(v);
        l.detail = std::to_string(fans[v]) + " separate fans of faces meet at this vertex";
        d.where.push_back(std::move(l));
      }
    }
    topology_ok_ = border.empty() && nm_edges.empty() && conflicts.empty() && nm_vertices.empty();
  }

  void report_holes(const std::vector<std::uint32_t>& border) {
    // A hole is a connected set of border edges (robust to inconsistent
    // orientation, where the border half-edges do not chain head to tail).
    std::unordered_map<std::uint32_t, std::uint32_t> id;
    id.reserve(border.size() * 2);
    for (std::uint32_t h : border) {
      id.emplace(he_source(h), static_cast<std::uint32_t>(id.size()));
      id.emplace(he_target(h), static_cast<std::uint32_t>(id.size()));
    }
    UnionFind uf(id.size());
    for (std::uint32_t h : border) uf.unite(id[he_source(h)], id[he_target(h)]);
    struct Hole {
      std::size_t edges = 0;
      std::uint32_t first = 0;
      std::set<std::string> patches;
    };
    std::unordered_map<std::uint32_t, std::size_t> hole_of_root;
    std::vector<Hole> holes;
    for (std::uint32_t h : border) {
      const std::uint32_t r = uf.find(id[he_source(h)]);
      auto [it, inserted] = hole_of_root.emplace(r, holes.size());
      if (inserted) holes.push_back(Hole{0, h, {}});
      Hole& hole = holes[it->second];
      ++hole.edges;
      if (hole.patches.size() < 8) hole.patches.insert(patch_name_of_original(orig_[h / 3]));
    }
    Diagnostic& d =
        add(Severity::error, "open_boundary",
            "the surface is not closed: " + plural(holes.size(), "hole", "holes") + " (" +
                plural(border.size(), "border edge", "border edges") +
                " used by only one face). The domain boundary must be watertight: close the "
                "holes (a missing face, unstitched parts) in the modelling tool",
            holes.size());
    for (const Hole& hole : holes) {
      if (!room(d)) break;
      DiagnosticLocation l = face_location(hole.first / 3);
      l.point = (user(he_source(hole.first)) + user(he_target(hole.first))) * 0.5;
      l.detail =
          "hole bounded by " + plural(hole.edges, "edge", "edges") + " of " + join(hole.patches);
      d.where.push_back(std::move(l));
    }
  }

  // ---- geometry ------------------------------------------------------------
  void check_intersections() {
    const auto pairs = detail::find_intersecting_pairs(pts_, tris_, opt_.parallel);
    if (pairs.empty()) return;
    std::size_t coplanar = 0, between_shells = 0;
    for (const auto& p : pairs) {
      coplanar += p.coplanar_overlap;
      between_shells += shell_[p.first] != shell_[p.second];
    }
    intersections_found_ = true;
    Diagnostic& d = add(
        Severity::error, "self_intersection",
        plural(pairs.size(), "pair", "pairs") + " of faces intersect (" + std::to_string(coplanar) +
            " overlapping in a common plane, " + std::to_string(between_shells) +
            " between different shells): the boundary must not cross or overlap itself. Resolve "
            "the intersections (e.g. partition walls between adjacent buildings, buildings "
            "reaching below the terrain) with `urbanvoro assemble` or in the modelling tool",
        pairs.size());
    for (const auto& p : pairs) {
      if (!room(d)) break;
      DiagnosticLocation l = face_location(p.first);
      l.other_face = orig_[p.second];
      l.detail = std::string(p.coplanar_overlap ? "overlaps" : "crosses") + " face " +
                 std::to_string(orig_[p.second]) + " at " + soup_.describe_source(orig_[p.second]) +
                 " (" + patch_name_of_original(orig_[p.second]) + ")" +
                 (shell_[p.first] != shell_[p.second] ? ", another shell" : "");
      d.where.push_back(std::move(l));
    }
  }

  double signed_volume6(const Triangle& tr, const Vec3& ref) const {
    const Vec3 a = pts_[tr[0]] - ref, b = pts_[tr[1]] - ref, c = pts_[tr[2]] - ref;
    return dot(a, cross(b, c));
  }

  // Where two faces meet at an edge and nearly coincide (the surface folds
  // back on itself; a knife-thin solid or a slot of fluid between them), the
  // domain is valid but no point near the edge is co-smooth with the sheet
  // facing it, so refinement must shrink the spheres there towards zero (C1,
  // thesis §3.2.3) and may not converge. Worth knowing before a long run.
  void warn_sharp_folds() {
    constexpr double kFoldDeg = 10;
    const double cos_limit = -std::cos(kFoldDeg * M_PI / 180);
    const std::size_t n = tris_.size();
    auto normal = [&](std::uint32_t t) {
      const Triangle& tr = tris_[t];
      Vec3 nn = cross(pts_[tr[1]] - pts_[tr[0]], pts_[tr[2]] - pts_[tr[0]]);
      const double l = length(nn);
      nn = l > 0 ? nn / l : Vec3{};
      return flip_[t] ? -1.0 * nn : nn;
    };
    std::vector<std::pair<double, std::uint32_t>> folds;  // (dihedral, half-edge)
    for (std::uint32_t t = 0; t < n; ++t)
      for (int k = 0; k < 3; ++k) {
        const std::int64_t m = mate_[3 * t + k];
        if (m < 0 || static_cast<std::uint32_t>(m / 3) <= t) continue;
        const double c = dot(normal(t), normal(static_cast<std::uint32_t>(m / 3)));
        if (c < cos_limit)
          folds.emplace_back(180 - std::acos(std::clamp(c, -1.0, 1.0)) * 180 / M_PI, 3 * t + k);
      }
    if (folds.empty()) return;
    std::sort(folds.begin(), folds.end());
    char buf[160];
    std::snprintf(buf, sizeof buf, "%.2g", folds.front().first);
    Diagnostic& d = add(
        Severity::warning, "sharp_fold",
        plural(folds.size(), "edge folds", "edges fold") + " sharper than " +
            std::to_string(static_cast<int>(kFoldDeg)) + " degrees (the sharpest " + buf +
            "): the two faces nearly coincide, so refinement's spheres must shrink towards zero "
            "there and it may not converge; open the angle or close the gap (for City4CFD "
            "output, `urbanvoro assemble`'s --snap-tolerance)",
        folds.size());
    for (const auto& [deg, he] : folds) {
      if (!room(d)) break;
      const std::uint32_t t = he / 3, k = he % 3;
      const std::uint32_t u = static_cast<std::uint32_t>(mate_[he] / 3);
      DiagnosticLocation l = face_location(t);
      l.other_face = orig_[u];
      l.point = 0.5 * (user(tris_[t][k]) + user(tris_[t][(k + 1) % 3]));
      std::snprintf(buf, sizeof buf, "fold of %.2g degrees between %s and %s", deg,
                    patch_name_of_original(orig_[t]).c_str(),
                    patch_name_of_original(orig_[u]).c_str());
      l.detail = buf;
      d.where.push_back(std::move(l));
    }
  }

  void orient_and_measure() {
    const std::size_t n = tris_.size();
    BoundingBox box;
    for (const Triangle& tr : tris_)
      for (auto v : tr) box.add(pts_[v]);
    const Vec3 ref = box.center();
    // Volume of each shell as oriented by the breadth-first search.
    std::vector<double> vol(shell_count_, 0.0);
    std::vector<std::size_t> size(shell_count_, 0);
    for (std::uint32_t t = 0; t < n; ++t) {
      const double v = signed_volume6(tris_[t], ref) / 6.0;
      vol[shell_[t]] += rel_flip_[t] ? -v : v;
      ++size[shell_[t]];
    }
    // Nesting (only meaningful for closed, non-intersecting shells): a shell
    // enclosed an odd number of times bounds a solid inside the fluid, so its
    // normals must point into it (negative volume).
    std::vector<int> depth(shell_count_, 0);
    const bool can_nest = topology_ok_ && !intersections_found_ && !has_errors();
    if (can_nest && shell_count_ > 1) {
      std::vector<Triangle> oriented(tris_);
      for (std::uint32_t t = 0; t < n; ++t)
        if (rel_flip_[t]) std::swap(oriented[t][1], oriented[t][2]);
      depth = detail::shell_nesting_depth(pts_, oriented, shell_, shell_count_);
    }
    std::vector<char> shell_flip(shell_count_, 0);
    for (std::size_t s = 0; s < shell_count_; ++s) {
      const bool want_positive = depth[s] % 2 == 0;
      shell_flip[s] = (vol[s] > 0) != want_positive && vol[s] != 0;
      if (shell_flip[s]) vol[s] = -vol[s];
    }
    flip_.resize(n);
    std::vector<std::size_t> changed(shell_count_, 0);
    for (std::uint32_t t = 0; t < n; ++t) {
      flip_[t] = rel_flip_[t] ^ shell_flip[shell_[t]];
      changed[shell_[t]] += flip_[t];
    }
    // Report: faces that disagreed with their shell, and shells that were
    // (mostly) oriented into the fluid.
    std::vector<std::uint32_t> inconsistent;
    std::size_t inconsistent_count = 0;
    std::vector<std::size_t> inward;
    for (std::size_t s = 0; s < shell_count_; ++s) {
      if (changed[s] == 0) continue;
      const bool mostly_inward = 2 * changed[s] > size[s];
      if (mostly_inward) inward.push_back(s);
      inconsistent_count += mostly_inward ? size[s] - changed[s] : changed[s];
    }
    if (inconsistent_count > 0)
      for (std::uint32_t t = 0; t < n && inconsistent.size() < opt_.max_locations; ++t) {
        const std::size_t s = shell_[t];
        if (changed[s] == 0) continue;
        const bool mostly_inward = 2 * changed[s] > size[s];
        if (flip_[t] != mostly_inward) inconsistent.push_back(t);
      }
    if (inconsistent_count > 0) {
      Diagnostic& d = add(Severity::warning, "inconsistent_orientation",
                          plural(inconsistent_count, "face was", "faces were") +
                              " oriented against the neighbouring faces and re-oriented, so "
                              "that all normals point out of the fluid",
                          inconsistent_count);
      for (std::uint32_t t : inconsistent) d.where.push_back(face_location(t));
    }
    // Which way is out of the fluid is only defined for a closed surface.
    if (!inward.empty() && topology_ok_) {
      std::vector<std::uint32_t> first_face(shell_count_, UINT32_MAX);
      for (std::uint32_t t = n; t-- > 0;) first_face[shell_[t]] = t;
      Diagnostic& d = add(Severity::warning, "inward_orientation",
                          plural(inward.size(), "shell had", "shells had") +
                              " normals pointing into the fluid and was flipped, so that all "
                              "normals point out of the fluid",
                          inward.size());
      for (std::size_t s : inward) {
        if (!room(d)) break;
        DiagnosticLocation l = face_location(first_face[s]);
        l.detail = "shell " + std::to_string(s) + " (" + std::to_string(size[s]) + " faces)";
        d.where.push_back(std::move(l));
      }
    }
    shell_volume_ = vol;
    shell_depth_ = depth;
    total_volume_ = std::accumulate(vol.begin(), vol.end(), 0.0);
    if (can_nest && !(total_volume_ > 0)) {
      add(Severity::error, "improper_nesting",
          "the shells do not enclose a fluid region of positive volume (enclosed volume " +
              std::to_string(total_volume_) + "): check that the domain box encloses the buildings",
          1);
    }
    if (shell_count_ > 1 && !can_nest) {
      add(Severity::info, "shells",
          "the surface has " + std::to_string(shell_count_) +
              " shells (connected through manifold edges); how they nest is determined once the "
              "errors are fixed",
          shell_count_);
    } else if (shell_count_ > 1) {
      std::size_t outer = 0;
      for (int dd : depth) outer += dd % 2 == 0;
      add(Severity::info, "shells",
          "the surface has " + std::to_string(shell_count_) + " shells: " +
              plural(outer, "outer boundary", "outer boundaries") + " of fluid regions and " +
              plural(shell_count_ - outer, "solid", "solids") + " inside them",
          shell_count_);
    }
  }

  void fill_domain() {
    Domain& dom = out_.domain;
    const std::size_t n = tris_.size();
    TriangleSoup& s = dom.surface;
    s.patch_names = soup_.patch_names;
    s.source_files = soup_.source_files;
    s.origin = soup_.origin;
    std::vector<std::uint32_t> new_index(pts_.size(), UINT32_MAX);
    s.triangles.resize(n);
    s.triangle_patch.resize(n);
    const bool have_source = soup_.triangle_source.size() == soup_.triangles.size();
    if (have_source) s.triangle_source.resize(n);
    for (std::uint32_t t = 0; t < n; ++t) {
      Triangle tr = tris_[t];
      if (flip_[t]) std::swap(tr[1], tr[2]);
      for (auto& v : tr) {
        if (new_index[v] == UINT32_MAX) {
          new_index[v] = static_cast<std::uint32_t>(s.points.size());
          s.points.push_back(pts_[v]);
        }
        v = new_index[v];
      }
      s.triangles[t] = tr;
      s.triangle_patch[t] = soup_.triangle_patch[orig_[t]];
      if (have_source) s.triangle_source[t] = soup_.triangle_source[orig_[t]];
    }
    dom.original_triangle = orig_;
    dom.triangle_shell = shell_;
    dom.shell_count = shell_count_;
    dom.shells.assign(shell_count_, ShellSummary{});
    dom.patches.assign(s.patch_names.size(), PatchSummary{});
    for (std::size_t p = 0; p < s.patch_names.size(); ++p) dom.patches[p].name = s.patch_names[p];
    dom.bbox = BoundingBox{};
    dom.area = 0;
    for (std::uint32_t t = 0; t < n; ++t) {
      const Triangle& tr = s.triangles[t];
      const Vec3 &a = s.points[tr[0]], &b = s.points[tr[1]], &c = s.points[tr[2]];
      const double area = 0.5 * length(cross(b - a, c - a));
      PatchSummary& ps = dom.patches[s.triangle_patch[t]];
      ++ps.faces;
      ps.area += area;
      dom.area += area;
      ShellSummary& sh = dom.shells[shell_[t]];
      ++sh.faces;
      for (int k = 0; k < 3; ++k) sh.bbox.add(s.points[tr[k]]);
    }
    for (const Vec3& p : s.points) dom.bbox.add(p);
    for (std::size_t k = 0; k < shell_count_; ++k) {
      dom.shells[k].volume = shell_volume_[k];
      dom.shells[k].nesting_depth = shell_depth_[k];
    }
    dom.enclosed_volume = total_volume_;
  }

  TriangleSoup& soup_;
  const ValidationOptions& opt_;
  ValidationResult& out_;

  std::vector<Vec3> pts_;            // merged points (indices as in the soup)
  std::vector<Triangle> tris_;       // working triangles
  std::vector<std::uint32_t> orig_;  // working triangle -> soup triangle
  std::vector<char> removed_;
  std::vector<std::int64_t> mate_;    // half-edge 3t+k -> opposite half-edge, kBorder, kNonManifold
  std::vector<std::uint32_t> shell_;  // per working triangle
  std::vector<char> rel_flip_, flip_;
  std::size_t shell_count_ = 0;
  bool topology_ok_ = false;
  bool intersections_found_ = false;
  std::vector<double> shell_volume_;
  std::vector<int> shell_depth_;
  double total_volume_ = 0;
};

}  // namespace

ValidationResult validate(TriangleSoup soup, const ValidationOptions& options) {
  ValidationResult result;
  Validator(soup, options, result).run();
  return result;
}

}  // namespace urbanvoro
