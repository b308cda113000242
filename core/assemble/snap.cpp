// Geometric tolerance of assembly (issue 5, "Clean what is left"): details of
// an assembled City4CFD domain below `snap_tolerance` are snapped away.
//
// Why: the refinement's first sphere at a vertex may cover no surface point
// that is not co-smooth (C1) and no other vertex deeply (C4), thesis §3.2.3;
// C2/C3 then grade the whole neighbourhood down from it (§4.2.1). City4CFD's
// LoD1.2 footprints are accurate to ~10 cm, yet its output (and the Boolean
// union of touching buildings) has wall strips of 1–3 mm between two roof
// heights, terrain vertices millimetres off a wall line and vertices a few
// millimetres apart: each one pins a sphere at that size and refinement does
// not converge. Merging what lies closer than the tolerance costs a
// displacement below the data's own accuracy.
//
// How (choices by measurement on Delft_lod12.obj, see the report):
// 1. Vertex clusters: greedy, highest feature rank first (corner > feature
//    line > smooth; then a vertex of a non-building patch), each centre
//    absorbing the unassigned vertices within the tolerance. Centres are then
//    pairwise farther apart than the tolerance and no vertex moves farther
//    than it (union-find chains would not bound the displacement).
// 2. Vertex onto edge: a vertex within the tolerance of the interior of an
//    edge it is not an endpoint of is inserted into that edge (both faces
//    split there, so the surface stays conforming); the vertex moves onto
//    the edge when its rank is not higher than the edge's, the move leaves
//    no edge shorter than the tolerance and no vertex of its cluster moves
//    farther than the tolerance in all; otherwise it keeps its place, which
//    is only done where it is the apex of a sliver on that edge and makes
//    the faces less thin (an edge flip; anything else flip-flopped between
//    two vertices just beyond the tolerance, measured on Delft).
// 1–2 repeat on their own result until nothing snaps (a merge exposes the
//    next sliver: a row of footprint vertices 5 cm apart shrinks to every
//    other one, and only then lies within the tolerance of a terrain edge).
// 3. Faces with a repeated vertex are dropped, coincident pairs removed
//    (remove_coincident_faces: the two sides of a closed slot), and the
//    result validated. Where it is not valid, the vertices of the faces
//    validation names stay where they were and snapping is redone without
//    them; after 24 rounds without success the input is kept. The same is
//    done for every fold sharper than 30 degrees that the snapped surface
//    has and its input had not (valid, yet unmeshable), with the vertices
//    whose move tilted one of its two faces (a move within a face's plane
//    did not make the fold; only where no move tilted a face do all of
//    their vertices stay).
// Vertex clusters from a hash grid with cells of the tolerance (O(n)
// expected), edges near a vertex from a bounding-volume tree (O(log n)).
// Delft LoD1.2 (tolerance 0.1 m): 1 085 vertices merged, 729 inserted into
// edges, 54 left in place (9 folds and 17 narrow angles avoided); the whole
// assembly 24 s CPU (`urbanvoro assemble`, 2026-12-14).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "core/assemble/assemble.h"
#include "core/domain/geometry_tests.h"
#include "core/util/errors.h"
#include "core/util/topology.h"

namespace urbanvoro {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct CellHash {
  std::size_t operator()(const std::array<std::int64_t, 3>& c) const {
    std::uint64_t h = static_cast<std::uint64_t>(c[0]) * 73856093ULL;
    h ^= static_cast<std::uint64_t>(c[1]) * 19349663ULL;
    h ^= static_cast<std::uint64_t>(c[2]) * 83492791ULL;
    return static_cast<std::size_t>(h);
  }
};

/// Points bucketed in cubes of side `h`; a query within h visits 27 cells.
class PointGrid {
 public:
  PointGrid(double h, const std::vector<Vec3>& p) : h_(h), p_(p) {}
  void insert(std::uint32_t i) { cells_[cell(p_[i])].push_back(i); }
  std::array<std::int64_t, 3> cell(const Vec3& q) const {
    return {static_cast<std::int64_t>(std::floor(q.x / h_)),
            static_cast<std::int64_t>(std::floor(q.y / h_)),
            static_cast<std::int64_t>(std::floor(q.z / h_))};
  }
  template <class F>
  void near_cell(const std::array<std::int64_t, 3>& c, F&& f) const {
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = cells_.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == cells_.end()) continue;
          for (auto i : it->second) f(i);
        }
  }

 private:
  double h_;
  const std::vector<Vec3>& p_;
  std::unordered_map<std::array<std::int64_t, 3>, std::vector<std::uint32_t>, CellHash> cells_;
};

