// Delaunay dual → PolyMesh (thesis §2.2.1, §5.1.3). CGAL stays in this file.
#include "core/voronoi/build_voronoi.h"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Delaunay_triangulation_cell_base_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_cell_base_with_info_3.h>
#include <CGAL/Triangulation_data_structure_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numeric>
#include <sstream>
#include <thread>
#include <unordered_map>
#include <utility>

#include "core/util/topology.h"

namespace urbanvoro {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
constexpr std::uint32_t kNone = 0xffffffffu;

using Vb = CGAL::Triangulation_vertex_base_with_info_3<std::uint32_t, K>;
using Cbb = CGAL::Delaunay_triangulation_cell_base_3<K>;
using Cb = CGAL::Triangulation_cell_base_with_info_3<std::uint32_t, K, Cbb>;

using SeqTds = CGAL::Triangulation_data_structure_3<Vb, Cb, CGAL::Sequential_tag>;
using SeqDT = CGAL::Delaunay_triangulation_3<K, SeqTds>;

using ParTds = CGAL::Triangulation_data_structure_3<Vb, Cb, CGAL::Parallel_tag>;
using ParDT =
    CGAL::Delaunay_triangulation_3<K, ParTds, CGAL::Default,
                                   CGAL::Spatial_lock_grid_3<CGAL::Tag_priority_blocking>>;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Vec3 to_vec(const Point& p) {
  return {p.x(), p.y(), p.z()};
}

std::string describe_site(std::size_t i, const Vec3& p) {
  std::ostringstream s;
  s.precision(17);
  s << "site " << i << " at (" << p.x << ", " << p.y << ", " << p.z << ")";
  return s.str();
}

struct RawFace {
  std::int32_t owner = -1, neighbour = -1;  // neighbour -1: boundary face
  std::uint32_t patch = 0;                  // output patch (boundary faces)
  std::uint32_t outside_site = 0;           // tie-break for boundary faces
  std::uint32_t first = 0, size = 0;        // into the class-id buffer
};

/// Output patches: input patches mapped through the overrides; equal output
/// names merge in order of first appearance.
struct PatchMap {
  std::vector<std::uint32_t> input_to_output;
  std::vector<PolyMeshPatch> patches;
};

PatchMap map_patches(const std::vector<std::string>& names, const VoronoiOptions& options) {
  PatchMap m;
  std::map<std::string, std::uint32_t> by_name;
  for (const std::string& in : names) {
    PatchOverride o;
    if (auto it = options.patch_overrides.find(in); it != options.patch_overrides.end())
      o = it->second;
    const std::string name = o.name.empty() ? in : o.name;
    auto [it, fresh] = by_name.emplace(name, static_cast<std::uint32_t>(m.patches.size()));
    if (fresh) {
      PolyMeshPatch p;
      p.name = name;
      p.type = o.type.empty() ? default_patch_type(in) : o.type;
      m.patches.push_back(p);
    }
    m.input_to_output.push_back(it->second);
  }
  return m;
}

/// What the dual walk produces while the triangulation is alive.
struct DualParts {
  PolyMesh mesh;  // cells, cell sites and patches filled in
  std::vector<RawFace> faces;
  std::vector<std::uint32_t> loop;  // class roots of all kept faces
  std::vector<Vec3> centre;         // per tet; class roots carry the class point
};

template <class DT>
DualParts dual_of(DT& dt, const DualSites& sites, const std::vector<std::string>& patch_names,
                  const RefinedSurface* surface, const VoronoiOptions& options, VoronoiStats& st,
                  const ProgressCallback& progress) {
  using Cell_handle = typename DT::Cell_handle;
  using Vertex_handle = typename DT::Vertex_handle;
  const std::size_t n = sites.points.size();
  auto report = [&](double f) {
    if (progress) progress(f);
  };

  // Every site must be a vertex of its own: a duplicate would silently steal
  // another site's cell.
  {
    std::vector<std::uint8_t> seen(n, 0);
    std::size_t wrong = 0;
    for (auto v = dt.finite_vertices_begin(); v != dt.finite_vertices_end(); ++v) {
      seen[v->info()] = 1;
      if (to_vec(v->point()) != sites.points[v->info()]) ++wrong;
    }
    if (wrong)
      throw VoronoiError("build_voronoi: " + std::to_string(wrong) +
                         " vertices carry the wrong site index");
    if (dt.number_of_vertices() != n) {
      for (std::size_t i = 0; i < n; ++i)
        if (!seen[i])
          throw VoronoiError("build_voronoi: " + describe_site(i, sites.points[i]) +
                             " coincides with another site; every Voronoi site needs its own "
                             "position (check the seed and interior sampling)");
    }
  }
  if (dt.dimension() < 3) throw VoronoiError("build_voronoi: the sites are coplanar; no 3D cells");

  // An inside site on the convex hull has an unbounded cell: the outside
  // seeds do not enclose the domain. Never write such a mesh.
  {
    std::vector<Vertex_handle> hull;
    dt.finite_adjacent_vertices(dt.infinite_vertex(), std::back_inserter(hull));
    for (Vertex_handle v : hull)
      if (sites.inside[v->info()])
        throw VoronoiError("build_voronoi: inside " + describe_site(v->info(), to_vec(v->point())) +
                           " lies on the convex hull of all sites, so its Voronoi cell is "
                           "unbounded; the outside sites must enclose every inside site");
  }

  // Tetrahedra: index, circumcentre or snapped surface vertex (rule a).
  std::vector<Cell_handle> cells;
  cells.reserve(dt.number_of_finite_cells());
  for (auto c = dt.finite_cells_begin(); c != dt.finite_cells_end(); ++c) {
    c->info() = static_cast<std::uint32_t>(cells.size());
    cells.push_back(c);
  }
  for (auto c = dt.all_cells_begin(); c != dt.all_cells_end(); ++c)
    if (dt.is_infinite(c)) c->info() = kNone;
  st.delaunay_cells = cells.size();
  const std::size_t nc = cells.size();

  std::vector<Vec3> centre(nc);
  std::vector<std::uint32_t> snap(nc, kNone);  // surface vertex the circumcentre is, if any
  std::vector<std::pair<std::array<std::uint32_t, 3>, std::uint32_t>> circle_keys;
  auto circumcentre = K().construct_circumcenter_3_object();
  for (std::size_t k = 0; k < nc; ++k) {
    Cell_handle c = cells[k];
    centre[k] = to_vec(circumcentre(c->vertex(0)->point(), c->vertex(1)->point(),
                                    c->vertex(2)->point(), c->vertex(3)->point()));
    if (!surface) continue;
    // The surface vertices on whose spheres each site lies by construction:
    // a seed on its triangle's three, a vertex site on its own one.
    std::array<std::array<std::uint32_t, 3>, 4> on;
    std::array<int, 4> non{};
    int seeds = 0;
    for (int i = 0; i < 4; ++i) {
      const std::uint32_t site = c->vertex(i)->info();
      if (sites.triangle[site] >= 0) {
        on[i] = surface->triangles[sites.triangle[site]];
        non[i] = 3;
      } else if (!sites.vertex.empty() && sites.vertex[site] >= 0) {
        on[i][0] = static_cast<std::uint32_t>(sites.vertex[site]);
        non[i] = 1;
      }
      seeds += non[i] > 0;
    }
    if (seeds < 3) continue;
    // Vertices common to the sites other than `skip` (all of which lie on
    // some sphere): every such site lies on those vertices' spheres.
    auto common_vertices = [&](int skip, std::uint32_t* out) {
      int n = 0;
      const int first = skip == 0 ? 1 : 0;
      for (int j = 0; j < non[first]; ++j) {
        const std::uint32_t v = on[first][j];
        bool in_all = true;
        for (int i = 0; i < 4 && in_all; ++i) {
          if (i == skip || i == first) continue;
          in_all = std::find(on[i].begin(), on[i].begin() + non[i], v) != on[i].begin() + non[i];
        }
        if (in_all) out[n++] = v;
      }
      return n;
    };
    std::uint32_t common[3];
    const int ncommon = seeds == 4 ? common_vertices(-1, common) : 0;
    if (ncommon > 0) {
      // The four sites lie on v's sphere, so p_v is their circumcentre. Two
      // (or three) common vertices: a flat sliver around edge uv whose
      // computed circumcentre is ill-conditioned; the nearer vertex is the
      // one the neighbouring well-shaped tets snap to.
      std::uint32_t best = common[0];
      double best_d = squared_distance(centre[k], surface->vertices[best]);
      for (int i = 1; i < ncommon; ++i) {
        const double d = squared_distance(centre[k], surface->vertices[common[i]]);
        if (d < best_d) best = common[i], best_d = d;
      }
      snap[k] = best;
      centre[k] = surface->vertices[best];
      ++st.snapped_to_surface_vertex;
      continue;
    }
    // Rule (a'): three sites on the circle where the spheres of u and v meet
    // (seeds of the two triangles of edge uv) fix that circle, so the
    // circumsphere depends only on (uv, fourth site): all tets with the same
    // key share one circumcentre, though rounding makes them differ.
    for (int o = 0; o < 4; ++o) {
      if (seeds == 3 && non[o] > 0) continue;
      std::uint32_t uv[3];
      if (common_vertices(o, uv) != 2) continue;
      circle_keys.push_back({{std::min(uv[0], uv[1]), std::max(uv[0], uv[1]), c->vertex(o)->info()},
                             static_cast<std::uint32_t>(k)});
    }
  }
  report(0.55);

  // Rule (b): adjacent tets are one Voronoi vertex when the neighbour's
  // opposite vertex is exactly on the circumsphere (exact predicate). Rule (a)
  // classes join by their surface vertex.
  UnionFind uf(nc);
  auto side = dt.geom_traits().side_of_oriented_sphere_3_object();
  for (std::size_t k = 0; k < nc; ++k) {
    Cell_handle c = cells[k];
    for (int i = 0; i < 4; ++i) {
      Cell_handle nb = c->neighbor(i);
      if (nb->info() == kNone || nb->info() < k) continue;
      const Point& q = nb->vertex(nb->index(c))->point();
      if (side(c->vertex(0)->point(), c->vertex(1)->point(), c->vertex(2)->point(),
               c->vertex(3)->point(), q) == CGAL::ON_ORIENTED_BOUNDARY) {
        if (uf.unite(static_cast<std::uint32_t>(k), nb->info())) ++st.cospherical_merges;
      }
    }
  }
  {
    std::unordered_map<std::uint32_t, std::uint32_t> first_with_vertex;
    for (std::size_t k = 0; k < nc; ++k) {
      if (snap[k] == kNone) continue;
      auto [it, fresh] = first_with_vertex.emplace(snap[k], static_cast<std::uint32_t>(k));
      if (!fresh) uf.unite(it->second, static_cast<std::uint32_t>(k));
    }
  }
  std::sort(circle_keys.begin(), circle_keys.end());
  for (std::size_t i = 1; i < circle_keys.size(); ++i)
    if (circle_keys[i].first == circle_keys[i - 1].first &&
        uf.unite(circle_keys[i - 1].second, circle_keys[i].second))
      ++st.circle_merges;
  // The class point: its surface vertex if it has one, else the circumcentre
  // of its lowest-index tet (all members share it up to rounding).
  std::vector<std::uint32_t> root(nc);
  for (std::size_t k = 0; k < nc; ++k) root[k] = uf.find(static_cast<std::uint32_t>(k));
  for (std::size_t k = 0; k < nc; ++k) {
    const std::uint32_t r = root[k];
    if (snap[k] == kNone) continue;
    if (snap[r] == kNone) {
      snap[r] = snap[k];
      centre[r] = centre[k];
    } else if (snap[r] != snap[k]) {
      ++st.snap_conflicts;
    }
  }
  report(0.65);
  // Only the class roots are needed from here on.
  std::vector<Cell_handle>().swap(cells);
  std::vector<std::uint32_t>().swap(snap);
  std::vector<std::uint32_t>().swap(uf.parent);

  // Cells: inside sites in site order.
  std::vector<std::int32_t> cell_of(n, -1);
  PolyMesh mesh;
  for (std::size_t i = 0; i < n; ++i)
    if (sites.inside[i]) {
      cell_of[i] = static_cast<std::int32_t>(mesh.cell_count++);
      mesh.cell_site.push_back(sites.points[i]);
    }
  st.inside_sites = mesh.cell_count;

  const PatchMap pm = map_patches(patch_names, options);
  auto orient = dt.geom_traits().orientation_3_object();

  std::vector<RawFace> faces;
  std::vector<std::uint32_t> loop;            // class roots of all kept faces
  std::vector<std::uint32_t> around, sorted;  // scratch: one face
  faces.reserve(mesh.cell_count * 8);
  // Each Delaunay edge with an inside end, once: from its inside end, or
  // from the lower site of an internal edge. Walking the inside vertices
  // skips the outside–outside edges entirely.
  // Vertices in storage order, which follows CGAL's spatial sort: the cells
  // around consecutive edges stay in cache (site order would not).
  std::vector<typename DT::Edge> incident;
  std::size_t visited = 0;
  for (auto vit = dt.finite_vertices_begin(); vit != dt.finite_vertices_end(); ++vit) {
    const std::size_t site = vit->info();
    if ((++visited & 0xffff) == 0) report(0.65 + 0.25 * double(visited) / double(n));
    if (!sites.inside[site]) continue;
    incident.clear();
    dt.finite_incident_edges(vit, std::back_inserter(incident));
    for (const auto& e : incident) {
      Vertex_handle va = e.first->vertex(e.second), vb = e.first->vertex(e.third);
      if (va->info() != site) std::swap(va, vb);
      std::uint32_t a = va->info(), b = vb->info();
      if (sites.inside[b] && b < a) continue;  // done from b
      // Orient from a to b with a the owner: the inside site of a boundary
      // edge, the lower cell of an internal one (a < b gives cell_of[a] < cell_of[b]).
      const bool ib = sites.inside[b];
      around.clear();
      auto cc = dt.incident_cells(e), done = cc;
      Cell_handle c0 = cc;
      do {
        // Unreachable after the hull check; kept as an invariant.
        if (cc->info() == kNone) throw VoronoiError("build_voronoi: inside cell touches infinity");
        around.push_back(root[cc->info()]);
        ++cc;
      } while (cc != done);
      // The polygon turns the way its cells turn around the edge (its edges are
      // dual to the facets, §2.2.1). Cells c0, c1 share facet (a, b, w); x is
      // c0's fourth vertex: the turn x → w is positive about a → b exactly when
      // the tet (a, b, x, w) is positively oriented.
      {
        cc = done;
        ++cc;
        Cell_handle c1 = cc;
        const int j = c0->neighbor(0) == c1   ? 0
                      : c0->neighbor(1) == c1 ? 1
                      : c0->neighbor(2) == c1 ? 2
                                              : 3;
        Vertex_handle x = c0->vertex(j), w;
        for (int i = 0; i < 4; ++i) {
          Vertex_handle v = c0->vertex(i);
          if (v != va && v != vb && v != x) w = v;
        }
        if (orient(va->point(), vb->point(), x->point(), w->point()) == CGAL::NEGATIVE)
          std::reverse(around.begin(), around.end());
      }
      // Merged circumcentres: drop consecutive repeats (cyclically).
      std::size_t m = 0;
      for (std::size_t i = 0; i < around.size(); ++i)
        if (m == 0 || around[i] != around[m - 1]) around[m++] = around[i];
      while (m > 1 && around[m - 1] == around[0]) --m;
      around.resize(m);
      const bool boundary = !ib;
      const bool foreign =
          boundary && sites.triangle[b] >= 0 && sites.triangle[a] != sites.triangle[b];
      if (m < 3) {
        ++st.vanished_faces;
        if (foreign) ++st.vanished_foreign_faces;
        continue;
      }
      sorted.assign(around.begin(), around.end());
      std::sort(sorted.begin(), sorted.end());
      if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) ++st.pinched_faces;
      if (foreign) ++st.foreign_boundary_faces;
      RawFace f;
      f.owner = cell_of[a];
      f.neighbour = boundary ? -1 : cell_of[b];
      if (boundary) {
        const std::uint32_t in_patch = sites.patch[b];
        if (in_patch >= pm.input_to_output.size())
          throw VoronoiError("build_voronoi: outside " + describe_site(b, sites.points[b]) +
                             " names patch " + std::to_string(in_patch) + " of " +
                             std::to_string(pm.input_to_output.size()));
        f.patch = pm.input_to_output[in_patch];
      }
      f.outside_site = b;
      f.first = static_cast<std::uint32_t>(loop.size());
      f.size = static_cast<std::uint32_t>(m);
      loop.insert(loop.end(), around.begin(), around.end());
      faces.push_back(f);
    }
  }
  report(0.9);
  mesh.patches = pm.patches;
  DualParts parts;
  parts.mesh = std::move(mesh);
  parts.faces = std::move(faces);
  parts.loop = std::move(loop);
  parts.centre = std::move(centre);
  return parts;
}

