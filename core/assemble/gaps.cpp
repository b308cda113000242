// Closing gaps narrower than the geometric tolerance between building solids
// before their union (issue 5; issue 3's Delft LoD1.2 divergence). Two
// City4CFD buildings whose facing walls stand a few centimetres apart leave,
// after the Boolean step, a slot of fluid that is a few centimetres wide; once
// snapping merges the points at one end of the slot (they are within the
// tolerance) and not those at the other (no point of the facing wall to snap
// to), the slot becomes a wedge of a fraction of a degree. VoroCrust's
// conditions C1/C2 (thesis §3.2.3) force the spheres to zero towards the
// apex line of such a wedge, so refinement cannot converge there. Here each
// vertex of a building that lies outside another building and closer to it
// than the tolerance moves onto that building's surface and `margin` (the
// touch offset) inside it: the facing walls then overlap and the union has
// no slot. Distances and inside tests on per-building AABB trees (CGAL, Epick;
// the moves are validated afterwards with exact predicates).
#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <numeric>

#include "core/assemble/boolean.h"
#include "core/domain/geometry_tests.h"

namespace urbanvoro::detail {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Side = CGAL::Side_of_triangle_mesh<Mesh, K>;
using Tree = Side::AABB_tree;  // the tree type Side_of_triangle_mesh expects

/// One building solid as a query structure: its surface, the AABB tree of
/// its faces (closest points) and the ray-parity inside test on that tree.
struct Solid {
  Mesh mesh;
  std::unique_ptr<Tree> tree;
  std::unique_ptr<Side> side;
  BoundingBox box;
};

Point P(const Vec3& v) {
  return {v.x, v.y, v.z};
}
Vec3 V(const Point& p) {
  return {p.x(), p.y(), p.z()};
}

Vec3 unit_normal(const PatchedMesh& m, std::size_t t) {
  const auto& tr = m.triangles[t];
  const Vec3 n = cross(m.points[tr[1]] - m.points[tr[0]], m.points[tr[2]] - m.points[tr[0]]);
  const double l = length(n);
  return l > 0 ? n / l : Vec3{0, 0, 0};
}

double signed_volume(const PatchedMesh& m) {
  double v = 0;
  for (const auto& t : m.triangles) v += dot(m.points[t[0]], cross(m.points[t[1]], m.points[t[2]]));
  return v / 6;
}

bool inside_box(const BoundingBox& b, const Vec3& p, double grow) {
  return p.x >= b.min.x - grow && p.x <= b.max.x + grow && p.y >= b.min.y - grow &&
         p.y <= b.max.y + grow && p.z >= b.min.z - grow && p.z <= b.max.z + grow;
}

bool boxes_meet(const BoundingBox& a, const BoundingBox& b, double grow) {
  return a.min.x <= b.max.x + grow && b.min.x <= a.max.x + grow && a.min.y <= b.max.y + grow &&
         b.min.y <= a.max.y + grow && a.min.z <= b.max.z + grow && b.min.z <= a.max.z + grow;
}

/// Why a moved solid cannot go to the Boolean step (empty: it can): the
/// moves must keep it free of self-intersections (validation's exact test,
/// as offset.cpp), every face pointing the way it did, and its volume.
std::string broken(const PatchedMesh& before, const PatchedMesh& after) {
  for (std::size_t t = 0; t < after.triangles.size(); ++t)
    if (dot(unit_normal(before, t), unit_normal(after, t)) <= 0) return "a face turned over";
  if (!(signed_volume(after) > 0)) return "it lost its volume";
  if (!find_intersecting_pairs(after.points, after.triangles, false).empty())
    return "it would intersect itself";
  return "";
}

}  // namespace