/// Bounding-volume hierarchy over edges (their boxes grown by `pad`): the
/// edges whose grown box contains a point. Long terrain edges (up to 230 m
/// in Delft) would fill thousands of grid cells; the tree visits O(log n).
class SegmentTree {
 public:
  SegmentTree(const std::vector<Vec3>& P, const std::vector<std::uint64_t>& edges, double pad)
      : edges_(edges) {
    boxes_.resize(edges_.size());
    for (std::size_t i = 0; i < edges_.size(); ++i) {
      BoundingBox b;
      b.add(P[static_cast<std::uint32_t>(edges_[i] >> 32)]);
      b.add(P[static_cast<std::uint32_t>(edges_[i])]);
      b.min = b.min - Vec3{pad, pad, pad};
      b.max = b.max + Vec3{pad, pad, pad};
      boxes_[i] = b;
    }
    order_.resize(edges_.size());
    std::iota(order_.begin(), order_.end(), std::uint32_t{0});
    if (!order_.empty()) build(0, order_.size());
  }
  template <class F>
  void near(const Vec3& q, F&& f) const {
    if (nodes_.empty()) return;
    std::vector<std::uint32_t> stack{0};
    while (!stack.empty()) {
      const Node& n = nodes_[stack.back()];
      stack.pop_back();
      if (!inside(n.box, q)) continue;
      if (n.left == UINT32_MAX) {
        for (std::size_t i = n.begin; i < n.end; ++i)
          if (inside(boxes_[order_[i]], q)) f(edges_[order_[i]]);
      } else {
        stack.push_back(n.left);
        stack.push_back(n.right);
      }
    }
  }

 private:
  struct Node {
    BoundingBox box;
    std::uint32_t left = UINT32_MAX, right = UINT32_MAX;
    std::size_t begin = 0, end = 0;
  };
  static bool inside(const BoundingBox& b, const Vec3& q) {
    return q.x >= b.min.x && q.x <= b.max.x && q.y >= b.min.y && q.y <= b.max.y && q.z >= b.min.z &&
           q.z <= b.max.z;
  }
  std::uint32_t build(std::size_t begin, std::size_t end) {
    const std::uint32_t id = static_cast<std::uint32_t>(nodes_.size());
    nodes_.emplace_back();
    BoundingBox box, centres;
    for (std::size_t i = begin; i < end; ++i) {
      box.add(boxes_[order_[i]].min);
      box.add(boxes_[order_[i]].max);
      centres.add((boxes_[order_[i]].min + boxes_[order_[i]].max) * 0.5);
    }
    nodes_[id].box = box;
    nodes_[id].begin = begin;
    nodes_[id].end = end;
    if (end - begin <= 8) return id;
    const Vec3 e = centres.max - centres.min;
    const int axis = e.x >= e.y && e.x >= e.z ? 0 : e.y >= e.z ? 1 : 2;
    const std::size_t mid = (begin + end) / 2;
    auto key = [&](std::uint32_t i) { return (boxes_[i].min[axis] + boxes_[i].max[axis]); };
    std::nth_element(order_.begin() + static_cast<std::ptrdiff_t>(begin),
                     order_.begin() + static_cast<std::ptrdiff_t>(mid),
                     order_.begin() + static_cast<std::ptrdiff_t>(end),
                     [&](std::uint32_t x, std::uint32_t y) { return key(x) < key(y); });
    const std::uint32_t l = build(begin, mid);
    const std::uint32_t r = build(mid, end);
    nodes_[id].left = l;
    nodes_[id].right = r;
    return id;
  }
  const std::vector<std::uint64_t>& edges_;
  std::vector<BoundingBox> boxes_;
  std::vector<std::uint32_t> order_;
  std::vector<Node> nodes_;
};

struct PosHash {
  std::size_t operator()(const Vec3& p) const {
    std::hash<double> h;
    return h(p.x) ^ (h(p.y) * 31) ^ (h(p.z) * 131);
  }
};
struct PosEq {
  bool operator()(const Vec3& a, const Vec3& b) const {
    return a.x == b.x && a.y == b.y && a.z == b.z;
  }
};

double signed_volume(const TriangleSoup& s) {
  double v = 0;
  for (const auto& t : s.triangles)
    v += dot(s.points[t[0]], cross(s.points[t[1]], s.points[t[2]])) / 6.0;
  return v;
}

Vec3 unit_normal(const std::vector<Vec3>& P, const Triangle& t) {
  const Vec3 n = cross(P[t[1]] - P[t[0]], P[t[2]] - P[t[0]]);
  const double l = length(n);
  return l > 0 ? n / l : Vec3{};
}

/// Feature rank per vertex (thesis §4.1.1's protected features): 3 corner
/// (feature degree other than 0 or 2), 2 on a feature line, 1 smooth. An
/// edge is a feature where its faces' patches differ or their normals differ
/// by more than the sharp angle, or where it is not used by exactly two faces.
std::vector<int> feature_rank(const std::vector<Vec3>& P, const std::vector<Triangle>& T,
                              const std::vector<std::uint32_t>& patch, double cos_sharp,
                              std::unordered_map<std::uint64_t, std::vector<std::uint32_t>>& ef) {
  std::vector<int> degree(P.size(), 0);
  std::vector<char> used(P.size(), 0);
  for (const auto& t : T)
    for (auto v : t) used[v] = 1;
  for (const auto& [key, faces] : ef) {
    bool feature = faces.size() != 2;
    if (!feature)
      feature = patch[faces[0]] != patch[faces[1]] ||
                dot(unit_normal(P, T[faces[0]]), unit_normal(P, T[faces[1]])) < cos_sharp;
    if (!feature) continue;
    ++degree[static_cast<std::uint32_t>(key >> 32)];
    ++degree[static_cast<std::uint32_t>(key)];
  }
  std::vector<int> rank(P.size(), 0);
  for (std::size_t v = 0; v < P.size(); ++v)
    rank[v] = !used[v] ? 0 : degree[v] == 0 ? 1 : degree[v] == 2 ? 2 : 3;
  return rank;
}