/// OpenFOAM ordering and numbering, after the triangulation is freed (it is
/// the largest structure; the peak memory is set before this point).
PolyMesh assemble(DualParts&& parts, VoronoiStats& st) {
  PolyMesh mesh = std::move(parts.mesh);
  std::vector<RawFace>& faces = parts.faces;
  const std::vector<std::uint32_t>& loop = parts.loop;
  const std::vector<Vec3>& centre = parts.centre;
  const std::size_t nc = centre.size();
  // OpenFOAM order: internal faces upper-triangular, then per patch.
  std::sort(faces.begin(), faces.end(), [](const RawFace& p, const RawFace& q) {
    const bool pb = p.neighbour < 0, qb = q.neighbour < 0;
    if (pb != qb) return !pb;
    if (pb && p.patch != q.patch) return p.patch < q.patch;
    if (p.owner != q.owner) return p.owner < q.owner;
    if (!pb) return p.neighbour < q.neighbour;
    return p.outside_site < q.outside_site;
  });

  // Points numbered by first use; each face starts at its lexicographically
  // smallest point so the output does not depend on CGAL's cell order.
  std::vector<std::uint32_t> point_of(nc, kNone);
  auto lex_less = [&](std::uint32_t p, std::uint32_t q) {
    const Vec3 &u = centre[p], &v = centre[q];
    return u.x != v.x ? u.x < v.x : u.y != v.y ? u.y < v.y : u.z < v.z;
  };
  mesh.face_offsets.reserve(faces.size() + 1);
  mesh.face_points.reserve(loop.size());
  mesh.owner.reserve(faces.size());
  for (const RawFace& f : faces) {
    const std::uint32_t* p = loop.data() + f.first;
    std::uint32_t start = 0;
    for (std::uint32_t i = 1; i < f.size; ++i)
      if (lex_less(p[i], p[start])) start = i;
    for (std::uint32_t i = 0; i < f.size; ++i) {
      const std::uint32_t r = p[(start + i) % f.size];
      if (point_of[r] == kNone) {
        point_of[r] = static_cast<std::uint32_t>(mesh.points.size());
        mesh.points.push_back(centre[r]);
      }
      mesh.face_points.push_back(point_of[r]);
    }
    mesh.face_offsets.push_back(static_cast<std::uint32_t>(mesh.face_points.size()));
    mesh.owner.push_back(f.owner);
    if (f.neighbour >= 0) mesh.neighbour.push_back(f.neighbour);
  }
  {
    std::size_t next = mesh.neighbour.size();
    std::size_t fi = next;
    for (std::size_t p = 0; p < mesh.patches.size(); ++p) {
      mesh.patches[p].start = next;
      while (fi < faces.size() && faces[fi].patch == p) ++fi;
      mesh.patches[p].size = fi - next;
      next = fi;
    }
  }
  st.voronoi_vertices = mesh.points.size();

  // Invariants of a valid mesh: finite points, no zero-length edge, no
  // zero-area face. Non-finite values mean a bug: never hand them on.
  BoundingBox box;
  for (std::size_t i = 0; i < mesh.points.size(); ++i) {
    if (!is_finite(mesh.points[i]))
      throw VoronoiError("build_voronoi: Voronoi vertex " + std::to_string(i) + " is not finite");
    box.add(mesh.points[i]);
  }
  const double diag = box.diagonal();
  for (std::size_t f = 0; f < mesh.face_count(); ++f) {
    const std::uint32_t b0 = mesh.face_offsets[f], e0 = mesh.face_offsets[f + 1];
    Vec3 area{}, p0 = mesh.points[mesh.face_points[b0]];
    for (std::uint32_t i = b0; i < e0; ++i) {
      const Vec3& u = mesh.points[mesh.face_points[i]];
      const Vec3& v = mesh.points[mesh.face_points[i + 1 < e0 ? i + 1 : b0]];
      if (distance(u, v) <= 1e-12 * diag) ++st.short_edges;
      area += cross(u - p0, v - p0);
    }
    if (0.5 * length(area) <= 1e-24 * diag * diag) ++st.tiny_faces;
  }
  return mesh;
}

}  // namespace

