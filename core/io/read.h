#pragma once
// Readers for the surface formats UrbanVoro accepts (issue 2, "Reading a PLC").
// All throw InputError (core/util/errors.h) naming file:line or byte offset.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/io/triangle_soup.h"

namespace urbanvoro {

/// Axis order for STL files written with y up (some tools do).
enum class StlAxes { z_up, y_up };

struct ReadOptions {
  /// Vertices of different files (City4CFD's output_separately) are merged
  /// when their coordinates are equal; with a tolerance > 0, when they lie
  /// within this distance (in input units).
  double merge_tolerance = 0.0;
  StlAxes stl_axes = StlAxes::z_up;
  /// Translate to a local origin on load (kept in TriangleSoup::origin).
  bool local_origin = true;
};

/// Reads one or several inputs (files of any supported format, or folders,
/// whose *.obj / *.stl / *.off files are read in name order) into one soup.
/// With several files, each OBJ group / STL solid / file becomes a patch: a
/// file without groups (City4CFD's output_separately writes one group per
/// file, which is kept) is named after its stem, and equal names in different
/// files share one patch. Vertices are merged across files (exactly, or
/// within merge_tolerance), then the soup moves to its local origin.
TriangleSoup read_surface(const std::vector<std::filesystem::path>& inputs,
                          const ReadOptions& options = {});

/// Format-specific parsers over text in memory (also what the fuzzers call).
/// `filename` is only used in messages and TriangleSoup::source_files.
TriangleSoup parse_obj(std::string_view text, const std::string& filename);
TriangleSoup parse_stl(std::string_view bytes, const std::string& filename,
                       StlAxes axes = StlAxes::z_up);
TriangleSoup parse_off(std::string_view text, const std::string& filename);

/// Merges vertices with equal coordinates (tolerance 0) or, with a tolerance
/// > 0, each vertex into the first earlier vertex within that distance (a hash
/// grid with cells of the tolerance's size; the result depends on vertex
/// order when clusters are larger than the tolerance). Vertices keep their
/// order of first occurrence; triangles are renumbered, none is removed.
/// Every parse_* already merges equal coordinates within its file.
void merge_vertices(TriangleSoup& soup, double tolerance = 0.0);

/// Moves the soup to a local origin (added to TriangleSoup::origin). Only
/// axes whose bounding box lies far from 0 compared with its size move (a
/// Dutch RD grid x ≈ 85 000 over a 300 m domain); there the origin is the
/// box centre rounded to an integer, kept within [0, 2·min] (or its mirror
/// for negative boxes) so that subtracting it, and adding it back, is exact
/// in double arithmetic: user_point() returns the coordinates as read.
void translate_to_local_origin(TriangleSoup& soup);

}  // namespace urbanvoro
