#pragma once
// Collapse of near-zero-length Voronoi edges (issue 4: "no edge has zero
// length, no face has zero area"). The exact merge rules of build_voronoi
// (thesis §5.1.3: snapped surface vertices, exactly cospherical tets) join
// circumcentres that coincide in exact arithmetic. Sites that are only
// nearly cospherical (seeds computed in floating point from symmetric
// sphere triplets, lattices next to seeds) give distinct Voronoi vertices a
// rounding error apart: edges of 1e-10..1e-7 of the cell size and faces of
// 1e-15 m² whose normals are noise (checkMesh: non-orthogonality 79° on
// single_building with graded interior sites). This pass removes them.
#include <cstddef>

#include "core/voronoi/polymesh.h"

namespace urbanvoro {

/// Edges shorter than this times the local cell size are collapsed.
///
/// Why 1e-6. Below: the vertices of such an edge are closer than their own
/// position error can be trusted to separate them. Measured on every e2e
/// case (README, "Voronoi mesh: short edges"): a population of edges at
/// 1e-10..1e-7 of the cell size on the City4CFD domains (surface cells),
/// the square-root-of-rounding distance (sqrt(2^-53) ~ 1e-8) at which the
/// circumcentres of nearly cospherical tets separate, against the random
/// Voronoi diagram's own short edges whose tail ends near 1e-6 (plc cube:
/// 1 of 100 000 edge uses below 1e-5, none below 1e-6). Above: collapsing
/// an edge moves a point by at most its length, so faces warp and cell
/// volumes change by ~1e-6 of the cell size (1 µm on 1 m cells) — far
/// below anything the finite-volume discretisation sees; the boundary never
/// moves (see collapse_short_dual_edges), so the mesh volume is the same.
constexpr double kShortEdgeRelative = 1e-6;

struct ShortEdgeCleanup {
  std::size_t edges_below_threshold = 0;  // distinct edges shorter than the threshold
  std::size_t edges_collapsed = 0;        // of those, collapsed
  std::size_t edges_kept = 0;  // of those, kept: collapsing would move the boundary or break a cell
  std::size_t points_merged = 0;  // points removed
  std::size_t faces_removed = 0;  // faces left with fewer than 3 distinct points
  double seconds = 0;             // wall time of the pass
  double min_edge_relative = 0;   // shortest remaining edge over its local cell size (0: none)
};

/// Collapses every edge of `mesh` shorter than `relative` times the local
/// cell size h (per face: cbrt of the smaller volume of its cells, the
/// scale issue 4 measures face areas against). The end points of short edges are joined by
/// union-find; each class becomes one point, at the position of one of its members:
///  - a class with points of boundary faces goes to its member that lies on
///    every boundary face any member lies on (a surface vertex, or a point
///    of the common boundary faces), so no boundary point leaves its surface
///    plane and boundary faces stay exactly on the refined surface; a class
///    without such a member is not collapsed;
///  - otherwise the member with the lowest point index (deterministic: points
///    are numbered by first use in OpenFOAM face order).
/// Then repeated consecutive points are removed from each face, and faces
/// left with fewer than 3 points are dropped. A class whose collapse would
/// pinch a face (a point repeated non-consecutively) or leave a cell with
/// an edge not shared by exactly two of its faces is not collapsed. Face
/// order (owner < neighbour, upper-triangular, patches) is kept; points are
/// renumbered by first use. Deterministic whatever the thread count.
ShortEdgeCleanup collapse_short_dual_edges(PolyMesh& mesh, double relative = kShortEdgeRelative);

}  // namespace urbanvoro
