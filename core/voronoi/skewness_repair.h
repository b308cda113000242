#pragma once
// The Voronoi stage with a skewness repair (issue 4: checkMesh must print
// "Mesh OK"; its skewness limit is 4).
//
// What is left after the vertex sites (core/seeds/interior.h) are small
// faces where the cells of the surface layer (seeds, vertex sites) meet at
// their deep end, below the surface, because no sampled site happened to
// close them off there (dart throwing): checkMesh skewness 4–5 on a handful
// of faces per sample surface, different ones for each random seed. A
// site at such a face's centre claims the region where the two cells meet,
// so they no longer share that face. The face centre is on the Voronoi face
// of the two cells, so no site is nearer to it than those two (it keeps half
// their spacing from every site); it must still lie outside every sphere
// (else a sphere would no longer be empty and conformity would break): where
// it does not, the sampled or vertex site of the two cells is removed
// instead. Seeds are never touched, so the boundary stays the refined surface.
#include <cstddef>

#include "core/seeds/sites.h"
#include "core/voronoi/build_voronoi.h"

namespace urbanvoro {

struct SkewnessRepairOptions {
  /// Internal faces above this skewness (OpenFOAM's definition) are
  /// repaired. Below checkMesh's limit of 4 so the result keeps a margin.
  double target = 3.6;
  int max_rounds = 4;           // Voronoi rebuilds at most (0: no repair)
  double sphere_margin = 0.05;  // as InteriorTuning::sphere_margin
};

struct SkewnessRepairStats {
  int rounds = 0;                                              // rebuilds done
  std::size_t added_sites = 0;                                 // at face centres
  std::size_t removed_sites = 0;                               // sampled or vertex sites removed
  std::size_t initial_faces_above = 0, final_faces_above = 0;  // internal faces above target
  double initial_max_skewness = 0, final_max_skewness = 0;     // internal faces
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
