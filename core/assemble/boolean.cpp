// The only CGAL corefinement translation unit of assembly (slow to compile:
// keep it small). Exact constructions (Epeck) because City4CFD's partition
// walls overlap in common planes (issue 5: 1 285 coplanar overlaps in
// Delft LoD1.2), where inexact intersection points would break the result.
#include "core/assemble/boolean.h"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <memory>
#include <numeric>
#include <optional>

namespace urbanvoro::detail {
namespace {

using K = CGAL::Exact_predicates_exact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<K::Point_3>;
using Face = Mesh::Face_index;
namespace PMP = CGAL::Polygon_mesh_processing;

const char* const kPatch = "f:urbanvoro_patch";

Mesh::Property_map<Face, std::uint32_t> patch_map(const Mesh& m) {
  return m.property_map<Face, std::uint32_t>(kPatch).first;
}

/// Carries each face's patch through corefinement: split faces keep their
/// parent's, copied faces their source's (thesis §4.1: the boundary keeps
/// the input's patches).
struct PatchVisitor : PMP::Corefinement::Default_visitor<Mesh> {
  std::shared_ptr<std::uint32_t> current = std::make_shared<std::uint32_t>(0);
  void before_subface_creations(Face f, Mesh& m) { *current = patch_map(m)[f]; }
  void after_subface_created(Face f, Mesh& m) { patch_map(m)[f] = *current; }
  void after_face_copy(Face from, const Mesh& src, Face to, Mesh& dst) {
    patch_map(dst)[to] = patch_map(src)[from];
  }
};

Mesh to_mesh(const PatchedMesh& in) {
  Mesh m;
  auto pm = m.add_property_map<Face, std::uint32_t>(kPatch, 0).first;
  std::vector<Mesh::Vertex_index> v(in.points.size());
  for (std::size_t i = 0; i < in.points.size(); ++i)
    v[i] = m.add_vertex(K::Point_3(in.points[i].x, in.points[i].y, in.points[i].z));
  for (std::size_t t = 0; t < in.triangles.size(); ++t) {
    const auto& tr = in.triangles[t];
    const Face f = m.add_face(v[tr[0]], v[tr[1]], v[tr[2]]);
    if (f != Mesh::null_face()) pm[f] = in.patch[t];
  }
  return m;
}

void append(Mesh& to, const Mesh& from) {
  auto pto = patch_map(to);
  auto pfrom = patch_map(from);
  std::vector<Mesh::Vertex_index> v(from.number_of_vertices() + from.number_of_removed_vertices());
  for (auto x : from.vertices()) v[x] = to.add_vertex(from.point(x));
  for (auto f : from.faces()) {
    std::vector<Mesh::Vertex_index> c;
    for (auto x : CGAL::vertices_around_face(from.halfedge(f), from)) c.push_back(v[x]);
    const Face g = to.add_face(c);
    if (g != Mesh::null_face()) pto[g] = pfrom[f];
  }
}

CGAL::Bbox_3 bbox(const PatchedMesh& m) {
  CGAL::Bbox_3 b;
  for (const auto& p : m.points) b += CGAL::Bbox_3(p.x, p.y, p.z, p.x, p.y, p.z);
  return b;
}

/// Empty when `m` meets corefinement's preconditions: every face added
/// (2-manifold), closed, no self-intersection, a positive volume.
std::string cgal_precondition_violation(const PatchedMesh& in) {
  if (in.triangles.empty()) return "no faces";
  Mesh m = to_mesh(in);
  if (m.number_of_faces() != in.triangles.size()) return "not a 2-manifold";
  if (!CGAL::is_closed(m)) return "not closed";
  if (PMP::does_self_intersect(m)) return "intersects itself";
  if (!(PMP::volume(m) > 0)) return "encloses no volume (or is inside out)";
  return "";
}

std::size_t find(std::vector<std::size_t>& parent, std::size_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

}  // namespace

SubtractResult subtract_solids(const PatchedMesh& domain, const std::vector<PatchedMesh>& solids,
                               const SubtractOptions& options) {
  SubtractResult out;
  const std::size_t n = solids.size();
  // CGAL's corefinement has preconditions it does not check (closed,
  // 2-manifold, no self-intersection, bounding a volume); given anything else
  // it may abort or crash. Check every solid first and leave out, by name,
  // what does not meet them.
  std::vector<char> usable(n, 1);
  for (std::size_t i = 0; i < n; ++i) {
    std::string why = cgal_precondition_violation(solids[i]);
    if (!why.empty()) {
      usable[i] = 0;
      out.rejected_solids.emplace_back(i, std::move(why));
    }
  }
  // Clusters of solids whose boxes overlap (touching included, and within
  // twice the offset, which may make them overlap): only they can
  // intersect, so each is united on its own and the unions are disjoint.
  const double grow = 2 * options.touch_offset;
  std::vector<CGAL::Bbox_3> boxes(n);
  for (std::size_t i = 0; i < n; ++i) {
    const CGAL::Bbox_3 b = bbox(solids[i]);
    boxes[i] = CGAL::Bbox_3(b.xmin() - grow, b.ymin() - grow, b.zmin() - grow, b.xmax() + grow,
                            b.ymax() + grow, b.zmax() + grow);
  }
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return boxes[a].xmin() < boxes[b].xmin(); });
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n && boxes[order[j]].xmin() <= boxes[order[i]].xmax(); ++j)
      if (usable[order[i]] && usable[order[j]] &&
          CGAL::do_overlap(boxes[order[i]], boxes[order[j]])) {
        const std::size_t a = find(parent, order[i]), b = find(parent, order[j]);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
  std::vector<std::vector<std::size_t>> members(n);
  for (std::size_t i = 0; i < n; ++i)
    if (usable[i]) members[find(parent, i)].push_back(i);

  // Offset copies, made on demand (nullopt: the offset failed).
  std::vector<std::optional<PatchedMesh>> offset_copy(n);
  std::vector<char> offset_tried(n, 0), offset_method_scaled(n, 0);
  std::vector<double> offset_moved(n, 0);
  auto solid_mesh = [&](std::size_t i, bool offset) -> const PatchedMesh* {
    if (!offset) return &solids[i];
    if (!offset_tried[i]) {
      offset_tried[i] = 1;
      PatchedMesh m = solids[i];
      const OffsetOutcome o = offset_outward(m, options.touch_offset);
      if (o.ok && cgal_precondition_violation(m).empty()) {
        offset_copy[i] = std::move(m);
        offset_method_scaled[i] = o.method == "scaled";
        offset_moved[i] = o.max_displacement;
      }
    }
    return offset_copy[i] ? &*offset_copy[i] : nullptr;
  };

  struct Union {
    Mesh mesh;
    std::vector<std::size_t> united, failed;
    bool offset = false;
  };
  // The union of a group, leaving out (in `failed`) each solid CGAL refuses
  // to add (a non-manifold union), or whose offset failed.
  auto unite = [&](const std::vector<std::size_t>& group, bool offset) {
    Union u;
    u.offset = offset;
    u.mesh.add_property_map<Face, std::uint32_t>(kPatch, 0);
    for (std::size_t m : group) {
      const PatchedMesh* pm = solid_mesh(m, offset);
      if (!pm) {
        u.failed.push_back(m);
        continue;
      }
      Mesh b = to_mesh(*pm);
      bool ok = false;
      if (u.united.empty()) {
        u.mesh = std::move(b);
        ok = true;
      } else {
        Mesh attempt = u.mesh;  // corefinement may alter its inputs before refusing
        try {
          ok = PMP::corefine_and_compute_union(attempt, b, attempt,
                                               CGAL::parameters::visitor(PatchVisitor{}));
        } catch (const std::exception&) {
          ok = false;
        }
        if (ok) u.mesh = std::move(attempt);
      }
      (ok ? u.united : u.failed).push_back(m);
    }
    return u;
  };

  std::vector<Union> unions;  // per cluster
  for (const auto& group : members) {
    if (group.empty()) continue;
    ++out.clusters;
    Union u = unite(group, false);
    if (!u.failed.empty() && options.touch_offset > 0) {
      // Touching solids (a non-manifold union): offset the whole group.
      Union o = unite(group, true);
      if (o.failed.size() < u.failed.size()) u = std::move(o);
    }
    unions.push_back(std::move(u));
  }

  auto difference = [&](Mesh& d, Mesh& u) {
    Mesh attempt = d;
    bool ok = false;
    try {
      ok = PMP::corefine_and_compute_difference(attempt, u, attempt,
                                                CGAL::parameters::visitor(PatchVisitor{}));
    } catch (const std::exception&) {
      ok = false;
    }
    if (ok) d = std::move(attempt);
    return ok;
  };
  auto all_of = [&]() {
    Mesh all;
    all.add_property_map<Face, std::uint32_t>(kPatch, 0);
    for (const auto& u : unions)
      if (!u.united.empty()) append(all, u.mesh);
    return all;
  };
  Mesh d = to_mesh(domain);
  Mesh all = all_of();
  bool ok = difference(d, all);
  if (!ok && options.touch_offset > 0) {
    // Some union meets the domain's boundary in a non-manifold way (a
    // footprint edge on the terrain's closed gap, a roof line touching a
    // neighbour): offset every group not offset yet, so that every building
    // cuts the terrain transversally, and try the one-shot difference again.
    bool changed = false;
    for (std::size_t g = 0; g < unions.size(); ++g) {
      if (unions[g].offset) continue;
      std::vector<std::size_t> group = unions[g].united;
      group.insert(group.end(), unions[g].failed.begin(), unions[g].failed.end());
      std::sort(group.begin(), group.end());
      Union o = unite(group, true);
      if (o.failed.size() <= unions[g].failed.size()) {
        unions[g] = std::move(o);
        changed = true;
      }
    }
    if (changed) {
      all = all_of();
      ok = difference(d, all);
    }
  }
  if (!ok) {
    // Find the groups the difference fails on: subtract one group at a
    // time, each step kept only if CGAL gives a 2-manifold, else rolled
    // back and the group's solids reported.
    out.subtracted_per_group = true;
    for (auto& u : unions) {
      if (u.united.empty()) continue;
      if (difference(d, u.mesh)) continue;
      if (!u.offset && options.touch_offset > 0) {
        std::vector<std::size_t> group = u.united;
        Union o = unite(group, true);
        if (o.failed.empty() && difference(d, o.mesh)) {
          u = std::move(o);
          continue;
        }
      }
      for (auto m : u.united) out.failed_subtraction.push_back(m);
      u.united.clear();
      ++out.failed_clusters;
    }
    std::size_t nonempty = 0;
    for (const auto& u : unions) nonempty += !u.united.empty();
    if (nonempty == 0 && out.failed_clusters > 0) {
      out.error =
          "CGAL could not subtract the buildings from the domain (the difference would "
          "not be a 2-manifold)";
      return out;
    }
  }
  for (const auto& u : unions) {
    for (auto m : u.failed) out.failed_solids.push_back(m);
    if (!u.offset || u.united.empty()) continue;
    ++out.offset_clusters;
    for (auto m : u.united) {
      out.offset_solids.push_back(m);
      out.offset_scaled += offset_method_scaled[m];
      out.offset_max_displacement = std::max(out.offset_max_displacement, offset_moved[m]);
    }
  }
  std::sort(out.failed_solids.begin(), out.failed_solids.end());
  std::sort(out.offset_solids.begin(), out.offset_solids.end());
  auto pm = patch_map(d);
  std::vector<std::uint32_t> index(d.number_of_vertices() + d.number_of_removed_vertices(),
                                   UINT32_MAX);
  for (auto v : d.vertices()) {
    index[v] = static_cast<std::uint32_t>(out.mesh.points.size());
    const auto& p = d.point(v);
    // Interval approximations first (what to_double of a lazy number gives
    // when its interval is within a relative 1e-5), then the exact values
    // rounded to nearest: either rounding may make a micrometre sliver
    // cross a neighbour, so the caller gets both and keeps the valid one.
    out.mesh.points.push_back(
        {CGAL::to_double(p.x()), CGAL::to_double(p.y()), CGAL::to_double(p.z())});
  }
  for (auto f : d.faces()) {
    Triangle tr{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(d.halfedge(f), d))
      if (k < 3) tr[k++] = index[v];
    if (k != 3) continue;
    out.mesh.triangles.push_back(tr);
    out.mesh.patch.push_back(pm[f]);
  }
  out.mesh_nearest = out.mesh;
  for (auto v : d.vertices()) {
    const auto& p = d.point(v);
    out.mesh_nearest.points[index[v]] = {CGAL::to_double(CGAL::exact(p.x())),
                                         CGAL::to_double(CGAL::exact(p.y())),
                                         CGAL::to_double(CGAL::exact(p.z()))};
  }
  out.ok = true;
  return out;
}

}  // namespace urbanvoro::detail