std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> edge_faces(
    const std::vector<Triangle>& T) {
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> ef;
  ef.reserve(2 * T.size());
  for (std::uint32_t f = 0; f < T.size(); ++f)
    for (int k = 0; k < 3; ++k) ef[edge_key(T[f][k], T[f][(k + 1) % 3])].push_back(f);
  return ef;
}

double smallest_angle(const std::vector<Vec3>& P, const Triangle& t) {
  double best = 180;
  for (int k = 0; k < 3; ++k) {
    const Vec3 u = P[t[(k + 1) % 3]] - P[t[k]], v = P[t[(k + 2) % 3]] - P[t[k]];
    const double lu = length(u), lv = length(v);
    if (!(lu > 0 && lv > 0)) return 0;
    best = std::min(best, std::acos(std::clamp(dot(u, v) / (lu * lv), -1.0, 1.0)) * 180 / kPi);
  }
  return best;
}

bool repeated(const Triangle& t) {
  return t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
}

/// Edges whose two faces close up to less than `min_deg` (the angle between
/// the face planes measured through the thin side: 180° on a flat surface,
/// 0° where the surface folds back onto itself), each as its endpoints'
/// positions (sorted) and its two faces. Only manifold edges of a
/// consistently oriented surface (a validated domain) are meaningful.
struct Fold {
  std::array<Vec3, 2> ends;
  std::array<std::uint32_t, 2> faces;
};
bool pos_less(const Vec3& a, const Vec3& b) {
  return a.x != b.x ? a.x < b.x : a.y != b.y ? a.y < b.y : a.z < b.z;
}
std::vector<Fold> sharp_folds(const TriangleSoup& s, double min_deg) {
  const double cos_limit = std::cos((180 - min_deg) * kPi / 180);
  std::vector<Fold> out;
  for (const auto& [key, faces] : edge_faces(s.triangles)) {
    if (faces.size() != 2) continue;
    const Vec3 n0 = unit_normal(s.points, s.triangles[faces[0]]);
    const Vec3 n1 = unit_normal(s.points, s.triangles[faces[1]]);
    if (!(dot(n0, n1) < cos_limit)) continue;
    Vec3 a = s.points[static_cast<std::uint32_t>(key >> 32)];
    Vec3 b = s.points[static_cast<std::uint32_t>(key)];
    if (pos_less(b, a)) std::swap(a, b);
    out.push_back({{a, b}, {faces[0], faces[1]}});
  }
  return out;
}

/// Pairs of sharp edges (their faces' normals further apart than the sharp
/// angle) at one vertex that make an angle below `min_deg` with each other,
/// each as the vertex and the two other ends (positions, the two ends
/// sorted). Snapping a building corner's roof
/// vertex onto the next building's corner 2.6 cm away tilts its vertical
/// edge by 5° towards the other corner's (Delft LoD1.2 at (-17.0, 51.0,
/// 3.98)): the two edges meet there in a wedge, a pinch between two fluid
/// regions where C1 (thesis §3.2.3) drives the spheres towards zero.
struct NarrowAngle {
  std::array<Vec3, 3> at;  // vertex, then the two other ends sorted
};
bool triple_less(const std::array<Vec3, 3>& a, const std::array<Vec3, 3>& b) {
  for (int k = 0; k < 3; ++k) {
    if (pos_less(a[k], b[k])) return true;
    if (pos_less(b[k], a[k])) return false;
  }
  return false;
}
std::vector<NarrowAngle> narrow_feature_angles(const TriangleSoup& s, double cos_sharp,
                                               double min_deg) {
  const double cos_limit = std::cos(min_deg * kPi / 180);
  std::vector<std::vector<std::uint32_t>> ends(s.points.size());
  for (const auto& [key, faces] : edge_faces(s.triangles)) {
    if (faces.size() != 2 || !(dot(unit_normal(s.points, s.triangles[faces[0]]),
                                   unit_normal(s.points, s.triangles[faces[1]])) < cos_sharp))
      continue;
    const auto a = static_cast<std::uint32_t>(key >> 32), b = static_cast<std::uint32_t>(key);
    ends[a].push_back(b);
    ends[b].push_back(a);
  }
  std::vector<NarrowAngle> out;
  for (std::uint32_t v = 0; v < ends.size(); ++v) {
    const auto& e = ends[v];
    for (std::size_t i = 0; i < e.size(); ++i)
      for (std::size_t j = i + 1; j < e.size(); ++j) {
        const Vec3 u = s.points[e[i]] - s.points[v], w = s.points[e[j]] - s.points[v];
        const double lu = length(u), lw = length(w);
        if (!(lu > 0 && lw > 0) || dot(u, w) / (lu * lw) < cos_limit) continue;
        NarrowAngle n{{s.points[v], s.points[e[i]], s.points[e[j]]}};
        if (pos_less(n.at[2], n.at[1])) std::swap(n.at[1], n.at[2]);
        out.push_back(n);
      }
  }
  return out;
}

