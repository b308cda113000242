// The only CGAL corefinement translation unit of assembly (slow to compile:
// keep it small). Exact constructions (Epeck) because City4CFD's partition
// walls overlap in common planes (issue 5: 1 285 coplanar overlaps in
// Delft LoD1.2), where inexact intersection points would break the result.
#include "core/assemble/boolean.h"

#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <memory>
#include <numeric>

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

std::size_t find(std::vector<std::size_t>& parent, std::size_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

}  // namespace

SubtractResult subtract_solids(const PatchedMesh& domain, const std::vector<PatchedMesh>& solids) {
  SubtractResult out;
  // Clusters of solids whose boxes overlap (touching included): only they
  // can intersect, so each is united on its own and the unions are disjoint.
  const std::size_t n = solids.size();
  std::vector<CGAL::Bbox_3> boxes(n);
  for (std::size_t i = 0; i < n; ++i) boxes[i] = bbox(solids[i]);
  std::vector<std::size_t> parent(n);
  std::iota(parent.begin(), parent.end(), std::size_t{0});
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return boxes[a].xmin() < boxes[b].xmin(); });
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n && boxes[order[j]].xmin() <= boxes[order[i]].xmax(); ++j)
      if (CGAL::do_overlap(boxes[order[i]], boxes[order[j]])) {
        const std::size_t a = find(parent, order[i]), b = find(parent, order[j]);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
  std::vector<std::vector<std::size_t>> members(n);
  for (std::size_t i = 0; i < n; ++i) members[find(parent, i)].push_back(i);

  Mesh all;
  all.add_property_map<Face, std::uint32_t>(kPatch, 0);
  std::vector<Mesh> unions;                         // per cluster
  std::vector<std::vector<std::size_t>> united_of;  // its solids
  for (const auto& group : members) {
    if (group.empty()) continue;
    ++out.clusters;
    Mesh u = to_mesh(solids[group[0]]);
    for (std::size_t k = 1; k < group.size(); ++k) {
      Mesh b = to_mesh(solids[group[k]]);
      bool ok = false;
      try {
        ok = PMP::corefine_and_compute_union(u, b, u, CGAL::parameters::visitor(PatchVisitor{}));
      } catch (const std::exception&) {
        ok = false;
      }
      if (!ok) {
        // Corefinement may have modified u before refusing: start the
        // cluster's union again without this solid.
        out.failed_solids.push_back(group[k]);
        Mesh again = to_mesh(solids[group[0]]);
        for (std::size_t q = 1; q < k; ++q) {
          if (std::find(out.failed_solids.begin(), out.failed_solids.end(), group[q]) !=
              out.failed_solids.end())
            continue;
          Mesh c = to_mesh(solids[group[q]]);
          PMP::corefine_and_compute_union(again, c, again,
                                          CGAL::parameters::visitor(PatchVisitor{}));
        }
        u = std::move(again);
      }
    }
    append(all, u);
    std::vector<std::size_t> ok_members;
    for (auto m : group)
      if (std::find(out.failed_solids.begin(), out.failed_solids.end(), m) ==
          out.failed_solids.end())
        ok_members.push_back(m);
    unions.push_back(std::move(u));
    united_of.push_back(std::move(ok_members));
  }
  Mesh d = to_mesh(domain);
  bool ok = false;
  std::string what;
  {
    Mesh attempt = d;
    try {
      ok = PMP::corefine_and_compute_difference(attempt, all, attempt,
                                                CGAL::parameters::visitor(PatchVisitor{}));
    } catch (const std::exception& e) {
      ok = false;
      what = e.what();
    }
    if (ok) d = std::move(attempt);
  }
  if (!ok) {
    // Find the groups of buildings the difference fails on (a building
    // whose bottom meets the terrain in a sliver of zero thickness makes
    // the result non-manifold): subtract one group at a time, leaving out
    // those that fail.
    for (std::size_t g = 0; g < unions.size(); ++g) {
      Mesh attempt = d;
      bool step = false;
      try {
        step = PMP::corefine_and_compute_difference(attempt, unions[g], attempt,
                                                    CGAL::parameters::visitor(PatchVisitor{}));
      } catch (const std::exception&) {
        step = false;
      }
      if (step) {
        d = std::move(attempt);
      } else {
        for (auto m : united_of[g]) out.failed_subtraction.push_back(m);
        ++out.failed_clusters;
      }
    }
    if (out.failed_clusters == unions.size()) {
      out.error =
          "CGAL could not subtract the buildings from the domain (the difference would "
          "not be a 2-manifold" +
          (what.empty() ? std::string() : ": " + what) + ")";
      return out;
    }
  }
  auto pm = patch_map(d);
  std::vector<std::uint32_t> index(d.number_of_vertices() + d.number_of_removed_vertices(),
                                   UINT32_MAX);
  for (auto v : d.vertices()) {
    index[v] = static_cast<std::uint32_t>(out.mesh.points.size());
    const auto& p = d.point(v);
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
  out.ok = true;
  return out;
}

}  // namespace urbanvoro::detail
