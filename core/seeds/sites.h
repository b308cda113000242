#pragma once
// The hand-over between refinement (thesis §4.2) and the Voronoi stage
// (§5.1.3): the refined surface, its spheres, the seed pairs and the
// interior sites. Plain data, no CGAL, so every layer can include it.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/vec3.h"

namespace urbanvoro {

/// The refined triangulation whose triangles become the mesh's boundary faces.
/// Orientation: normals point out of the fluid (as in Domain).
struct RefinedSurface {
  std::vector<Vec3> vertices;  // local coordinates
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::vector<std::uint32_t> triangle_patch;  // index into patch_names
  std::vector<std::string> patch_names;
  std::vector<double> radius;  // sphere radius per vertex
  Vec3 origin{0, 0, 0};        // add to get user coordinates
};

/// The two intersection points of a triangle's sphere triplet (appendix A).
/// `inside` lies in the fluid (against the outward normal), `outside` beyond
/// the surface. Both are at equal distance from the triangle's three vertices
/// (they lie on all three spheres).
struct SeedPair {
  Vec3 inside;
  Vec3 outside;
  std::uint32_t triangle = 0;  // index into RefinedSurface::triangles
};

/// All Voronoi sites: surface seed pairs first (2*i = inside, 2*i+1 =
/// outside of seed pair i), then interior sites (all inside the fluid).
struct Sites {
  std::vector<SeedPair> seed_pairs;
  std::vector<Vec3> interior;
  /// Empty, or one per interior site: the surface vertex on whose sphere the
  /// site lies by construction (a vertex site, see sample_interior), -1 for
  /// the others. The Voronoi stage snaps circumcentres by it (rule a).
  std::vector<std::int32_t> interior_vertex;
};

}  // namespace urbanvoro
