#pragma once
// Gradation of the interior sites against the surface cells (issue 4:
// "neighbouring cell sizes change gradually ... aim for ≤ 4"; thesis §4.3).
//
// Measured on single_building before it: 3 487 of 49 393 internal faces had a
// face-neighbour volume ratio above 4 (1 461 between two surface cells,
// 1 648 surface–interior, 378 interior–interior; max 30.0). Two causes on the
// interior side:
//
// - The sizing field started from the surface spacing h_t (mean incident edge
//   length), but a surface cell's volume is not ~h_t³: it varied as
//   0.10–0.59·h_t³ (5 %–95 %; median 0.29), while a dart-thrown interior cell
//   has ~0.57·h³ (median; 0.39–0.90). So the interior cells next to the
//   surface were twice the surface cells on average and up to 28× next to
//   clusters of small triangles. Fix: build the Voronoi cells once, then
//   sample the interior again with h_t = (V_t / 0.565)^(1/3) from each surface
//   cell's volume V_t (never above the surface spacing, never below half of
//   it), so the first interior cells are sized like the surface cells they
//   touch.
// - Dart throwing leaves cells that differ by ~3 in volume at constant h.
//   Fix: Lloyd iterations on the sampled sites (each moves to its cell's
//   centroid), which even out neighbouring cells: interior–interior faces
//   above 4 647 → 520 with one iteration (single_building). Only sites whose
//   cells do not touch a surface cell move: moving those too gave fewer still
//   (276 after two iterations) but doubled the skewed faces the skewness
//   repair must fix and left one at 4.6 on plc/oblong (checkMesh's limit is
//   4).
//
// Together (single_building): faces above 4 3 487 → 2 425, max 30.0 → 19.9,
// cells 8 626 → 11 065; what is left is mostly between two surface cells,
// set by refinement's triangle sizes (README "Status"). Cost: two more
// Voronoi builds.
//
// Conformity is kept: sites stay outside every sphere (a move that would enter
// one is not made) and inside the domain (a convex cell contains its
// centroid). Seeds, vertex sites and lattice sites (exactly regular: build
// rule b needs them cospherical) are never moved.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/config/case_config.h"
#include "core/quality/quality.h"
#include "core/seeds/interior.h"
#include "core/seeds/sites.h"
#include "core/voronoi/build_voronoi.h"

namespace urbanvoro {

struct InteriorGradingOptions {
  /// Volume of a dart-thrown interior cell per h³ of the sizing field
  /// (measured: median 0.565 on single_building). Larger: smaller interior
  /// cells next to the surface, more cells.
  double interior_volume_per_h3 = 0.565;
  /// The matched spacing stays within [min_fraction, 1]·h_t.
  double min_fraction = 0.5;
  /// Sample again with the spacing matched to the surface cells.
  bool match_surface_cells = true;
  /// Lloyd iterations (0: none). A second one gained little for its build
  /// (single_building: faces above 4 2 425 → 2 384).
  int lloyd_iterations = 1;
  double sphere_margin = InteriorTuning{}.sphere_margin;
};

struct InteriorGradingStats {
  int voronoi_builds = 0;         // extra Voronoi builds it made
  std::size_t sites_before = 0;   // interior sites it was given
  std::size_t sites_after = 0;    // ... and left
  std::size_t lloyd_moves = 0;    // site moves over all iterations
  std::size_t lloyd_blocked = 0;  // moves not made: the centroid is in a sphere
  bool skipped = false;           // a build failed (the caller's build reports why)
};

/// Spacing of the interior sizing field per seed pair from the volume V_t of
/// its surface cell (cells 0 .. seeds−1 of a build_voronoi mesh):
/// h_t = (V_t / volume_per_h3)^(1/3), clamped to [min_fraction, 1]·spacing[t].
std::vector<double> matched_seed_spacing(const std::vector<double>& cell_volume,
                                         const std::vector<double>& spacing, double volume_per_h3,
                                         double min_fraction);

/// Replaces `sites.interior` (and `interior_vertex`) by graded sites (see the
/// top of this file) for the graded and lattice methods; leaves the random
/// method's uniform sites as they are. Deterministic for `random_seed`.
void grade_interior_sites(const RefinedSurface& surface, Sites& sites, const InteriorParams& params,
                          std::uint64_t random_seed, const VoronoiOptions& voronoi = {},
                          const InteriorGradingOptions& options = {},
                          InteriorGradingStats* stats = nullptr,
                          const ProgressCallback& progress = {});

}  // namespace urbanvoro