std::string default_patch_type(const std::string& name) {
  std::string l(name);
  std::transform(l.begin(), l.end(), l.begin(), [](unsigned char c) { return std::tolower(c); });
  auto starts = [&](const char* p) { return l.rfind(p, 0) == 0; };
  if (l == "terrain" || starts("building") || l == "water" || starts("vegetation")) return "wall";
  return "patch";
}

PolyMesh build_voronoi_dual(const DualSites& sites, const std::vector<std::string>& patch_names,
                            const RefinedSurface* surface, const VoronoiOptions& options,
                            VoronoiStats* stats_out, const ProgressCallback& progress) {
  const std::size_t n = sites.points.size();
  if (sites.inside.size() != n || sites.triangle.size() != n || sites.patch.size() != n ||
      (!sites.vertex.empty() && sites.vertex.size() != n))
    throw VoronoiError("build_voronoi: DualSites arrays differ in length");
  if (n >= kNone) throw VoronoiError("build_voronoi: too many sites for 32-bit indices");
  for (std::size_t i = 0; i < n; ++i)
    if (!is_finite(sites.points[i]))
      throw VoronoiError("build_voronoi: " + describe_site(i, sites.points[i]) + " is not finite");
  if (surface)
    for (std::size_t i = 0; i < n; ++i)
      if (sites.triangle[i] >= 0 &&
          static_cast<std::size_t>(sites.triangle[i]) >= surface->triangles.size())
        throw VoronoiError("build_voronoi: " + describe_site(i, sites.points[i]) +
                           " names a triangle beyond the surface");
  if (surface && !sites.vertex.empty())
    for (std::size_t i = 0; i < n; ++i)
      if (sites.vertex[i] >= 0 &&
          static_cast<std::size_t>(sites.vertex[i]) >= surface->vertices.size())
        throw VoronoiError("build_voronoi: " + describe_site(i, sites.points[i]) +
                           " names a vertex beyond the surface");
  VoronoiStats st;
  st.sites = n;
  std::vector<std::pair<Point, std::uint32_t>> pts;
  pts.reserve(n);
  for (std::size_t i = 0; i < n; ++i)
    pts.emplace_back(Point(sites.points[i].x, sites.points[i].y, sites.points[i].z),
                     static_cast<std::uint32_t>(i));

  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = options.threads <= 0 ? hw : options.threads;
  PolyMesh mesh;
  const auto t0 = std::chrono::steady_clock::now();
  if (threads == 1 || n < 20000) {
    DualParts parts;
    {
      SeqDT dt(pts.begin(), pts.end());
      std::vector<std::pair<Point, std::uint32_t>>().swap(pts);
      st.delaunay_seconds = seconds_since(t0);
      if (progress) progress(0.5);
      parts = dual_of(dt, sites, patch_names, surface, options, st, progress);
    }
    mesh = assemble(std::move(parts), st);
    st.dual_seconds = seconds_since(t0) - st.delaunay_seconds;
  } else {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                              static_cast<std::size_t>(threads));
    BoundingBox box;
    for (const Vec3& p : sites.points) box.add(p);
    CGAL::Bbox_3 bb(box.min.x, box.min.y, box.min.z, box.max.x, box.max.y, box.max.z);
    typename ParDT::Lock_data_structure locks(bb, 50);
    DualParts parts;
    {
      ParDT dt(pts.begin(), pts.end(), &locks);
      std::vector<std::pair<Point, std::uint32_t>>().swap(pts);
      st.delaunay_seconds = seconds_since(t0);
      if (progress) progress(0.5);
      parts = dual_of(dt, sites, patch_names, surface, options, st, progress);
    }
    mesh = assemble(std::move(parts), st);
    st.dual_seconds = seconds_since(t0) - st.delaunay_seconds;
  }
  if (progress) progress(1.0);
  if (stats_out) *stats_out = st;
  return mesh;
}