GapOutcome close_gaps_between_solids(std::vector<PatchedMesh>& solids, double tolerance,
                                     double margin) {
  GapOutcome out;
  out.tolerance = tolerance;
  out.margin = margin;
  const std::size_t n = solids.size();
  if (!(tolerance > 0) || !(margin > 0) || n < 2) return out;

  // Below this distance a point is on the other surface (a shared wall
  // line of touching buildings): no gap there.
  const double touching = 1e-3 * margin;
  // Solids as given (`S`) and, once moved, as moved (`M`).
  std::vector<std::unique_ptr<Solid>> S(n), M(n);
  auto make = [](const PatchedMesh& m) {
    auto s = std::make_unique<Solid>();
    for (const auto& p : m.points) {
      s->mesh.add_vertex(P(p));
      s->box.add(p);
    }
    for (const auto& t : m.triangles)
      s->mesh.add_face(Mesh::Vertex_index(t[0]), Mesh::Vertex_index(t[1]),
                       Mesh::Vertex_index(t[2]));
    return s;
  };
  for (std::size_t i = 0; i < n; ++i) S[i] = make(solids[i]);
  // Pairs of solids whose boxes come within twice the tolerance (a sweep
  // along x; a moved solid grows by less than that): only those can have
  // a gap to close.
  std::vector<std::vector<std::size_t>> near(n);
  {
    std::vector<std::size_t> order(n);
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return S[a]->box.min.x < S[b]->box.min.x; });
    const double reach = 2 * tolerance;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = i + 1; j < n && S[order[j]]->box.min.x <= S[order[i]]->box.max.x + reach;
           ++j)
        if (boxes_meet(S[order[i]]->box, S[order[j]]->box, reach)) {
          near[order[i]].push_back(order[j]);
          near[order[j]].push_back(order[i]);
        }
  }
  auto ready = [](Solid& s) -> Solid& {
    if (!s.tree) {
      // Every solid reaching here is a valid closed one (the caller's
      // validation): faces were added in order, face index = triangle index.
      s.tree = std::make_unique<Tree>(faces(s.mesh).first, faces(s.mesh).second, s.mesh);
      s.tree->accelerate_distance_queries();
      s.side = std::make_unique<Side>(*s.tree);
    }
    return s;
  };
  auto given = [&](std::size_t a) -> Solid& { return ready(*S[a]); };
  auto current = [&](std::size_t a) -> Solid& { return ready(M[a] ? *M[a] : *S[a]); };

  // Lower buildings first: a low building's wall moves into its taller
  // neighbour's (the slot is the low one's height), and the tall one's
  // wall, then met, stays straight instead of tilting over its full height
  // towards a wall that is moving anyway. Later solids measure against the
  // moved ones; a point shared by touching buildings moves once, the same
  // way in each (their partition wall stays common).
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return S[a]->box.max.z < S[b]->box.max.z; });
  std::map<std::array<double, 3>, std::pair<Vec3, std::size_t>> moved_to;  // to, into
  auto key = [](const Vec3& p) { return std::array<double, 3>{p.x, p.y, p.z}; };

  for (std::size_t b : order) {
    if (near[b].empty()) continue;
    const PatchedMesh& B = solids[b];
    // Vertices on a downward-facing face of B (its bottom, a copy of the
    // terrain beneath): moved sideways they could rise above the terrain
    // and open a sliver of fluid under the building, so they also go down
    // by as much as they move sideways (terrain slopes below 45°) plus the
    // margin; the difference with the domain then cuts the walls at the
    // terrain.
    std::vector<char> bottom(B.points.size(), 0);
    std::vector<std::vector<std::uint32_t>> faces_at(B.points.size());
    for (std::uint32_t t = 0; t < B.triangles.size(); ++t) {
      const bool down = unit_normal(B, t).z < -0.5;
      for (auto v : B.triangles[t]) {
        bottom[v] |= down;
        faces_at[v].push_back(t);
      }
    }
    PatchedMesh moved = B;
    std::vector<char> is_moved(B.points.size(), 0);
    std::vector<Vec3> approach_of(B.points.size(), Vec3{0, 0, 0});  // unit, towards the neighbour
    std::vector<std::size_t> owner_of(B.points.size(), n);          // the solid it moves into
    std::size_t count = 0, lowered = 0, unplaced = 0, kept = 0, in_contact = 0, kept_tilting = 0;
    double farthest = 0;
    for (std::size_t v = 0; v < B.points.size(); ++v) {
      const Vec3 p = B.points[v];
      Vec3 target{};
      bool placed = false;
      if (auto it = moved_to.find(key(p)); it != moved_to.end()) {
        target = it->second.first;  // moved with a touching neighbour
        owner_of[v] = it->second.second;
        placed = true;
      }
      double best = tolerance;
      std::size_t owner = n;
      Vec3 closest{};
      bool covered = false;  // strictly inside another solid, or met by a moved one
      for (std::size_t a : near[b]) {
        if (placed) break;
        const Solid& box_of = M[a] ? *M[a] : *S[a];
        if (!inside_box(box_of.box, p, tolerance)) continue;
        // On a touching neighbour's surface as given: no gap to that one.
        if (std::sqrt(given(a).tree->squared_distance(P(p))) < touching) continue;
        Solid& A = current(a);
        const auto cp = A.tree->closest_point(P(p));
        const double d = distance(p, V(cp));
        if (d >= tolerance) continue;
        if (d < touching || (*A.side)(P(p)) == CGAL::ON_BOUNDED_SIDE) {
          covered = true;
          break;
        }
        if (d < best) {
          best = d;
          owner = a;
          closest = V(cp);
        }
      }
      if (!placed) {
        if (covered || owner == n) continue;
        // A gap is fluid: half-way to A the point is outside B too. Not so
        // for a roof a centimetre above its touching neighbour's (the way
        // down runs along their shared wall): a step, which snapping takes.
        if ((*given(b).side)(P(0.5 * (p + closest))) != CGAL::ON_UNBOUNDED_SIDE) {
          ++in_contact;
          continue;
        }
        Solid& A = current(owner);
        // Past the closest point along the approach direction (which lies
        // in the inward cone of A's face, edge or corner there): strictly
        // inside A and clear of its surface by a tenth of the margin (far
        // above the Boolean step's rounding) at one, two or four margins
        // deep; else, one margin deep on A's surface (an approach in the
        // plane of one of A's faces: walls of the same depth side by side,
        // whose fronts then continue each other). A bottom vertex is tested
        // a tolerance higher: A's bottom lies on the same terrain, and below
        // it is no fluid.
        const Vec3 lift{0, 0, bottom[v] ? tolerance : 0.0};
        const Vec3 approach = (closest - p) / best;
        approach_of[v] = approach;
        owner_of[v] = owner;
        for (double depth : {1.0, 2.0, 4.0}) {
          const Vec3 q = closest + depth * margin * approach;
          const Point x = P(q + lift);
          if ((*A.side)(x) == CGAL::ON_BOUNDED_SIDE &&
              std::sqrt(A.tree->squared_distance(x)) >= 0.1 * margin) {
            target = q;
            placed = true;
            break;
          }
        }
        if (!placed) {
          const Vec3 q = closest + margin * approach;
          if ((*A.side)(P(q + lift)) != CGAL::ON_UNBOUNDED_SIDE) {
            target = q;
            placed = true;
          }
        }
        if (!placed) {
          ++unplaced;
          continue;
        }
        if (bottom[v]) target.z -= std::hypot(target.x - p.x, target.y - p.y) + margin;
      }
      // One vertex at a time: a move longer than a face next to it is
      // across (a needle of the bottom's terrain copy, a wall strip) would
      // turn that face over; such a vertex stays.
      moved.points[v] = target;
      bool turned = false;
      for (auto t : faces_at[v]) turned |= dot(unit_normal(B, t), unit_normal(moved, t)) <= 0;
      if (turned) {
        moved.points[v] = p;
        ++kept;
        continue;
      }
      is_moved[v] = 1;
      lowered += bottom[v];
      farthest = std::max(farthest, distance(p, target));
      ++count;
    }
    // A wall facing its neighbour and moved only in part tilts towards it: a
    // wall standing 3.6 cm in front of its neighbour's corner and running
    // 1.2 m past it (Delft LoD1.2 at (-10.6, 55.6)) moves its near end onto
    // the neighbour and not its far end, and then meets the neighbour's wall
    // at 0.77 degrees: a wedge where refinement cannot converge (C1), worse
    // than the parallel slot it replaces. So such a face keeps all its
    // points (and so, in turn, do the faces this leaves in part moved).
    // Measured against translating the whole plane instead: that left the
    // wedge at 1.33 degrees and gave LoD2.2 177 folds.
    const double facing = std::cos(20.0 * M_PI / 180);
    // Only where the moved face leaves the neighbour through a face nearly
    // parallel to it is there a wedge: a wall whose end stands within the
    // tolerance of the neighbour's corner, in line with the neighbour's
    // wall (Delft LoD1.2 at (-17.0, 51.0): two buildings' corners 2.6 cm
    // apart, their walls 7.7 mm out of line), tilts by a fraction of a
    // degree and leaves the neighbour through its other wall, at a right
    // angle: no wedge, and kept as it was the pinch between the corners
    // stays (snapping merges them into an edge of zero thickness).
    auto leaves_in_a_wedge = [&](std::uint32_t t) {
      const auto& tr = B.triangles[t];
      const Vec3 nm = unit_normal(moved, t);
      for (auto m : tr) {
        if (!is_moved[m]) continue;
        if (owner_of[m] == n) return true;  // moved with a touching neighbour: unknown
        Solid& A = current(owner_of[m]);
        for (auto u : tr) {
          if (is_moved[u]) continue;
          // A bottom vertex went below the terrain, and so below A's
          // bottom: tested a tolerance higher, as where it was placed.
          const Vec3 lift{0, 0, bottom[m] || bottom[u] ? tolerance : 0.0};
          Vec3 in = moved.points[m] + lift, out_p = moved.points[u] + lift;
          if ((*A.side)(P(out_p)) != CGAL::ON_UNBOUNDED_SIDE) continue;
          for (int k = 0; k < 48; ++k) {  // the point where the edge leaves A
            const Vec3 mid = 0.5 * (in + out_p);
            ((*A.side)(P(mid)) == CGAL::ON_BOUNDED_SIDE ? in : out_p) = mid;
          }
          const auto f = A.tree->closest_point_and_primitive(P(0.5 * (in + out_p))).second;
          std::array<Vec3, 3> q;
          int k = 0;
          for (auto h : CGAL::halfedges_around_face(A.mesh.halfedge(f), A.mesh))
            q[k++] = V(A.mesh.point(A.mesh.target(h)));
          Vec3 na = cross(q[1] - q[0], q[2] - q[0]);
          const double l = length(na);
          if (!(l > 0) || std::abs(dot(nm, na / l)) > facing) return true;
        }
      }
      return false;
    };
    for (bool again = count > 0; again;) {
      again = false;
      for (std::uint32_t t = 0; t < B.triangles.size(); ++t) {
        const auto& tr = B.triangles[t];
        const int n_moved = is_moved[tr[0]] + is_moved[tr[1]] + is_moved[tr[2]];
        if (n_moved == 0 || n_moved == 3) continue;
        const Vec3 nb = unit_normal(B, t);
        bool towards = false;
        for (auto v : tr)
          if (is_moved[v] && std::abs(dot(nb, approach_of[v])) > facing) towards = true;
        if (!towards || !leaves_in_a_wedge(t)) continue;
        for (auto v : tr)
          if (is_moved[v]) {
            is_moved[v] = 0;
            moved.points[v] = B.points[v];
            ++kept_tilting;
            --count;
            again = true;
          }
      }
    }
    lowered = 0;
    farthest = 0;
    for (std::size_t v = 0; v < B.points.size(); ++v)
      if (is_moved[v]) {
        lowered += bottom[v];
        farthest = std::max(farthest, distance(B.points[v], moved.points[v]));
      }
    out.vertices_unplaced += unplaced;
    out.vertices_kept += kept;
    out.vertices_kept_tilting += kept_tilting;
    out.vertices_in_contact += in_contact;
    if (count == 0) continue;
    const std::string why = broken(B, moved);
    if (!why.empty()) {
      out.reverted.emplace_back(b, why);
      continue;
    }
    for (std::size_t v = 0; v < B.points.size(); ++v)
      if (is_moved[v]) moved_to.emplace(key(B.points[v]), std::pair{moved.points[v], owner_of[v]});
    M[b] = make(moved);
    solids[b] = std::move(moved);
    out.changed.push_back(b);
    out.vertices_moved += count;
    out.vertices_lowered += lowered;
    out.max_displacement = std::max(out.max_displacement, farthest);
  }
  std::sort(out.changed.begin(), out.changed.end());
  return out;
}

}  // namespace urbanvoro::detail