/// One snapping attempt with `frozen` vertices left alone. Fills the counts
/// of `rep`; `origin_of` receives, per vertex of the result, the vertices of
/// `in` that went into it. `moved` (per vertex of `in`) is how far it has
/// moved in earlier passes (an upper bound); `moved_out` receives the same
/// for the result, and no vertex is moved beyond the tolerance in all.
TriangleSoup snap_once(const TriangleSoup& in, double tol, double cos_sharp,
                       const std::vector<char>& is_building_patch, const std::vector<char>& frozen,
                       const std::vector<double>& moved, SnapReport& rep,
                       std::vector<std::vector<std::uint32_t>>& origin_of,
                       std::vector<double>& moved_out) {
  const auto& P0 = in.points;
  const std::size_t nv = P0.size();
  auto ef0 = edge_faces(in.triangles);
  const std::vector<int> rank0 = feature_rank(P0, in.triangles, in.triangle_patch, cos_sharp, ef0);
  std::vector<char> on_ground(nv, 0);  // touches a non-building patch
  for (std::size_t f = 0; f < in.triangles.size(); ++f) {
    const auto p = in.triangle_patch[f];
    if (!(p < is_building_patch.size() && is_building_patch[p]))
      for (auto v : in.triangles[f]) on_ground[v] = 1;
  }

  // 1. Greedy clusters around the highest-ranked vertices.
  std::vector<std::uint32_t> order;
  for (std::uint32_t v = 0; v < nv; ++v)
    if (rank0[v] > 0) order.push_back(v);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    if (rank0[a] != rank0[b]) return rank0[a] > rank0[b];
    if (on_ground[a] != on_ground[b]) return on_ground[a] > on_ground[b];
    return a < b;
  });
  PointGrid grid(tol, P0);
  for (auto v : order)
    if (!frozen[v]) grid.insert(v);
  std::vector<std::uint32_t> rep_of(nv);
  std::iota(rep_of.begin(), rep_of.end(), 0u);
  std::vector<char> assigned(nv, 0);
  std::vector<double> reach = moved;  // farthest member of the cluster, from where it began
  const double tol2 = tol * tol;
  for (auto c : order) {
    if (assigned[c] || frozen[c]) continue;
    assigned[c] = 1;
    bool any = false;
    grid.near_cell(grid.cell(P0[c]), [&](std::uint32_t w) {
      if (assigned[w] || squared_distance(P0[w], P0[c]) >= tol2) return;
      const double d = distance(P0[w], P0[c]);
      if (moved[w] + d > tol) return;
      assigned[w] = 1;
      rep_of[w] = c;
      reach[c] = std::max(reach[c], moved[w] + d);
      ++rep.vertices_merged;
      any = true;
    });
    rep.clusters += any;
  }
  std::vector<Vec3> Q = P0;  // positions; a merged vertex takes its centre's
  std::vector<int> rank = rank0;
  std::vector<Triangle> T;
  std::vector<std::uint32_t> patch;
  std::vector<SourceLocation> source;
  const bool have_source = in.triangle_source.size() == in.triangles.size();
  for (std::size_t f = 0; f < in.triangles.size(); ++f) {
    Triangle t = in.triangles[f];
    for (auto& v : t) v = rep_of[v];
    if (repeated(t)) {
      ++rep.faces_removed;
      continue;
    }
    T.push_back(t);
    patch.push_back(in.triangle_patch[f]);
    if (have_source) source.push_back(in.triangle_source[f]);
  }

  // 2. Vertices onto the interior of nearby edges.
  auto ef = edge_faces(T);
  std::vector<char> used(nv, 0);
  for (const auto& t : T)
    for (auto v : t) used[v] = 1;
  struct Hit {
    double d = std::numeric_limits<double>::infinity();
    std::uint64_t edge = 0;
    double t = 0;
  };
  std::unordered_map<std::uint32_t, Hit> best;
  {
    std::vector<std::uint64_t> edges;
    edges.reserve(ef.size());
    for (const auto& [key, faces] : ef) {
      const std::uint32_t a = static_cast<std::uint32_t>(key >> 32),
                          b = static_cast<std::uint32_t>(key);
      if (faces.empty() || frozen[a] || frozen[b] || !(distance(Q[a], Q[b]) > tol)) continue;
      edges.push_back(key);
    }
    std::sort(edges.begin(), edges.end());
    const SegmentTree tree(Q, edges, tol);
    for (std::uint32_t w = 0; w < nv; ++w) {
      if (!used[w] || frozen[w]) continue;
      tree.near(Q[w], [&](std::uint64_t key) {
        const std::uint32_t a = static_cast<std::uint32_t>(key >> 32),
                            b = static_cast<std::uint32_t>(key);
        if (w == a || w == b) return;
        const Vec3 A = Q[a], AB = Q[b] - Q[a];
        const double L = length(AB);
        // Centres are farther apart than tol; one that is not keeps its
        // place (it was left in place by a failed round).
        if (squared_distance(Q[w], A) < tol2 || squared_distance(Q[w], Q[b]) < tol2) return;
        // Only along the edge's interior: a vertex that projects within half
        // the tolerance of an end is near that end rather than the edge, and
        // inserting it there would only bend the end's faces towards it (two
        // such vertices then insert themselves into each other's edges
        // forever).
        const double t = dot(Q[w] - A, AB) / (L * L);
        if (t * L < 0.5 * tol || (1 - t) * L < 0.5 * tol) return;
        const double d = distance(Q[w], A + AB * t);
        if (d >= tol) return;
        Hit& h = best[w];
        if (d < h.d || (d == h.d && key < h.edge)) h = Hit{d, key, t};
      });
    }
  }
  // Per edge, the vertices to insert, by parameter. All of them: a row of
  // vertices along one long edge (a zipper: a roof edge against the strip of
  // its neighbour) closes only when every one of them joins the edge.
  std::unordered_map<std::uint64_t, std::vector<std::pair<double, std::uint32_t>>> inserts;
  {
    std::vector<std::uint32_t> ws;
    for (const auto& [w, h] : best) ws.push_back(w);
    std::sort(ws.begin(), ws.end());
    for (auto w : ws) inserts[best[w].edge].emplace_back(best[w].t, w);
  }
  std::vector<std::uint64_t> keys;
  for (const auto& [k, l] : inserts) keys.push_back(k);
  std::sort(keys.begin(), keys.end());
  std::vector<char> inserted(nv, 0);
  for (auto key : keys) {
    auto& list = inserts[key];
    std::sort(list.begin(), list.end());
    std::uint32_t a = static_cast<std::uint32_t>(key >> 32);
    const std::uint32_t b = static_cast<std::uint32_t>(key);
    const Vec3 A = Q[a], AB = Q[b] - Q[a];
    const double L = length(AB);
    const auto fa = ef.find(key);
    if (fa == ef.end() || fa->second.empty()) continue;
    bool feature = fa->second.size() != 2;
    if (!feature)
      feature = patch[fa->second[0]] != patch[fa->second[1]] ||
                dot(unit_normal(Q, T[fa->second[0]]), unit_normal(Q, T[fa->second[1]])) < cos_sharp;
    const int edge_rank = feature ? 2 : 1;
    for (const auto& [t, w] : list) {
      if (inserted[w]) continue;
      // Split every face on the current sub-edge (a, b) at w.
      const std::uint64_t sub = edge_key(a, b);
      auto it = ef.find(sub);
      if (it == ef.end() || it->second.empty()) break;
      const std::vector<std::uint32_t> faces = it->second;
      // Moves onto the edge when its rank is not higher, the move leaves no
      // short edge and its cluster stays within the tolerance; otherwise it
      // keeps its place and the edge bends to it, which is only meaningful
      // where it is the apex of a sliver on that edge (joining two sheets
      // that merely pass close by without touching would fold them).
      const Vec3 p = A + AB * t;
      const bool move = rank[w] <= edge_rank && t * L >= tol && (1 - t) * L >= tol &&
                        reach[w] + distance(p, Q[w]) <= tol;
      bool apex = false;
      for (auto f : faces)
        for (auto x : T[f]) apex |= x == w;
      if (!move && !apex) continue;
      if (!move) {
        // Kept in place, the insertion is the flip of edge (a, b) into the
        // sliver's apex: only where it makes the two faces less thin, so
        // that two vertices just beyond the tolerance cannot flip the edge
        // between them back and forth.
        if (faces.size() != 2) continue;
        double before = 180, after = 180;
        for (auto f : faces) {
          before = std::min(before, smallest_angle(Q, T[f]));
          Triangle tr = T[f];
          std::uint32_t c = 0;
          for (auto x : tr)
            if (x != a && x != b) c = x;
          if (c == w) continue;
          // (a, b, c) -> (a, w, c) and (w, b, c), orientation irrelevant here.
          after = std::min(after, smallest_angle(Q, Triangle{a, w, c}));
          after = std::min(after, smallest_angle(Q, Triangle{w, b, c}));
        }
        if (!(after > before)) continue;
      }
      for (auto f : faces) {
        Triangle tr = T[f];
        int k = 0;
        while (k < 3 &&
               !((tr[k] == a && tr[(k + 1) % 3] == b) || (tr[k] == b && tr[(k + 1) % 3] == a)))
          ++k;
        if (k == 3) continue;
        const std::uint32_t u = tr[k], x = tr[(k + 1) % 3], c = tr[(k + 2) % 3];
        // (u, x, c) -> (u, w, c) and (w, x, c).
        auto drop_edge = [&](std::uint32_t p, std::uint32_t q, std::uint32_t face) {
          auto& v = ef[edge_key(p, q)];
          v.erase(std::remove(v.begin(), v.end(), face), v.end());
        };
        drop_edge(u, x, f);
        drop_edge(x, c, f);
        if (c == w) {
          // The sliver between w and the edge: both halves would repeat w.
          drop_edge(c, u, f);
          T[f] = {w, w, w};
          continue;
        }
        T[f] = {u, w, c};
        const std::uint32_t g = static_cast<std::uint32_t>(T.size());
        T.push_back({w, x, c});
        patch.push_back(patch[f]);
        if (have_source) source.push_back(source[f]);
        for (const auto& [p, q, face] :
             {std::tuple{u, w, f}, std::tuple{w, c, f}, std::tuple{w, x, g}, std::tuple{x, c, g},
              std::tuple{c, w, g}})
          ef[edge_key(p, q)].push_back(face);
      }
      if (move) Q[w] = p;
      rank[w] = std::max(rank[w], edge_rank);
      inserted[w] = 1;
      ++rep.vertices_onto_edges;
      a = w;
    }
  }

  // 3. Drop what became degenerate; compact.
  TriangleSoup out;
  out.origin = in.origin;
  out.patch_names = in.patch_names;
  out.source_files = in.source_files;
  std::vector<std::uint32_t> index(nv, UINT32_MAX);
  origin_of.clear();
  for (std::size_t f = 0; f < T.size(); ++f) {
    Triangle t = T[f];
    if (repeated(t)) {
      ++rep.faces_removed;
      continue;
    }
    for (auto& v : t) {
      if (index[v] == UINT32_MAX) {
        index[v] = static_cast<std::uint32_t>(out.points.size());
        out.points.push_back(Q[v]);
        origin_of.emplace_back();
      }
      v = index[v];
    }
    out.triangles.push_back(t);
    out.triangle_patch.push_back(patch[f]);
    if (have_source) out.triangle_source.push_back(source[f]);
  }
  rep.max_displacement = 0;
  moved_out.assign(out.points.size(), 0.0);
  for (std::uint32_t v = 0; v < nv; ++v) {
    const std::uint32_t r = rep_of[v];
    if (index[r] == UINT32_MAX) continue;
    origin_of[index[r]].push_back(v);
    double& m = moved_out[index[r]];
    m = std::max(m, moved[v] + distance(Q[r], P0[v]));
    rep.max_displacement = std::max(rep.max_displacement, m);
  }
  return out;
}

