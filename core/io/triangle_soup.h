#pragma once
// The walk a datum takes starts here: every reader produces a TriangleSoup
// (DESIGN.md, data flow). Nothing is validated yet; see domain/validate.h.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/vec3.h"

namespace urbanvoro {

/// Where a face came from, so that every later message can point at it.
/// `line` is 1-based for text formats; for binary STL `line` is 0 and
/// `byte_offset` gives the start of the 50-byte facet record.
struct SourceLocation {
  std::uint32_t file = 0;  // index into TriangleSoup::source_files
  std::uint32_t line = 0;
  std::uint64_t byte_offset = 0;
};

using Triangle = std::array<std::uint32_t, 3>;

/// Triangles grouped into named patches, as read from disk.
///
/// Coordinates are stored relative to `origin` (large national-grid
/// coordinates such as x ≈ 85 000, y ≈ 446 000 lose precision in the
/// geometry otherwise): a point's user coordinate is `points[i] + origin`.
/// Every writer adds `origin` back.
struct TriangleSoup {
  std::vector<Vec3> points;
  std::vector<Triangle> triangles;
  std::vector<std::uint32_t> triangle_patch;    // per triangle, index into patch_names
  std::vector<SourceLocation> triangle_source;  // per triangle
  std::vector<std::string> patch_names;
  std::vector<std::string> source_files;
  Vec3 origin{0, 0, 0};

  /// "file.obj:123" (or "file.stl@byte 684" for binary STL) for triangle `t`.
  std::string describe_source(std::size_t t) const;
  /// Index of patch `name`, appending it when new.
  std::uint32_t patch_index(const std::string& name);
  /// User coordinate of point `i` (origin added back).
  Vec3 user_point(std::size_t i) const { return points[i] + origin; }
  /// Removes the triangles for which `drop(index)` is true, keeping the
  /// per-triangle patch and source in step (the source only when it is
  /// complete); points are left as they are. Returns how many were removed.
  template <class Drop>
  std::size_t remove_triangles_if(Drop drop) {
    const bool have_source = triangle_source.size() == triangles.size();
    std::size_t k = 0;
    for (std::size_t f = 0; f < triangles.size(); ++f) {
      if (drop(f)) continue;
      triangles[k] = triangles[f];
      triangle_patch[k] = triangle_patch[f];
      if (have_source) triangle_source[k] = triangle_source[f];
      ++k;
    }
    const std::size_t removed = triangles.size() - k;
    triangles.resize(k);
    triangle_patch.resize(k);
    if (have_source) triangle_source.resize(k);
    return removed;
  }
};

}  // namespace urbanvoro
