#pragma once
// The Voronoi stage with a skewness repair (issue 4: checkMesh must print
// "Mesh OK"; its skewness limit is 4). Measured on the e2e surfaces, the
// faces above 4 are all between two surface cells, of two kinds:
//
// - Cap diagonals: the inside seeds of a vertex v's k triangles all lie on
//   v's sphere; the Delaunay triangulation of that cospherical cap joins
//   seeds of triangles that share only v by k − 3 edges whose dual faces are
//   small polygons at p_v, far from the line between the two cell centroids:
//   skewness ≈ 2.5/tan(θ/2) for centroids θ apart as seen from v, above 4
//   once θ < 64° (high valences, skinny fans). Fix: v's vertex site, a site
//   on v's own sphere (core/seeds/interior.h), so the cap is a fan around it.
//   Not everywhere: on the icosphere samples vertex sites at every vertex
//   raised the maximum skewness from 2.0 to 4.9 (voronoi_skewness_test). At
//   a crease one site does not fan both sides of the cap: a face that stays
//   above target gets the vertex's next site (below another triangle normal),
//   and a site at the centroid of its points outside v's sphere where no
//   site on the sphere is admissible (a building's corner edge, Delft).
// - Deep ends: surface cells that meet below the surface, where no sampled
//   site happened to close them off (dart throwing), in small faces.
//   Fix: a site at the face centre claims the region where the two cells
//   meet. The face centre is on the Voronoi face of the two cells, so no
//   site is nearer to it than those two (it keeps half their spacing from
//   every site); it must lie outside every sphere (else a sphere would no
//   longer be empty and conformity would break): where it does not, the
//   sampled or vertex site of the two cells is removed instead.
// - Corner ends (measured on Delft LoD1.2 crops, tests/e2e/
//   e2e_delft_crop_test.cpp): two seed cells whose triangles share no
//   vertex meet in a small face inside a sphere — across the concave corner
//   where a building wall stands on the terrain (skewness 4.53, inside the
//   sphere of a vertex of one of the triangles), or next to a crop's side
//   (4.006, inside a third vertex's sphere). No site may enter that sphere
//   and neither cell is a removable site, so the repair stalled. Fix: a
//   vertex site of the vertex whose sphere holds the face centre deepest, at
//   the point of its sphere nearest the face (on, not in, its ball; it
//   claims the region where the two cells meet), else tilted towards the
//   two seeds as for a cap diagonal.
//
// Seeds are never touched, so the boundary stays the refined surface. Tried
// and rejected (measured): merging near-coincident Voronoi vertices (1e-4 to
// 1e-2 of the site spacing) and agglomerating the two cells of a skewed face
// both left faces above 70° (up to 170°) non-orthogonality.
#include <cstddef>
#include <vector>

#include "core/seeds/sites.h"
#include "core/voronoi/build_voronoi.h"

namespace urbanvoro {

struct SkewnessRepairOptions {
  /// Internal faces above this skewness (OpenFOAM's definition) are
  /// repaired. Below checkMesh's limit of 4 so the result keeps a margin.
  double target = 3.6;
  /// Voronoi rebuilds at most (0: no repair); plc/oblong needs 5 since the
  /// interior grading (core/voronoi/interior_grading.h).
  int max_rounds = 8;
  double sphere_margin = 0.05;  // as InteriorTuning::sphere_margin
  /// Rebuilds insert and remove the changed sites in the first build's
  /// Delaunay triangulation instead of tetrahedralizing again (same mesh,
  /// bit for bit; false: a fresh build per round, for comparison).
  bool reuse_triangulation = true;
  /// Repair "corner ends" (above) with vertex sites; false: leave them, as
  /// before (for the test that shows the difference).
  bool corner_end_vertex_sites = true;
};

struct SkewnessRepairStats {
  int rounds = 0;                                              // rebuilds done
  std::size_t added_sites = 0;                                 // at face centres
  std::size_t added_vertex_sites = 0;                          // on the sphere of a cap's vertex
  std::size_t removed_sites = 0;                               // sampled or vertex sites removed
  std::size_t initial_faces_above = 0, final_faces_above = 0;  // internal faces above target
  double initial_max_skewness = 0, final_max_skewness = 0;     // internal faces
  /// Per build (the first, then one per round): internal faces above
  /// target and the largest skewness of that build, so a report shows
  /// whether the repair was still making progress when it stopped.
  struct Round {
    std::size_t faces_above = 0;
    double max_skewness = 0;
  };
  std::vector<Round> history;
};

/// build_voronoi, then up to `max_rounds` repairs of the internal faces
/// above `target` skewness, each followed by a rebuild. `sites.interior` (and
/// `interior_vertex`) are updated to the sites of the returned mesh; seed
/// pairs are never changed. Stops early when no face is above target or
/// nothing can be changed.
PolyMesh build_voronoi_repaired(const RefinedSurface& surface, Sites& sites,
                                const VoronoiOptions& options = {},
                                const SkewnessRepairOptions& repair = {},
                                VoronoiStats* stats = nullptr,
                                SkewnessRepairStats* repair_stats = nullptr,
                                const ProgressCallback& progress = {});

}  // namespace urbanvoro
