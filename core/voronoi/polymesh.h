#pragma once
// The Voronoi stage's result in OpenFOAM's polyMesh shape (thesis §2.3.1):
// faces as point loops, owner/neighbour per face, internal faces first in
// upper-triangular order, boundary faces grouped per patch.
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/vec3.h"

namespace urbanvoro {

struct PolyMeshPatch {
  std::string name;       // OpenFOAM patch name (the input group, unless renamed)
  std::string type;       // "wall", "patch", ...
  std::size_t start = 0;  // first face of the patch
  std::size_t size = 0;   // number of faces
};

struct PolyMesh {
  std::vector<Vec3> points;  // local coordinates; add `origin` to write user coordinates
  /// Face f's point indices are face_points[face_offsets[f] .. face_offsets[f+1]).
  /// Internal faces are ordered so their normal points from owner to neighbour;
  /// boundary faces point out of the domain.
  std::vector<std::uint32_t> face_offsets{0};
  std::vector<std::uint32_t> face_points;
  std::vector<std::int32_t> owner;      // one per face
  std::vector<std::int32_t> neighbour;  // one per internal face (owner < neighbour)
  std::vector<PolyMeshPatch> patches;   // boundary faces follow the internal ones, patch by patch
  std::size_t cell_count = 0;
  std::vector<Vec3> cell_site;  // the Voronoi site of each cell
  Vec3 origin{0, 0, 0};

  std::size_t face_count() const { return owner.size(); }
  std::size_t internal_face_count() const { return neighbour.size(); }
  std::size_t face_size(std::size_t f) const { return face_offsets[f + 1] - face_offsets[f]; }
};

}  // namespace urbanvoro