/// snap_once repeated on its own (unvalidated) result until nothing more
/// snaps: a merge or an insertion can bring a vertex within the tolerance of
/// an edge that did not exist before (a row of vertices along a footprint
/// shrinks to every other one, and the sliver between them and the terrain
/// edge appears only then). Same outputs as snap_once, composed.
TriangleSoup snap_sweeps(const TriangleSoup& in, double tol, double cos_sharp,
                         const std::vector<char>& is_building_patch,
                         const std::vector<char>& frozen, const std::vector<double>& moved,
                         SnapReport& rep, std::vector<std::vector<std::uint32_t>>& origin_of,
                         std::vector<double>& moved_out) {
  constexpr int kSweeps = 8;
  TriangleSoup cur =
      snap_once(in, tol, cos_sharp, is_building_patch, frozen, moved, rep, origin_of, moved_out);
  for (int sweep = 1; sweep < kSweeps; ++sweep) {
    std::vector<char> fz(cur.points.size(), 0);
    for (std::size_t v = 0; v < cur.points.size(); ++v)
      for (auto o : origin_of[v]) fz[v] |= frozen[o];
    SnapReport more;
    std::vector<std::vector<std::uint32_t>> origin2;
    std::vector<double> moved2;
    TriangleSoup next =
        snap_once(cur, tol, cos_sharp, is_building_patch, fz, moved_out, more, origin2, moved2);
    if (more.vertices_merged + more.vertices_onto_edges == 0) break;
    rep.clusters += more.clusters;
    rep.vertices_merged += more.vertices_merged;
    rep.vertices_onto_edges += more.vertices_onto_edges;
    rep.faces_removed += more.faces_removed;
    rep.max_displacement = std::max(rep.max_displacement, more.max_displacement);
    std::vector<std::vector<std::uint32_t>> composed(next.points.size());
    for (std::size_t v = 0; v < next.points.size(); ++v)
      for (auto mid : origin2[v])
        composed[v].insert(composed[v].end(), origin_of[mid].begin(), origin_of[mid].end());
    origin_of = std::move(composed);
    moved_out = std::move(moved2);
    cur = std::move(next);
  }
  return cur;
}

}  // namespace

