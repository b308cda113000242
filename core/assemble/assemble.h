#pragma once
// Assembly of a closed, patch-preserving domain from City4CFD's raw output
// (issue 5; thesis §6.1 "Fixing overlaps at partitioning walls" made a
// feature). City4CFD writes every building bottom as an exact copy of the
// terrain triangle beneath it and the two sides of a partition wall between
// touching buildings as two copies of the same faces: the surface is closed
// but not a 2-manifold. Removing such coincident pairs joins the walls to the
// terrain and touching buildings into one solid without moving a point;
// validate() then orients the result out of the fluid. What cannot be made
// valid is reported per building (shell of building faces).
#include <cstdint>
#include <string>
#include <vector>

#include "core/domain/domain.h"
#include "core/io/triangle_soup.h"

namespace urbanvoro {

struct AssembleOptions {
  /// Leave out every building that keeps the result from validating (each
  /// named in the report), instead of failing.
  bool skip_bad_buildings = false;
  /// Patches whose name starts with this (case-insensitive) are buildings
  /// ("Buildings" in City4CFD's OBJ, "buildings" in the Seattle STL set).
  std::string building_prefix = "building";
  /// When exact coincidences leave intersections (walls that overlap without
  /// matching face for face, buildings reaching below the terrain): subtract
  /// the union of the building solids from the domain without buildings with
  /// CGAL corefinement (exact constructions).
  bool resolve_intersections = true;
  /// Groups of touching buildings whose union, or whose difference from the
  /// domain, CGAL's corefinement refuses (the result would not be a
  /// 2-manifold: buildings touching along a wall line or a corner, a
  /// footprint meeting the terrain edge for edge) are retried with each of
  /// their buildings offset outward by this distance (input units; 1 mm for
  /// City4CFD's metres, far below LoD2.2's ~10 cm accuracy): touching then
  /// becomes overlapping. Reported per building; 0 = never.
  double touch_offset = 1e-3;
  /// A building that is not a valid solid after its gaps are closed (a
  /// crack along a roof ridge whose rims cross) is repaired by merging its
  /// points closer than this (input units) and closing the gaps again;
  /// kept only if it then validates. 0 = never.
  double building_merge_tolerance = 0.01;
  /// Needles and slivers: edges shorter than this fraction of the bounding-
  /// box diagonal are collapsed where that moves no patch boundary, sharp
  /// edge or corner (collapse_short_edges); 0 = none.
  double collapse_edges_relative = 1e-4;
  /// Angle between face normals above which an edge is sharp for the
  /// collapse (the refiner's default threshold, thesis §4.1.1).
  double sharp_angle_deg = 30.0;
  /// Open loops of at most this many edges in the domain without buildings or
  /// in one building are closed when planar (close_planar_holes); 0 = none.
  int close_holes_max_edges = 64;
  /// Geometric tolerance (absolute, input units: metres for City4CFD): once
  /// the domain is valid, vertices closer than this are merged and a vertex
  /// this close to an edge is inserted into it (snap_to_tolerance); 0 = off.
  /// City4CFD's LoD1.2 footprints are accurate to ~10 cm; details below that
  /// (millimetre wall strips, near-coincident points) only pin the
  /// refinement's spheres (thesis §3.2.3 C1, C4).
  double snap_tolerance = 0.1;
  /// Before the Boolean step, with the same tolerance: a vertex of a
  /// building solid outside every other one and closer than snap_tolerance
  /// to one moves onto its surface and touch_offset inside it (gaps.cpp),
  /// so facing walls a few centimetres apart overlap instead of leaving a
  /// slot that snapping would turn into a wedge of a fraction of a degree
  /// (refinement cannot converge in one: thesis §3.2.3 C1/C2).
  bool close_gaps = true;
  /// After the Boolean step: edges shorter than this fraction of the
  /// bounding-box diagonal are collapsed even between corners or across
  /// feature lines (collapse_short_edges' corner_length), where the result
  /// stays valid; 0 = none.
  double collapse_corner_edges_relative = 1e-6;
  ValidationOptions validation;
};

/// Gaps between building solids closed before the Boolean step (see
/// AssembleOptions::close_gaps).
struct GapReport {
  double tolerance = 0;  // the snap tolerance; 0 = not run
  double margin = 0;     // how far inside the other building a moved vertex goes
  std::size_t buildings_changed = 0;
  std::size_t vertices_moved = 0;
  std::size_t vertices_lowered = 0;       // of those: on a bottom, also moved down
  std::size_t vertices_in_contact = 0;    // within the tolerance, no fluid between: not moved
  std::size_t vertices_unplaced = 0;      // within the tolerance, no point inside found: not moved
  std::size_t vertices_kept = 0;          // the move would turn a face next to it over: not moved
  std::size_t vertices_kept_tilting = 0;  // a facing wall would move only in part (tilt): not moved
  double max_displacement = 0;
  std::vector<std::size_t> building_ids;  // changed buildings (ids as in problems)
  /// Buildings whose moves would have broken them (kept as they were): id, why.
  std::vector<std::pair<std::size_t, std::string>> reverted;
};

/// An open loop (gap) of the input: closed, or why not.
struct HoleReport {
  std::string where;  // "Terrain", "building 17"
  Vec3 location;      // centre of its vertices, user coordinates
  std::size_t edges = 0;
  double perimeter = 0;
  double extent = 0;           // largest distance of a vertex from the centre
  double plane_deviation = 0;  // largest distance of a vertex from its best plane
  bool closed = false;
  std::string closed_as;  // "plane" or "height field" (as seen from above)
  std::string what;       // why not closed (empty when closed)
};

/// Edge collapse of needles and slivers (see collapse_short_edges).
struct CollapseReport {
  double max_length = 0;  // edges shorter than this were candidates
  std::size_t candidates = 0;
  std::size_t collapsed = 0;
  std::size_t kept_feature = 0;   // both ends fixed (corners or off the feature line)
  std::size_t kept_geometry = 0;  // would flip or bend a face, or break the manifold
  double volume_change = 0;       // enclosed volume after minus before
  /// The second pass after the Boolean step (corner_length): edges between
  /// corners collapsed, and whether that pass was reverted.
  std::size_t corner_collapsed = 0;
  bool corner_reverted = false;
  double shortest_edge_before = 0, shortest_edge_after = 0;
  double smallest_angle_deg_before = 0, smallest_angle_deg_after = 0;
  bool reverted = false;  // the collapsed surface did not validate: the input is kept
  std::string note;
};

/// Snapping to the geometric tolerance (see snap_to_tolerance).
struct SnapReport {
  double tolerance = 0;
  bool applied = false;                 // the snapped surface validated and was kept
  bool reverted = false;                // it never validated: the input is kept
  std::size_t clusters = 0;             // groups of vertices merged into one
  std::size_t vertices_merged = 0;      // vertices moved onto another vertex
  std::size_t vertices_onto_edges = 0;  // vertices inserted into another face's edge
  std::size_t faces_removed = 0;        // faces that became degenerate or coincident pairs
  std::size_t vertices_kept = 0;        // left in place because snapping them did not validate
  std::size_t rounds = 0;               // snapping attempts (one more per round of kept vertices)
  std::size_t folds_prevented = 0;      // sharp folds a snap made, undone by keeping vertices
  std::size_t folds_left = 0;           // such folds that could not be undone (0 normally)
  /// Sharp edges a snap made meet at under 10 degrees at a vertex (a corner
  /// snapped onto the next building's: a pinch), undone by keeping the
  /// vertex that moved farthest; and those left (0 normally).
  std::size_t narrow_angles_prevented = 0, narrow_angles_left = 0;
  double max_displacement = 0;                 // farthest any input vertex moved
  double volume_before = 0, volume_after = 0;  // enclosed fluid volume
  std::string note;
};

/// Signs that a surface is City4CFD's raw output rather than a domain
/// (issue 5): faces with exactly the same three points (after merging points
/// by coordinate). A valid domain has none, so assembling on this test can
/// never alter a valid input; City4CFD writes one per building-bottom
/// triangle and per partition-wall triangle.
struct RawInputSigns {
  std::size_t coincident_faces = 0;  // faces that share their three points with another
  bool raw() const { return coincident_faces > 0; }
};
RawInputSigns detect_raw_city4cfd(const TriangleSoup& soup);

/// One building (a connected set of building faces as read) that keeps the
/// domain from being valid.
struct BuildingProblem {
  std::size_t building = 0;  // index into AssembleReport::buildings order
  Vec3 location;             // bounding-box centre, user coordinates
  BoundingBox bbox;          // user coordinates
  std::size_t faces = 0;
  std::size_t open_edges = 0;          // edges used once by the building alone (as read)
  std::size_t intersecting_pairs = 0;  // face pairs it is part of that cross or overlap
  std::size_t coplanar_overlaps = 0;   // of those, pairs overlapping in a common plane
  std::size_t non_manifold_edges = 0;  // after coincident pairs were removed
  std::size_t border_edges = 0;        // after coincident pairs were removed
  std::vector<std::string> partners;   // "building 17", "Terrain", ...
  std::string what;                    // one human sentence
  bool skipped = false;
};

struct AssembleReport {
  std::size_t triangles_in = 0, triangles_out = 0;
  std::size_t points_merged = 0;                 // vertices at the same coordinates as another
  std::size_t identical_copies_removed = 0;      // same patch, same orientation: one kept
  std::size_t coincident_pairs_removed = 0;      // pairs of faces removed together
  std::size_t coincident_building_terrain = 0;   // of those: building on a non-building patch
  std::size_t coincident_building_building = 0;  // of those: partition walls
  std::size_t buildings_in = 0;                  // building shells as read
  std::size_t buildings_out = 0;  // building solids after assembly (shells of building faces)
  std::size_t buildings_skipped = 0;
  /// Face pairs that still intersect once exact coincidences are removed
  /// (counted only when that surface is not already valid).
  std::size_t intersecting_pairs_after_coincidences = 0;
  std::size_t coplanar_overlaps_after_coincidences = 0;
  /// The result came from the Boolean step (domain − ∪ buildings).
  bool intersections_resolved = false;
  std::size_t solids_united = 0;   // building solids in the union
  std::size_t solid_clusters = 0;  // groups of solids with overlapping boxes
  /// Buildings united offset outward by touch_offset, the groups they form,
  /// the largest distance a point moved, and how many were scaled about
  /// their centre instead of mitered (a notch narrower than the offset).
  std::size_t buildings_offset = 0, offset_groups = 0, buildings_offset_scaled = 0;
  double offset_distance = 0, offset_max_displacement = 0;
  std::vector<std::size_t> offset_building_ids;  // building ids (as in problems)
  /// Fluid regions sealed off by the Boolean step (between a building and
  /// the terrain), filled in: how many and their volume.
  std::size_t sealed_pockets_filled = 0;
  double sealed_pocket_volume = 0;
  /// Buildings repaired by merging close points (building_merge_tolerance).
  std::size_t buildings_repaired = 0;
  std::size_t passes = 0;  // assembly passes (one more per round of skipped buildings)
  bool volume_before_defined = false;
  double volume_before = 0;  // fluid volume of the input, when it is valid as read
  double volume_after = 0;   // fluid volume of the result (valid only)
  std::vector<BuildingProblem> problems;
  std::vector<HoleReport> holes;  // open loops found, closed or not
  std::size_t holes_closed = 0;
  std::size_t hole_faces_added = 0;
  GapReport gaps;
  CollapseReport collapse;
  SnapReport snap;
  std::vector<std::string> patch_names_in;  // patches with faces, as read
  std::vector<std::string> notes;           // what was done, in order, for the log
};

struct AssembleResult {
  bool valid() const { return validation.valid(); }
  /// validate() of the assembled surface: its Domain is the result (oriented
  /// out of the fluid, every face with the patch of the input face it came from).
  ValidationResult validation;
  /// The assembled surface before validation (what was validated).
  TriangleSoup assembled;
  AssembleReport report;
};

/// Removes exact coincidences (see the file comment), validates, and, with
/// skip_bad_buildings, leaves out the buildings that still fail, repeating
/// until the result validates or nothing more can be left out.
AssembleResult assemble(TriangleSoup soup, const AssembleOptions& options = {});

/// Step 1 alone (exposed for tests): merges points with equal coordinates and
/// removes coincident face groups in pairs (identical copies of one patch and
/// orientation are reduced to one first). Counts go into `report`.
TriangleSoup remove_coincident_faces(TriangleSoup soup, const std::vector<char>& is_building_patch,
                                     AssembleReport& report);

/// Collapses the edges of a valid domain surface (closed, 2-manifold,
/// oriented) shorter than `max_length`, one endpoint into the other, where
/// the moving endpoint lies on no feature (a smooth vertex: its faces stay
/// within a small angle of their plane) or slides along the one feature line
/// it lies on without leaving it (patch boundaries and sharp edges stay
/// where they are; corners never move). Thesis §4.1: short edges force the
/// refinement's spheres down to their length. The result is validated; when
/// it is not valid the surface is left unchanged (report.reverted); when it
/// is and `validated` is given, it receives that validation.
/// Edges shorter than `corner_length` may also move a corner or leave a
/// feature line (by less than that length): the Boolean step's rounding of
/// exact intersection points leaves edges of 1e-15 to 1e-6 between corners.
CollapseReport collapse_short_edges(TriangleSoup& surface, double max_length,
                                    double sharp_angle_deg, const ValidationOptions& validation,
                                    ValidationResult* validated = nullptr,
                                    double corner_length = 0);

/// Snaps away the details of a valid domain surface below `tolerance`
/// (thesis §3.2.3: a feature closer than the tolerance pins the first
/// spheres at that size): vertices closer than the tolerance merge into one
/// (a corner before a feature-line vertex before a smooth one, and a vertex
/// of a non-building patch before a building's), a vertex within the
/// tolerance of an edge's interior is inserted into that edge (its faces
/// split there; the lower-ranked of vertex and edge moves), then faces with
/// a repeated vertex and coincident pairs (the sides of a closed slot) are
/// removed. No vertex moves farther than the tolerance; every face keeps its
/// patch. The result is validated; where it is not valid, the vertices of
/// the faces validation names stay put and snapping is redone (at most 24
/// rounds), else the surface is left unchanged (report.reverted). When it
/// is kept and `validated` is given, it receives that validation. Throws
/// CaseError (/assembly/snap_tolerance) for a negative or non-finite
/// tolerance, or one not below a quarter of the smallest bounding-box side.
SnapReport snap_to_tolerance(TriangleSoup& surface, double tolerance, double sharp_angle_deg,
                             const std::vector<char>& is_building_patch,
                             const ValidationOptions& validation,
                             ValidationResult* validated = nullptr);
/// The tolerance check of snap_to_tolerance alone.
void check_snap_tolerance(double tolerance, const BoundingBox& box);

/// Closes the open loops of `soup` with at most `max_edges` edges whose
/// points lie in one plane (within 1e-6 of the bounding-box diagonal), by
/// triangulating the loop in that plane; the new faces take the patch of
/// the faces along the loop (the most common) and the orientation the
/// loop's faces imply. `where` names the surface in the reports. With
/// `height_field` (the domain without buildings: terrain seen from above), a
/// loop that is not planar or whose plane is ill-defined (a crack) is
/// triangulated as seen from above instead.
std::vector<HoleReport> close_planar_holes(TriangleSoup& soup, int max_edges,
                                           const std::string& where, std::size_t* faces_added,
                                           bool height_field = false);

/// Merges the points of `soup` closer than `tolerance` to each other (each
/// group onto one of its points, which keeps its coordinates), removes the
/// faces that become degenerate and the pairs of faces that end up on the
/// same three points (a crack's two rims). Returns the points merged. Used
/// on one building at a time (AssembleOptions::building_merge_tolerance).
std::size_t merge_close_points(TriangleSoup& soup, double tolerance);

/// Writes `surface` as OBJ in user coordinates (origin added back, shortest
/// round-trip decimals), one `g` per patch with faces, via a temporary file
/// renamed into place, so a failed write never leaves a half-written file.
/// Throws std::runtime_error naming the path on failure.
void write_domain_obj(const TriangleSoup& surface, const std::string& path,
                      const std::string& header_comment = "");

}  // namespace urbanvoro
