#include "core/voronoi/skewness_repair.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/quality/quality.h"
#include "core/seeds/interior.h"

namespace urbanvoro {

namespace {

struct Measured {
  std::vector<std::size_t> faces;  // internal faces above target, worst first
  double max_skewness = 0;
};

Measured faces_above(const PolyMesh& mesh, const MeshGeometry& g, double target) {
  const QualityReport q = measure_quality(mesh, g);
  Measured m;
  for (std::size_t f = 0; f < mesh.internal_face_count(); ++f) {
    m.max_skewness = std::max(m.max_skewness, q.skewness[f]);
    if (q.skewness[f] > target) m.faces.push_back(f);
  }
  std::sort(m.faces.begin(), m.faces.end(), [&](std::size_t a, std::size_t b) {
    return q.skewness[a] != q.skewness[b] ? q.skewness[a] > q.skewness[b] : a < b;
  });
  return m;
}

/// The vertex whose sphere holds `x` deepest (smallest |x − p_v| / r_v,
/// below 1 + margin); −1 when none. A linear scan: it runs only for the few
/// faces no other repair applies to.
std::int32_t deepest_sphere(const RefinedSurface& surface, const Vec3& x, double margin) {
  std::int32_t best = -1;
  double best_depth = 1.0 + margin;
  for (std::size_t v = 0; v < surface.vertices.size(); ++v) {
    const double r = surface.radius[v];
    if (!(r > 0)) continue;
    const double d2 = squared_distance(x, surface.vertices[v]);
    if (d2 >= best_depth * best_depth * r * r) continue;
    best_depth = std::sqrt(d2) / r;
    best = static_cast<std::int32_t>(v);
  }
  return best;
}

}  // namespace

PolyMesh build_voronoi_repaired(const RefinedSurface& surface, Sites& sites,
                                const VoronoiOptions& options, const SkewnessRepairOptions& repair,
                                VoronoiStats* stats, SkewnessRepairStats* repair_stats,
                                const ProgressCallback& progress) {
  SkewnessRepairStats rs;
  if (sites.interior_vertex.size() != sites.interior.size())
    sites.interior_vertex.assign(sites.interior.size(), -1);
  // The first build is most of the work; each repair round is one more.
  const int rounds = std::max(0, repair.max_rounds);
  auto stage = [&](int round) {
    return [&, round](double f) {
      if (progress) progress((round + f) / double(rounds + 1));
    };
  };
  // Each round changes a few interior sites: the kept triangulation takes
  // them by insertion and removal, and the dual is the one a rebuild gives
  // (core/voronoi/build_voronoi.h, VoronoiTriangulation).
  VoronoiTriangulation kept;
  auto build = [&](int round) {
    if (!repair.reuse_triangulation || rounds == 0)
      return build_voronoi(surface, sites, options, stats, stage(round));
    return build_voronoi(surface, sites, kept, options, stats, stage(round));
  };
  PolyMesh mesh = build(0);
  const std::size_t ns = sites.seed_pairs.size();
  std::vector<std::uint32_t> vertex_site_count(surface.vertices.size(), 0);
  for (std::int32_t v : sites.interior_vertex)
    if (v >= 0 && static_cast<std::size_t>(v) < vertex_site_count.size()) ++vertex_site_count[v];
  std::map<std::uint32_t, std::vector<Vec3>> tilted_used;  // tilted vertex sites per vertex
  const std::vector<Vec3> vertex_normal = vertex_normals(surface);
  for (int round = 0;; ++round) {
    const MeshGeometry g = compute_geometry(mesh);
    const Measured m = faces_above(mesh, g, repair.target);
    if (round == 0) {
      rs.initial_faces_above = m.faces.size();
      rs.initial_max_skewness = m.max_skewness;
    }
    rs.final_faces_above = m.faces.size();
    rs.final_max_skewness = m.max_skewness;
    rs.history.push_back({m.faces.size(), m.max_skewness});
    if (m.faces.empty() || round >= rounds) break;

    std::vector<Vec3> centres;
    centres.reserve(m.faces.size());
    for (std::size_t f : m.faces) centres.push_back(g.face_centre[f]);
    const std::vector<std::uint8_t> free = outside_spheres(surface, centres, repair.sphere_margin);
    std::vector<Vec3> added;
    std::vector<std::size_t> removed;  // interior indices
    std::vector<std::uint32_t> want_vertex;
    struct Diagonal {
      std::uint32_t vertex;
      Vec3 a, b;  // the two seeds the diagonal joins
    };
    std::vector<Diagonal> diagonals;
    std::vector<VertexSiteRequest> toward_face;  // corner ends: on a sphere, nearest the face
    std::vector<Vec3> off_sphere;                // persisting diagonals: beyond the cap
    for (std::size_t i = 0; i < m.faces.size(); ++i) {
      const std::size_t f = m.faces[i];
      const std::int32_t a = mesh.owner[f], b = mesh.neighbour[f];
      // A face of two seed cells through a vertex their triangles share: a
      // diagonal of that vertex's cospherical cap. Its vertex site turns the
      // cap into a fan without diagonals (core/seeds/interior.h).
      if (static_cast<std::size_t>(a) < ns && static_cast<std::size_t>(b) < ns) {
        const auto& ta = surface.triangles[sites.seed_pairs[a].triangle];
        const auto& tb = surface.triangles[sites.seed_pairs[b].triangle];
        bool cap = false;
        for (std::uint32_t v : ta) {
          if (std::find(tb.begin(), tb.end(), v) == tb.end()) continue;
          for (std::uint32_t k = mesh.face_offsets[f]; k < mesh.face_offsets[f + 1]; ++k)
            if (mesh.points[mesh.face_points[k]] == surface.vertices[v]) cap = true;
          if (cap) {
            want_vertex.push_back(v);
            diagonals.push_back({v, mesh.cell_site[a], mesh.cell_site[b]});
            // A diagonal that stays although v has a vertex site: its face
            // reaches out of v's sphere to Voronoi vertices of tetrahedra
            // beyond the cap, and no site on the sphere is admissible
            // where it would split the diagonal (Delft LoD1.2, a building's
            // corner edge with 2–5 cm spheres: the whole arc between the two
            // seeds lies in a neighbour's sphere, and the face stayed at
            // 4.05 through eight rounds of vertex sites). A site at the
            // centroid of the face's points off the sphere claims that part
            // of the face (it is a sampled site, so it is removed again if
            // its own faces are skewed); 4.05 -> gone, max 3.99.
            if (vertex_site_count[v] > 0) {
              Vec3 sum{0, 0, 0};
              int count = 0;
              for (std::uint32_t k = mesh.face_offsets[f]; k < mesh.face_offsets[f + 1]; ++k) {
                const Vec3& q = mesh.points[mesh.face_points[k]];
                if (distance(q, surface.vertices[v]) >
                    (1.0 + repair.sphere_margin) * surface.radius[v]) {
                  sum += q;
                  ++count;
                }
              }
              if (count > 0) off_sphere.push_back(sum / double(count));
            }
            break;
          }
        }
        if (cap) continue;
      }
      const double spacing = distance(mesh.cell_site[a], mesh.cell_site[b]);
      // Two faces of one bad region give nearby centres: one site does.
      bool near_added = false;
      for (const Vec3& x : added)
        if (distance(x, centres[i]) < 0.25 * spacing) near_added = true;
      if (near_added) continue;
      if (free[i]) {
        added.push_back(centres[i]);
        continue;
      }
      // Cells are numbered seeds first, then interior sites (build_voronoi).
      const std::size_t cb = static_cast<std::size_t>(b), ca = static_cast<std::size_t>(a);
      if (cb >= ns) {
        removed.push_back(cb - ns);
        continue;
      }
      if (ca >= ns) {
        removed.push_back(ca - ns);
        continue;
      }
      // Two seed cells meeting inside a sphere, across a concave corner (a
      // building wall's foot on the terrain, Delft) or near one: their
      // triangles share no vertex, so this is no cap diagonal, and no site
      // may enter the sphere. A site on that sphere (on, not in, its ball),
      // at the point nearest the face, claims the region where the two
      // cells meet; when that point is not admissible, sites tilted towards
      // the two seeds as for a diagonal.
      if (!repair.corner_end_vertex_sites) continue;
      const std::int32_t v = deepest_sphere(surface, centres[i], repair.sphere_margin);
      if (v < 0) continue;
      const Vec3 towards = centres[i] - surface.vertices[v];
      if (length(towards) > 0)
        toward_face.push_back({static_cast<std::uint32_t>(v), normalized(towards)});
      diagonals.push_back({static_cast<std::uint32_t>(v), mesh.cell_site[a], mesh.cell_site[b]});
    }
    if (!off_sphere.empty()) {
      const std::vector<std::uint8_t> ok =
          outside_spheres(surface, off_sphere, repair.sphere_margin);
      for (std::size_t i = 0; i < off_sphere.size(); ++i) {
        if (ok[i]) added.push_back(off_sphere[i]);
      }
    }
    std::sort(want_vertex.begin(), want_vertex.end());
    want_vertex.erase(std::unique(want_vertex.begin(), want_vertex.end()), want_vertex.end());
    // One more vertex site per vertex and round: the next admissible
    // position (a crease's cap may need one per side).
    std::vector<VertexSite> new_vertex_sites;
    {
      const std::vector<VertexSite> candidates =
          vertex_sites(surface, want_vertex, repair.sphere_margin);
      for (std::size_t i = 0; i < candidates.size();) {
        std::size_t j = i;
        while (j < candidates.size() && candidates[j].vertex == candidates[i].vertex) ++j;
        const std::size_t k = i + vertex_site_count[candidates[i].vertex];
        if (k < j) new_vertex_sites.push_back(candidates[k]);
        i = j;
      }
    }
    // A vertex whose normal-based positions are used up (a flat vertex has
    // only one) and still has a diagonal: the cospherical cap was not fanned
    // around its vertex site. A site on v's sphere tilted from the inward
    // normal towards the diagonal's midpoint splits that diagonal (measured
    // on plc/cube after power-centre refinement: one face stayed at 4.02).
    {
      std::vector<std::uint32_t> has_new;
      for (const VertexSite& vs : new_vertex_sites) has_new.push_back(vs.vertex);
      std::vector<VertexSiteRequest> tilted = toward_face;
      for (const Diagonal& d : diagonals) {
        if (std::find(has_new.begin(), has_new.end(), d.vertex) != has_new.end()) continue;
        const Vec3 n = vertex_normal[d.vertex];
        if (!(length(n) > 0)) continue;
        const Vec3 nh = normalized(n);
        Vec3 t = 0.5 * (d.a + d.b) - surface.vertices[d.vertex];
        t = t - dot(t, nh) * nh;  // tangential part, towards the diagonal
        if (!(length(t) > 0)) continue;
        t = normalized(t);
        // Coarse tilts first, then the ones between: a tilted site whose own
        // faces are skewed is removed again, and the next round tries the
        // next tilt (Delft canal crop, a Top vertex with 10 m spheres: with
        // 30/50/70 only the repair ran out of tilts at 4.58; with these it
        // ends at 3.85).
        for (double deg : {30.0, 50.0, 70.0, 15.0, 40.0, 60.0, 80.0}) {
          const double phi = deg * M_PI / 180.0;
          tilted.push_back({d.vertex, -std::cos(phi) * nh + std::sin(phi) * t});
        }
      }
      // The first admissible site per vertex that is not already placed.
      for (const VertexSite& vs : directed_vertex_sites(surface, tilted, repair.sphere_margin)) {
        if (std::find(has_new.begin(), has_new.end(), vs.vertex) != has_new.end()) continue;
        std::vector<Vec3>& used = tilted_used[vs.vertex];
        const double r = surface.radius[vs.vertex];
        if (std::any_of(used.begin(), used.end(),
                        [&](const Vec3& u) { return distance(u, vs.position) < 1e-3 * r; }))
          continue;
        has_new.push_back(vs.vertex);
        used.push_back(vs.position);
        new_vertex_sites.push_back(vs);
      }
    }
    std::sort(removed.begin(), removed.end());
    removed.erase(std::unique(removed.begin(), removed.end()), removed.end());
    if (added.empty() && removed.empty() && new_vertex_sites.empty()) break;
    for (auto it = removed.rbegin(); it != removed.rend(); ++it) {
      sites.interior.erase(sites.interior.begin() + static_cast<std::ptrdiff_t>(*it));
      sites.interior_vertex.erase(sites.interior_vertex.begin() + static_cast<std::ptrdiff_t>(*it));
    }
    for (const Vec3& x : added) {
      sites.interior.push_back(x);
      sites.interior_vertex.push_back(-1);
    }
    for (const VertexSite& vs : new_vertex_sites) {
      sites.interior.push_back(vs.position);
      sites.interior_vertex.push_back(static_cast<std::int32_t>(vs.vertex));
      ++vertex_site_count[vs.vertex];
    }
    rs.added_vertex_sites += new_vertex_sites.size();
    rs.added_sites += added.size();
    rs.removed_sites += removed.size();
    ++rs.rounds;
    mesh = PolyMesh();  // the old mesh is not needed: lower peak memory
    mesh = build(round + 1);
  }
  if (progress) progress(1.0);
  if (repair_stats) *repair_stats = rs;
  return mesh;
}

}  // namespace urbanvoro
