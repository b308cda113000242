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

struct SubtractResult {
  bool ok = false;
  std::string error;  // why not, when !ok
  PatchedMesh mesh;   // the fluid region: domain minus the union of the solids
  /// Solids that could not be united with the others (corefinement refused
  /// them: non-manifold output or a self-intersection); left out of `mesh`.
  std::vector<std::size_t> failed_solids;
  std::size_t clusters = 0;  // groups of solids whose boxes overlap, united together
  /// Groups whose union could not be subtracted from the domain; their
  /// solids (failed_subtraction) are left out of `mesh`.
  std::size_t failed_clusters = 0;
  std::vector<std::size_t> failed_subtraction;
};

/// domain − (solid_0 ∪ solid_1 ∪ …) with CGAL PMP corefinement (Epeck):
/// solids whose bounding boxes overlap are united first, then every union is
/// subtracted from the domain. Every output face keeps the patch of the
/// input face it lies in; output points are the exact results rounded to
/// double (input points are reproduced exactly).
SubtractResult subtract_solids(const PatchedMesh& domain, const std::vector<PatchedMesh>& solids);

}  // namespace urbanvoro::detail
