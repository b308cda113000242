#pragma once
// CGAL-free interface to the one translation unit that runs CGAL's
// corefinement with the exact-construction kernel (boolean.cpp), so the
// rest of assembly compiles quickly (issue 5, "True intersections next").
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/vec3.h"
#include "core/io/triangle_soup.h"

namespace urbanvoro::detail {

/// A closed, 2-manifold triangle mesh oriented to bound its volume
/// (normals outward), each face carrying its patch index.
struct PatchedMesh {
  std::vector<Vec3> points;
  std::vector<Triangle> triangles;
  std::vector<std::uint32_t> patch;
};

/// Outcome of offset_outward.
struct OffsetOutcome {
  bool ok = false;
  std::string method;           // "mitered" (planes moved by the distance) or "scaled"
  double max_displacement = 0;  // largest distance a point moved
};

/// Moves every face of a closed, outward-oriented solid outward by
/// `distance` (mitered vertex offset; where that would make the surface
/// intersect itself, a scaling about its box centre whose farthest point
/// moves by `distance`). Faces keep their patches; the topology does not
/// change. Returns !ok (and leaves `solid` unchanged) when neither gives a
/// surface without self-intersections.
OffsetOutcome offset_outward(PatchedMesh& solid, double distance);

/// Outcome of close_gaps_between_solids.
struct GapOutcome {
  double tolerance = 0, margin = 0;
  std::vector<std::size_t> changed;  // solids with moved vertices, ascending
  /// Solids whose moves would have broken them (a self-intersection, a
  /// face turned over): kept as they were, with the reason.
  std::vector<std::pair<std::size_t, std::string>> reverted;
  std::size_t vertices_moved = 0;         // in the changed solids
  std::size_t vertices_lowered = 0;       // of those, bottom vertices also moved down
  std::size_t vertices_in_contact = 0;    // within the tolerance, no fluid between (a roof step)
  std::size_t vertices_unplaced = 0;      // no point inside the other solid found
  std::size_t vertices_kept = 0;          // placed, but the move would turn a face next to it over
  std::size_t vertices_kept_tilting = 0;  // placed, but a facing wall would move only in part
  double max_displacement = 0;
};

/// Gap closing between building solids (gaps.cpp): every vertex of a solid
/// that lies outside all the others and closer than `tolerance` to one of
/// them moves onto that one's surface and `margin` inside it, so that
/// facing walls a few centimetres apart overlap and their union has no
/// slot (or, once snapped, no wedge of a fraction of a degree). Moves are
/// computed against the solids as given; a solid whose moves would make it
/// intersect itself keeps its points. Vertices on a solid's bottom also move
/// down (see the .cpp). Closed, outward-oriented, valid solids expected.
GapOutcome close_gaps_between_solids(std::vector<PatchedMesh>& solids, double tolerance,
                                     double margin);

struct SubtractOptions {
  /// Groups of touching solids whose union or difference CGAL refuses
  /// (non-manifold results) are retried with every solid of the group
  /// offset outward by this much (offset_outward); 0 = never.
  double touch_offset = 0;
};

struct SubtractResult {
  bool ok = false;
  std::string error;  // why not, when !ok
  PatchedMesh mesh;   // the fluid region: domain minus the union of the solids
  /// The same with every point rounded to nearest from its exact value
  /// (`mesh` has CGAL's interval approximations, within a relative 1e-5).
  PatchedMesh mesh_nearest;
  /// Solids that could not be united with the others (corefinement refused
  /// them: non-manifold output or a self-intersection); left out of `mesh`.
  std::vector<std::size_t> failed_solids;
  std::size_t clusters = 0;  // groups of solids whose boxes overlap, united together
  /// Groups whose union could not be subtracted from the domain; their
  /// solids (failed_subtraction) are left out of `mesh`.
  std::size_t failed_clusters = 0;
  std::vector<std::size_t> failed_subtraction;
  /// Solids that were rejected before any CGAL call (not closed, not a
  /// 2-manifold, self-intersecting or without volume), with the reason.
  std::vector<std::pair<std::size_t, std::string>> rejected_solids;
  /// Solids that went into the result offset outward (touch_offset), the
  /// groups they form, and the largest displacement of a point.
  std::vector<std::size_t> offset_solids;
  std::size_t offset_clusters = 0;
  double offset_max_displacement = 0;
  std::size_t offset_scaled = 0;  // of offset_solids: scaled, not mitered
  /// Subtraction needed one group at a time (the one-shot difference failed).
  bool subtracted_per_group = false;
};

/// domain − (solid_0 ∪ solid_1 ∪ …) with CGAL PMP corefinement (Epeck):
/// solids whose bounding boxes overlap are united first, then every union is
/// subtracted from the domain. Every output face keeps the patch of the
/// input face it lies in; output points are the exact results rounded to
/// double (input points are reproduced exactly).
SubtractResult subtract_solids(const PatchedMesh& domain, const std::vector<PatchedMesh>& solids,
                               const SubtractOptions& options = {});

}  // namespace urbanvoro::detail