PolyMesh build_voronoi(const RefinedSurface& surface, const Sites& sites,
                       const VoronoiOptions& options, VoronoiStats* stats,
                       const ProgressCallback& progress) {
  DualSites d;
  const std::size_t n = 2 * sites.seed_pairs.size() + sites.interior.size();
  d.points.reserve(n);
  d.inside.reserve(n);
  d.triangle.reserve(n);
  d.patch.reserve(n);
  for (const SeedPair& s : sites.seed_pairs) {
    if (s.triangle >= surface.triangles.size())
      throw VoronoiError("build_voronoi: a seed pair names triangle " + std::to_string(s.triangle) +
                         " of " + std::to_string(surface.triangles.size()));
    const std::uint32_t patch =
        s.triangle < surface.triangle_patch.size() ? surface.triangle_patch[s.triangle] : 0;
    d.points.push_back(s.inside);
    d.inside.push_back(1);
    d.triangle.push_back(static_cast<std::int32_t>(s.triangle));
    d.patch.push_back(patch);
    d.points.push_back(s.outside);
    d.inside.push_back(0);
    d.triangle.push_back(static_cast<std::int32_t>(s.triangle));
    d.patch.push_back(patch);
  }
  if (!sites.interior_vertex.empty() && sites.interior_vertex.size() != sites.interior.size())
    throw VoronoiError("build_voronoi: Sites::interior_vertex has " +
                       std::to_string(sites.interior_vertex.size()) + " entries for " +
                       std::to_string(sites.interior.size()) + " interior sites");
  if (!sites.interior_vertex.empty()) d.vertex.assign(2 * sites.seed_pairs.size(), -1);
  for (std::size_t i = 0; i < sites.interior.size(); ++i) {
    d.points.push_back(sites.interior[i]);
    d.inside.push_back(1);
    d.triangle.push_back(-1);
    d.patch.push_back(0);
    if (!sites.interior_vertex.empty()) d.vertex.push_back(sites.interior_vertex[i]);
  }
  std::vector<std::string> names = surface.patch_names;
  if (names.empty()) names.push_back("boundary");
  PolyMesh mesh = build_voronoi_dual(d, names, &surface, options, stats, progress);
  mesh.origin = surface.origin;
  return mesh;
}

}  // namespace urbanvoro
