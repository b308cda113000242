#pragma once
// The Voronoi stage (thesis §5.1.3): the Delaunay tetrahedralization of all
// sites, whose dual cells around the inside sites become the mesh cells. No
// cell is ever clipped: boundary faces are the dual faces of the Delaunay
// edges between an inside and an outside seed of the same surface triangle,
// which lie on that triangle when the sphere configuration conforms (§3.2.2).
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "core/seeds/sites.h"
#include "core/voronoi/polymesh.h"
#include "core/voronoi/short_edges.h"

namespace urbanvoro {

/// Reports progress in [0, 1]; may throw Cancelled to stop the stage.
using ProgressCallback = std::function<void(double fraction)>;

/// The sites handed to build_voronoi cannot give a bounded, valid mesh (an
/// inside site on the convex hull, two sites at the same position, ...). This
/// is an upstream bug or a broken hand-made input, never a user's file error.
class VoronoiError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// How a surface patch appears in constant/polyMesh/boundary.
struct PatchOverride {
  std::string type;  // empty: default_patch_type(name)
  std::string name;  // empty: the input group name
};

struct VoronoiOptions {
  /// Keyed by input patch name. Patches renamed to the same name merge.
  std::map<std::string, PatchOverride> patch_overrides;
  /// Threads for the Delaunay insertion and the dual: 1 = sequential, 0 =
  /// all cores. The mesh is the same whatever the count.
  int threads = 1;
  /// CGAL's parallel insertion (Parallel_tag, a lock grid) from this many
  /// threads on; below, the insertion is sequential and only the dual's
  /// loops use the threads. On the project's 2-core machine two threads made
  /// the insertion no faster than one when it was idle and 2-2.7x slower
  /// when it was shared (README, "Tests and benchmarks"); 4 is not measured
  /// here. The mesh is the same either way.
  int parallel_insertion_threads = 4;
  /// Dual edges shorter than this times the local cell size are collapsed
  /// (core/voronoi/short_edges.h); 0 turns the pass off (tests that show
  /// what it removes).
  double short_edge_relative = kShortEdgeRelative;
};

/// What happened while building the dual; the invariants a conforming mesh
/// needs are zero counts here (tests assert them, the report shows them).
struct VoronoiStats {
  std::size_t sites = 0, inside_sites = 0;
  std::size_t delaunay_cells = 0;    // finite tetrahedra
  std::size_t voronoi_vertices = 0;  // merged circumcentre classes used by faces
  std::size_t snapped_to_surface_vertex =
      0;                               // tets whose circumcentre is a surface vertex (rule a)
  std::size_t cospherical_merges = 0;  // adjacent tets merged by the exact in-sphere test (rule b)
  std::size_t circle_merges = 0;   // tets merged by a shared edge circle and fourth site (rule a')
  std::size_t snap_conflicts = 0;  // classes that touched two different surface vertices
  std::size_t vanished_faces = 0;  // dual faces with < 3 distinct points (dropped)
  std::size_t vanished_foreign_faces =
      0;  // inside–outside edges of different triangles that vanished
  /// Inside–outside edges that do not belong to one seed pair but still bound
  /// a face: the surface did not conform there (uncovered triangles).
  std::size_t foreign_boundary_faces = 0;
  std::size_t pinched_faces = 0;  // a point repeats non-consecutively in a face
  std::size_t short_edges = 0;    // edges shorter than 1e-12 of the bbox diagonal
  std::size_t tiny_faces = 0;     // faces with area below 1e-24 of diagonal²
  /// Edges shorter than kShortEdgeRelative of the local site spacing,
  /// collapsed before the checks above (core/voronoi/short_edges.h).
  ShortEdgeCleanup short_edge_cleanup;
  double delaunay_seconds = 0, dual_seconds = 0;
  /// dual_seconds broken down by phase (wall seconds, in order).
  std::vector<std::pair<std::string, double>> phase_seconds;
  /// The same phases' CPU seconds (the process's, all threads): on a shared
  /// machine they move less than the wall seconds.
  std::vector<std::pair<std::string, double>> phase_cpu_seconds;
  /// Built on a kept triangulation (VoronoiTriangulation): sites inserted
  /// and removed instead of a new Delaunay tetrahedralization.
  bool reused_triangulation = false;
  std::size_t inserted_sites = 0, removed_sites = 0;
};

/// City4CFD naming convention: Terrain, Buildings*, Water, Vegetation are
/// walls; Front, Back, Side*, Top (and anything else) are generic patches.
std::string default_patch_type(const std::string& patch_name);

/// The dual's input in flat form, so it can be tested without refinement.
struct DualSites {
  std::vector<Vec3> points;
  std::vector<std::uint8_t> inside;  // 1: the site's cell is a mesh cell
  /// Generating surface triangle of a seed, -1 for interior (or test) sites.
  std::vector<std::int32_t> triangle;
  /// Outside sites: the patch (index into patch_names) of the boundary faces
  /// they bound. Ignored for inside sites.
  std::vector<std::uint32_t> patch;
  /// Empty, or per site: the surface vertex whose sphere a non-seed site
  /// lies on by construction (vertex sites), -1 otherwise.
  std::vector<std::int32_t> vertex;
};

/// Dual cells of the inside sites. `surface` (may be null) enables rule (a):
/// a tet whose four sites all lie on the sphere of vertex v by construction
/// (seeds of triangles that contain v, or v's vertex site) has circumcentre
/// p_v exactly. Cells are numbered in the order of their inside
/// sites. Throws VoronoiError when an inside cell would be unbounded.
PolyMesh build_voronoi_dual(const DualSites& sites, const std::vector<std::string>& patch_names,
                            const RefinedSurface* surface, const VoronoiOptions& options = {},
                            VoronoiStats* stats = nullptr, const ProgressCallback& progress = {});

/// The Delaunay tetrahedralization of the last build, kept for the next one:
/// a build of nearly the same sites (the skewness repair adds and removes a
/// few interior sites) inserts and removes only those instead of
/// tetrahedralizing again. The mesh is the one a fresh build gives, bit for
/// bit: CGAL's Delaunay_triangulation_3 is unique for a point set
/// (cospherical ties are broken by a symbolic perturbation in lexicographic
/// point order, not insertion order) and the dual does not depend on the
/// order in which CGAL stores its tetrahedra. Holds the triangulation's
/// memory until destroyed or cleared.
class VoronoiTriangulation {
 public:
  VoronoiTriangulation();
  ~VoronoiTriangulation();
  VoronoiTriangulation(VoronoiTriangulation&&) noexcept;
  VoronoiTriangulation& operator=(VoronoiTriangulation&&) noexcept;
  void clear();
  bool empty() const;
  struct Impl;  // CGAL types: in build_voronoi.cpp only
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// build_voronoi_dual on the triangulation kept in `keep` (updated to the
/// new sites, or built when empty or when most sites changed); `keep` holds
/// the triangulation of `sites` afterwards.
PolyMesh build_voronoi_dual(const DualSites& sites, const std::vector<std::string>& patch_names,
                            const RefinedSurface* surface, VoronoiTriangulation& keep,
                            const VoronoiOptions& options = {}, VoronoiStats* stats = nullptr,
                            const ProgressCallback& progress = {});

/// The flat DualSites of build_voronoi (seed pairs, then interior sites).
DualSites dual_sites(const RefinedSurface& surface, const Sites& sites);

/// Flattens surface seed pairs (inside, outside) and interior sites (inside)
/// and builds their dual. Boundary faces take the patch of the seed pair's
/// triangle; mesh points are in local coordinates, `origin` copied.
PolyMesh build_voronoi(const RefinedSurface& surface, const Sites& sites,
                       const VoronoiOptions& options = {}, VoronoiStats* stats = nullptr,
                       const ProgressCallback& progress = {});

/// build_voronoi on a kept triangulation (see VoronoiTriangulation).
PolyMesh build_voronoi(const RefinedSurface& surface, const Sites& sites,
                       VoronoiTriangulation& keep, const VoronoiOptions& options = {},
                       VoronoiStats* stats = nullptr, const ProgressCallback& progress = {});

}  // namespace urbanvoro