void check_snap_tolerance(double tolerance, const BoundingBox& box) {
  if (!std::isfinite(tolerance) || tolerance < 0)
    throw CaseError("/assembly/snap_tolerance",
                    "snap_tolerance must be a length >= 0 in the input's units (0 = off), not " +
                        std::to_string(tolerance));
  const Vec3 e = box.max - box.min;
  const double smallest = std::min({e.x, e.y, e.z});
  if (tolerance > 0 && !(tolerance < 0.25 * smallest)) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "snap_tolerance %.6g is not small against the domain (its bounding box is "
                  "%.6g x %.6g x %.6g): snapping would merge the domain itself; use a value "
                  "below %.6g (City4CFD data: 0.05 to 0.2 m), or 0 to turn snapping off",
                  tolerance, e.x, e.y, e.z, 0.25 * smallest);
    throw CaseError("/assembly/snap_tolerance", buf);
  }
}

SnapReport snap_to_tolerance(TriangleSoup& surface, double tolerance, double sharp_angle_deg,
                             const std::vector<char>& is_building_patch,
                             const ValidationOptions& validation, ValidationResult* validated) {
  SnapReport rep;
  rep.tolerance = tolerance;
  BoundingBox box;
  for (const auto& p : surface.points) box.add(p);
  check_snap_tolerance(tolerance, box);
  rep.volume_before = rep.volume_after = std::abs(signed_volume(surface));
  if (tolerance == 0 || surface.triangles.empty()) return rep;
  const double cos_sharp = std::cos(sharp_angle_deg * kPi / 180);

  ValidationOptions all = validation;
  all.max_locations = std::numeric_limits<std::size_t>::max() / 2;
  // Snapping may also leave a valid surface that folds back on itself: a
  // sliver turned over when its vertices moved across each other (Delft
  // LoD1.2, Vegetation at (102.5, -3.6): one triangle upside down between
  // its neighbours, 0.5-2 degrees), or the bottom of a wall merged onto
  // its neighbour's while its top stays 2 cm away (a 0.5 degree wedge of
  // fluid). No point of such a fold is co-smooth with the sheet facing it a
  // few millimetres away, so C1 (thesis §3.2.3) drives the spheres towards
  // zero and refinement cannot converge. Where the snapped surface has a
  // fold sharper than this that the input did not have, the vertices of its
  // faces stay in place and snapping is redone, like a validation error.
  // 30 degrees, not 20: a high roof's corner snapped 9.7 cm down onto the
  // roof step below it (Delft LoD1.2 at (-54.1, 34.5, 6.48)) folds the roof
  // against its own facade at 28 degrees, and refinement stalled there.
  constexpr double kMinFoldDeg = 30;
  std::vector<std::array<Vec3, 2>> input_folds;
  for (const Fold& f : sharp_folds(surface, kMinFoldDeg)) input_folds.push_back(f.ends);
  auto ends_less = [](const std::array<Vec3, 2>& a, const std::array<Vec3, 2>& b) {
    return pos_less(a[0], b[0]) || (!pos_less(b[0], a[0]) && pos_less(a[1], b[1]));
  };
  std::sort(input_folds.begin(), input_folds.end(), ends_less);
  // The same for feature edges meeting at a narrow angle (see
  // narrow_feature_angles), a pinch where a fold is a wedge.
  std::vector<std::array<Vec3, 3>> input_narrow;
  constexpr double kMinEdgeAngleDeg = 10;
  for (const NarrowAngle& a : narrow_feature_angles(surface, cos_sharp, kMinEdgeAngleDeg))
    input_narrow.push_back(a.at);
  std::sort(input_narrow.begin(), input_narrow.end(), triple_less);
  constexpr int kRounds = 24;
  std::vector<char> frozen(surface.points.size(), 0);
  const std::vector<double> moved(surface.points.size(), 0.0);
  for (int round = 0; round < kRounds; ++round) {
    SnapReport counts;
    std::vector<std::vector<std::uint32_t>> origin_of;
    std::vector<double> moved_out;
    TriangleSoup snapped = snap_sweeps(surface, tolerance, cos_sharp, is_building_patch, frozen,
                                       moved, counts, origin_of, moved_out);
    ++rep.rounds;
    if (counts.vertices_merged + counts.vertices_onto_edges == 0) {
      if (round == 0) return rep;  // nothing closer than the tolerance
      rep.note = "snapping to tolerance " + std::to_string(tolerance) +
                 " made the domain invalid wherever it changed it";
      break;
    }
    AssembleReport coincident;
    const std::size_t before = snapped.triangles.size();
    TriangleSoup joined = remove_coincident_faces(snapped, is_building_patch, coincident);
    counts.faces_removed += before - joined.triangles.size();
    ValidationResult v = validate(joined, all);
    // The vertices of `in` that went into each snapped position.
    std::unordered_map<Vec3, std::uint32_t, PosHash, PosEq> at;
    for (std::uint32_t i = 0; i < snapped.points.size(); ++i) at.emplace(snapped.points[i], i);
    std::size_t newly = 0;
    auto freeze_face = [&](const TriangleSoup& s, std::int64_t f) {
      if (f < 0 || static_cast<std::size_t>(f) >= s.triangles.size()) return;
      for (auto x : s.triangles[f]) {
        auto it = at.find(s.points[x]);
        if (it == at.end()) continue;
        for (auto o : origin_of[it->second])
          if (!frozen[o]) {
            frozen[o] = 1;
            ++newly;
          }
      }
    };
    // A new fold: of the input vertices that went into its two faces'
    // points, those whose move tilted a face stay (put back where it was
    // alone, the vertex turns that face by more than kTiltDeg, or makes it
    // degenerate); a move within the face's plane did not make the fold and
    // may still snap. Keeping every vertex of both faces instead kept such
    // bystanders: at Delft LoD1.2's (-9.49, 56.40, 3.39) a 2.5 cm slot closed
    // at its foot only and folded its far wall onto a facade face whose apex
    // was a roof-step corner, into which the touch offset's corner 1 mm away
    // along the facade/roof line had merged; that 1 mm edge then stayed and
    // the refinement's spheres could not grade away from it (thesis §3.2.3
    // C2/C3: 21 triangles never covered). Only where no single move tilted
    // a face (vertices that slid across each other within one plane: a face
    // turned over) does every vertex of both faces stay, as before.
    constexpr double kTiltDeg = 0.05;
    const double cos_tilt = std::cos(kTiltDeg * kPi / 180);
    auto freeze_fold = [&](const TriangleSoup& s, const Fold& fold) {
      std::vector<std::uint32_t> culprits;
      for (auto face : fold.faces) {
        const Triangle& t = s.triangles[face];
        const Vec3 n = unit_normal(s.points, t);
        for (int k = 0; k < 3; ++k) {
          auto it = at.find(s.points[t[k]]);
          if (it == at.end()) continue;
          for (auto o : origin_of[it->second]) {
            if (PosEq{}(surface.points[o], s.points[t[k]])) continue;  // did not move
            std::array<Vec3, 3> q{s.points[t[0]], s.points[t[1]], s.points[t[2]]};
            q[k] = surface.points[o];
            const Vec3 m = cross(q[1] - q[0], q[2] - q[0]);
            const double lm = length(m);
            if (!(lm > 0) || dot(m / lm, n) < cos_tilt) culprits.push_back(o);
          }
        }
      }
      if (culprits.empty()) {
        for (auto face : fold.faces) freeze_face(s, face);
        return;
      }
      for (auto o : culprits)
        if (!frozen[o]) {
          frozen[o] = 1;
          ++newly;
        }
    };
    // The same for a pair of faces that intersect: the input vertices whose
    // move, undone alone, separates the pair stay; a big roof face whose far
    // corner took in the touch offset's corner 1 mm away is not kept from
    // snapping there by a crossing 4 m away at its other end (Delft LoD1.2
    // at (-12.66, 50.18, 3.37)). False where no single move separates them.
    auto freeze_crossing = [&](const TriangleSoup& s, std::int64_t f, std::int64_t g) {
      const std::int64_t nt = static_cast<std::int64_t>(s.triangles.size());
      if (f < 0 || g < 0 || f >= nt || g >= nt) return false;
      std::vector<std::uint32_t> ids;
      std::vector<Vec3> pts;
      std::vector<Triangle> pair(2);
      for (int i = 0; i < 2; ++i)
        for (int k = 0; k < 3; ++k) {
          const std::uint32_t x = s.triangles[i == 0 ? f : g][k];
          auto it = std::find(ids.begin(), ids.end(), x);
          if (it == ids.end()) {
            ids.push_back(x);
            pts.push_back(s.points[x]);
            it = ids.end() - 1;
          }
          pair[i][k] = static_cast<std::uint32_t>(it - ids.begin());
        }
      if (detail::find_intersecting_pairs(pts, pair, false).empty()) return false;
      std::vector<std::uint32_t> culprits;
      for (std::size_t j = 0; j < pts.size(); ++j) {
        auto it = at.find(pts[j]);
        if (it == at.end()) continue;
        for (auto o : origin_of[it->second]) {
          if (PosEq{}(surface.points[o], pts[j])) continue;  // did not move
          std::vector<Vec3> undone = pts;
          undone[j] = surface.points[o];
          if (detail::find_intersecting_pairs(undone, pair, false).empty()) culprits.push_back(o);
        }
      }
      for (auto o : culprits)
        if (!frozen[o]) {
          frozen[o] = 1;
          ++newly;
        }
      return !culprits.empty();
    };
    std::size_t new_folds = 0, new_narrow = 0;
    if (v.valid()) {
      for (const Fold& f : sharp_folds(v.domain.surface, kMinFoldDeg)) {
        if (std::binary_search(input_folds.begin(), input_folds.end(), f.ends, ends_less)) continue;
        ++new_folds;
        freeze_fold(v.domain.surface, f);
      }
      // A narrow angle: of the input vertices that went into its three
      // points, the one that moved farthest stays (the corner snapped
      // across to the other building's), the rest may still snap.
      // Folds first (as before narrow angles were looked at), then these.
      for (const NarrowAngle& a :
           new_folds > 0 ? std::vector<NarrowAngle>{}
                         : narrow_feature_angles(v.domain.surface, cos_sharp, kMinEdgeAngleDeg)) {
        if (std::binary_search(input_narrow.begin(), input_narrow.end(), a.at, triple_less))
          continue;
        ++new_narrow;
        std::uint32_t farthest = 0;
        double far_d = 0;
        for (const Vec3& q : a.at) {
          auto it = at.find(q);
          if (it == at.end()) continue;
          for (auto o : origin_of[it->second]) {
            const double d = distance(surface.points[o], q);
            if (!frozen[o] && d > far_d) {
              far_d = d;
              farthest = o;
            }
          }
        }
        if (far_d > 0) {
          frozen[farthest] = 1;
          ++newly;
        }
      }
      if (newly > 0 && round + 1 < kRounds) {
        rep.folds_prevented += new_folds;
        rep.narrow_angles_prevented += new_narrow;
      }
    }
    if (v.valid() && (new_folds + new_narrow == 0 || newly == 0 || round + 1 == kRounds)) {
      rep.narrow_angles_left = new_narrow;
      if (new_folds > 0) {
        rep.folds_left = new_folds;
        rep.note = std::to_string(new_folds) + " edges sharper than " +
                   std::to_string(static_cast<int>(kMinFoldDeg)) +
                   " degrees that snapping made could not be avoided";
      }
      rep.clusters = counts.clusters;
      rep.vertices_merged = counts.vertices_merged;
      rep.vertices_onto_edges = counts.vertices_onto_edges;
      rep.faces_removed = counts.faces_removed;
      rep.max_displacement = counts.max_displacement;
      for (auto f : frozen) rep.vertices_kept += f != 0;
      surface = v.domain.surface;
      rep.volume_after = v.domain.enclosed_volume;
      rep.applied = true;
      if (validated) *validated = std::move(v);
      return rep;
    }
    if (v.valid()) continue;  // the folds' vertices are frozen: snap again
    // Leave the vertices of every face validation names where they were
    // (all of their cluster), and snap again.
    std::string why;
    for (const auto& d : v.diagnostics.items) {
      if (d.severity != Severity::error) continue;
      if (why.empty()) why = d.kind + ": " + d.message;
      for (const auto& w : d.where) {
        if (d.kind == "self_intersection" && freeze_crossing(joined, w.face, w.other_face))
          continue;
        freeze_face(joined, w.face);
        freeze_face(joined, w.other_face);
      }
    }
    if (newly == 0) {
      rep.note = "snapping to tolerance " + std::to_string(tolerance) +
                 " would make the domain invalid (" + why +
                 ") where no vertex can be left in place";
      break;
    }
  }
  rep.reverted = true;
  if (rep.note.empty())
    rep.note = "snapping to tolerance " + std::to_string(tolerance) + " did not validate in " +
               std::to_string(rep.rounds) + " rounds";
  rep.note += "; nothing snapped, the surface is kept as it was";
  return rep;
}

}  // namespace urbanvoro
