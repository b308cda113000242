#pragma once
// Collapse of near-zero-length Voronoi edges (issue 4: "no edge has zero
// length, no face has zero area"). The exact merge rules of build_voronoi
// (thesis §5.1.3: snapped surface vertices, exactly cospherical tets) join
// circumcentres that coincide in exact arithmetic. Sites that are only
// nearly cospherical (seeds of coplanar triangles in regular patterns,
// computed in floating point) give distinct Voronoi vertices a rounding
// error apart: edges down to 6e-16 of the cell size and faces of 1e-15 m²
// whose normals are noise (checkMesh: non-orthogonality 78.9° on
// single_building with graded interior sites). This pass removes them.
#include <cstddef>

#include "core/voronoi/polymesh.h"

namespace urbanvoro {

/// Edges shorter than this times the local cell size h (cbrt of the
/// smaller volume of the cells of a face that has the edge) are collapsed.
///
/// Why 1e-6. Measured on every e2e_mesh case (README, Status): the edges
/// that nearly cospherical sites leave lie at 1e-16..1e-7 h, all on faces
/// of surface cells (single_building: 163 edge uses below 1e-6 h, 135 below
/// 1e-8 h, against 7 interior-interior ones below 1e-4 h and none below
/// 1e-5 h). Below ~1e-8 h (the square root of the double precision, where
/// the circumcentres of a nearly cospherical group separate) the edge's
/// direction, and the normal of a face made of such edges, is rounding
/// noise. 1e-6 h keeps two decades above that population, and is where the
/// random diagram's own short edges end (the shortest on any case without
/// cospherical groups: 1.6e-6 h, plc/oblong): only 6 of the 14 cases have an
/// edge below it. Collapsing moves a point by at most the class's extent
/// (~1e-6 h), so faces warp and cell volumes change by ~1e-6 of the cell
/// size (1 µm on 1 m cells), far below anything the finite-volume
/// discretisation sees; boundary points move only onto a point of all their
/// boundary faces (see collapse_short_dual_edges), so the boundary and the
/// mesh volume stay as they are.
constexpr double kShortEdgeRelative = 1e-6;

struct ShortEdgeCleanup {
  std::size_t edges_below_threshold = 0;  // distinct edges shorter than the threshold
  std::size_t edges_collapsed = 0;        // of those, collapsed
  std::size_t edges_kept = 0;  // of those, kept: collapsing would move the boundary or break a cell
  std::size_t points_merged = 0;  // points removed
  std::size_t faces_removed = 0;  // faces left with fewer than 3 distinct points
  double seconds = 0;             // wall time of the pass
};

/// Collapses every edge of `mesh` shorter than `relative` times the local
/// cell size h (above). Candidates are the edges shorter than `relative`
/// times the bounding box's diagonal (one parallel scan; only their cells'
/// volumes are computed). The end points of short edges are joined by
/// union-find; each class becomes one point, at the position of a member:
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
