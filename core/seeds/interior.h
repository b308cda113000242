#pragma once
// Interior Voronoi sites (thesis §4.3): random scattering (§4.3.1), graded
// density falling off away from the surface (§4.3.2), and a structured
// lattice joined to the surface cells by a graded transition (§4.3.3, the
// default for urban cases).
#include <cstdint>
#include <functional>
#include <vector>

#include "core/config/case_config.h"
#include "core/seeds/sites.h"

namespace urbanvoro {

struct InteriorStats {
  std::size_t candidates = 0;
  std::size_t rejected_outside_domain = 0;
  std::size_t rejected_in_sphere = 0;  // inside a surface sphere (would break conformity)
  std::size_t rejected_too_close = 0;  // closer than a fraction of the local spacing to a site
  std::size_t transition_sites = 0;    // graded sites (all of them for random/graded)
  std::size_t lattice_sites = 0;
  std::size_t vertex_sites = 0;           // one per surface vertex, on its own sphere
  std::size_t vertex_sites_rejected = 0;  // its site would enter another sphere or leave the domain
  double surface_spacing_min = 0;         // smallest h_v (mean incident edge length)
  double far_spacing = 0;                 // lattice spacing / largest cell size used
  double gradient = 0;                    // Lipschitz slope of the sizing field
};

/// Tunables beyond the case file, with the values the tests and the CLI use.
struct InteriorTuning {
  /// An interior site must lie this far outside every sphere, relative to
  /// its radius: |x − p_v| ≥ (1 + margin)·r_v.
  double sphere_margin = 0.05;
  /// Sites keep at least this fraction of the local spacing apart.
  double min_spacing_fraction = 0.7;
  /// ... and this fraction from the seeds and vertex sites. A smaller value
  /// lets sampled sites close the surface layer's cells off nearer the
  /// surface (fewer faces where surface cells meet at their deep end).
  double surface_spacing_fraction = 0.7;
  /// Refuse to make more sites than this (absurd parameters).
  std::size_t max_sites = 20'000'000;
  /// Place a vertex site (see sample_interior) under every surface vertex.
  /// Off by default: everywhere, they made the icosphere samples worse (max
  /// skewness 2.0 → 4.9 in voronoi_skewness_test, neighbour volume ratios up
  /// to 9 against the target 4 in voronoi_interior_test); the Voronoi stage
  /// adds them only at the vertices whose cap faces are skewed
  /// (core/voronoi/skewness_repair.h).
  bool vertex_sites = false;
  /// Empty, or one per seed pair: the spacing h_t of the sizing field at
  /// that seed, instead of the surface spacing of its triangle (see
  /// matched_seed_spacing in core/voronoi/interior_grading.h); ignored
  /// unless it has one value per seed pair.
  std::vector<double> seed_spacing;
  /// The straightforward evaluation: every candidate's sizing field, then
  /// each test in full (all 27 cells per exclusion-grid level, the exact
  /// side-of-mesh query). The fast path orders and bounds these so that no
  /// outcome changes; this one is kept to prove it, site for site
  /// (seeds_interior_exact_test). Same result, several times slower.
  bool reference_evaluation = false;
};

/// Interior sites for `surface` (closed, outward normals; `radius` per
/// vertex) that lie strictly inside the domain, strictly outside every
/// sphere, and not closer than a fraction of the local spacing to each other
/// or to the seeds. Sizes grow from the surface spacing h_v with slope
/// (growth − 1) up to the far-field spacing (`params.spacing`, 0 = automatic),
/// so neighbouring cell volumes change gradually. Deterministic for a given
/// `random_seed` (one std::mt19937_64, single-threaded).
/// Throws CaseError for absurd parameters, InputError-free otherwise.
///
/// Vertex sites (tuning.vertex_sites) come first in the result: for each
/// surface vertex v the point p_v − r_v·n_v on v's own sphere (n_v its
/// outward vertex normal), kept when it lies in the domain and outside every
/// other sphere (with the margin). Why: the inside seeds of v's k triangles
/// all lie on v's sphere, and the Delaunay triangulation of that cospherical
/// cap joins seeds of triangles that share only v by k − 3 "diagonal" edges.
/// Their dual faces are small polygons at p_v whose centre is far from the
/// line between the two cell centroids: checkMesh skewness ≈ 2.5/tan(θ/2)
/// for centroids θ apart as seen from v — above 4 once θ < 64° (measured on
/// the sample surfaces, issue 4). A site on the same sphere joins the cap, so
/// the cap is triangulated as a fan around it instead: no diagonal, no such
/// face, and p_v stays the circumcentre of every cap tetrahedron (the site is
/// on, not in, v's ball, so conformity is untouched). `site_vertex`, when
/// given, receives per returned site the vertex it was built on (-1 for the
/// sampled ones); build_voronoi snaps the cap's circumcentres by it.
std::vector<Vec3> sample_interior(const RefinedSurface& surface, const std::vector<SeedPair>& seeds,
                                  const InteriorParams& params, std::uint64_t random_seed,
                                  const InteriorTuning& tuning = {}, InteriorStats* stats = nullptr,
                                  const std::function<void(double)>& progress = {},
                                  std::vector<std::int32_t>* site_vertex = nullptr);

/// A vertex site (see sample_interior): a site on the sphere of `vertex`.
struct VertexSite {
  Vec3 position;
  std::uint32_t vertex = 0;
};

/// Admissible vertex-site positions (in the domain, outside every other
/// sphere by the margin) for each of `vertices`, grouped by vertex in vertex
/// order, best first: below the vertex normal, then below each distinct
/// triangle normal at the vertex.
std::vector<VertexSite> vertex_sites(const RefinedSurface& surface,
                                     const std::vector<std::uint32_t>& vertices,
                                     double sphere_margin = InteriorTuning{}.sphere_margin);

/// The surface spacing the sizing field starts from at each seed pair's
/// inside seed: the mean over its triangle's vertices of h_v (the mean
/// incident edge length).
std::vector<double> seed_surface_spacing(const RefinedSurface& surface,
                                         const std::vector<SeedPair>& seeds);

/// Outward vertex normals of `surface`: the sum of the incident triangles'
/// area vectors (not normalised).
std::vector<Vec3> vertex_normals(const RefinedSurface& surface);

/// A vertex site wanted on the sphere of `vertex`, at p_v + r_v·inward̂.
struct VertexSiteRequest {
  std::uint32_t vertex = 0;
  Vec3 inward;
};

/// The admissible ones of `requests` (in the domain, outside every other
/// sphere by the margin — the test vertex_sites() applies), in request order.
std::vector<VertexSite> directed_vertex_sites(
    const RefinedSurface& surface, const std::vector<VertexSiteRequest>& requests,
    double sphere_margin = InteriorTuning{}.sphere_margin);

/// Per candidate: 1 when it lies outside every sphere of `surface` by the
/// margin, |x − p_v| ≥ (1 + sphere_margin)·r_v — the condition every
/// interior site meets so that the spheres stay empty and the mesh conforms.
std::vector<std::uint8_t> outside_spheres(const RefinedSurface& surface,
                                          const std::vector<Vec3>& candidates,
                                          double sphere_margin = InteriorTuning{}.sphere_margin);

}  // namespace urbanvoro
