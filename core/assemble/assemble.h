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
  ValidationOptions validation;
};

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
  std::size_t passes = 0;          // assembly passes (one more per round of skipped buildings)
  bool volume_before_defined = false;
  double volume_before = 0;  // fluid volume of the input, when it is valid as read
  double volume_after = 0;   // fluid volume of the result (valid only)
  std::vector<BuildingProblem> problems;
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

/// Writes `surface` as OBJ in user coordinates (origin added back, shortest
/// round-trip decimals), one `g` per patch with faces, via a temporary file
/// renamed into place, so a failed write never leaves a half-written file.
/// Throws std::runtime_error naming the path on failure.
void write_domain_obj(const TriangleSoup& surface, const std::string& path,
                      const std::string& header_comment = "");

}  // namespace urbanvoro
