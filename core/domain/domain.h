#pragma once
// A validated PLC: closed, 2-manifold, without self-intersections, faces
// oriented so that normals point OUT of the fluid (thesis §4.1; issue 2).
// Only `validate()` makes one; every later stage may rely on these facts.
#include <cstdint>
#include <string>
#include <vector>

#include "core/domain/diagnostics.h"
#include "core/io/triangle_soup.h"

namespace urbanvoro {

struct PatchSummary {
  std::string name;
  std::size_t faces = 0;
  double area = 0;
};

/// One connected component of the surface (connected through manifold edges).
struct ShellSummary {
  std::size_t faces = 0;
  /// Signed volume after orientation: > 0 for the outer boundary of a fluid
  /// region, < 0 for a solid floating in the fluid (a building off the ground).
  double volume = 0;
  /// How many other shells enclose this one (0 outer boundary, 1 a building inside it, ...).
  int nesting_depth = 0;
  BoundingBox bbox;  // local coordinates
};

struct Domain {
  /// Cleaned surface (duplicates and, when allowed, degenerate faces removed),
  /// consistently oriented with outward normals (pointing out of the fluid).
  TriangleSoup surface;
  /// For each triangle of `surface`, the index of the triangle in the soup as
  /// read, so messages about refined geometry can still name file:line.
  std::vector<std::uint32_t> original_triangle;
  /// Connected components of the surface.
  std::vector<std::uint32_t> triangle_shell;
  std::size_t shell_count = 0;
  std::vector<ShellSummary> shells;   // indexed like triangle_shell
  std::vector<PatchSummary> patches;  // indexed like surface.patch_names
  BoundingBox bbox;                   // local coordinates
  double enclosed_volume = 0;         // > 0 (outward orientation)
  double area = 0;
};

struct ValidationOptions {
  /// Remove zero-area / needle triangles with a warning instead of failing.
  /// Removal never changes the geometry: only faces whose corners are
  /// collinear qualify — exactly, or up to rounding: area below
  /// `degenerate_relative_area` × (longest edge)², i.e. a height below
  /// 2e-14 of the longest edge. Small but well-shaped faces are left alone.
  bool repair_degenerate = true;
  double degenerate_relative_area = 1e-14;
  /// Faces to list per diagnostic.
  std::size_t max_locations = 10;
  /// Run the self-intersection test (the slowest check).
  bool check_self_intersections = true;
  /// Use all cores (TBB) for the self-intersection sweep.
  bool parallel = true;
};

struct ValidationResult {
  bool valid() const { return !diagnostics.has_errors(); }
  Domain domain;  // meaningful only when valid(); partially filled otherwise (counts, bbox)
  Diagnostics diagnostics;
};

/// Checks every row of issue 2's table and either returns a Domain or the
/// diagnostics that say what is wrong and where.
ValidationResult validate(TriangleSoup soup, const ValidationOptions& options = {});

}  // namespace urbanvoro
