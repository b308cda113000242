#pragma once
// Cross-sections of a polyhedral mesh (issue 6, "Voronoi cross-sections"):
// the polygon each cell leaves on a plane. Used by the GUI's slice layer and
// usable by any tool that wants to look inside a mesh without a renderer.
#include <atomic>
#include <cstdint>
#include <vector>

#include "core/geometry/vec3.h"
#include "core/voronoi/polymesh.h"

namespace urbanvoro {

/// The plane dot(normal, x) = offset, in the mesh's (local) coordinates.
/// `normal` need not be unit length; it must not be zero.
struct SlicePlane {
  Vec3 normal{0, 0, 1};
  double offset = 0;
  /// dot(normal, x) − offset, scaled to a distance.
  double signed_distance(const Vec3& x) const { return (dot(normal, x) - offset) / length(normal); }
};

/// Cut polygons, one per loop in which the plane crosses a cell (one per
/// intersected cell for convex cells such as Voronoi cells), stored flat.
/// Each polygon winds counter-clockwise seen from the side `normal` points to.
struct MeshSlice {
  std::vector<std::uint32_t> cell;        // per polygon: the cell it cuts
  std::vector<std::uint32_t> offsets{0};  // polygon i is points[offsets[i] .. offsets[i+1])
  std::vector<Vec3> points;
  std::size_t size() const { return cell.size(); }
  /// Area of polygon i (Newell's formula; exact for planar polygons).
  double area(std::size_t i) const;
};

/// Cuts every cell of `mesh` by `plane`. A point exactly on the plane counts
/// as being on its positive side (symbolic perturbation), so a plane along
/// faces (an axis plane through a lattice) cuts each such face once, for the
/// cell below it, and each cut edge is cut once, shared by the faces around
/// it. Cells that only touch the plane in a vertex or an edge give no polygon
/// (zero area), nor do loops that cannot be closed (open cells). O(face points).
MeshSlice slice_mesh(const PolyMesh& mesh, const SlicePlane& plane);

/// slice_mesh for a plane that moves (the GUI drags it every frame): a
/// bounding-volume hierarchy over the faces' boxes, built once per mesh in
/// O(faces log faces) (one sort along a Morton curve), lets each slice visit only the faces whose
/// box the plane crosses — about faces^(2/3) for a plane through a volume mesh instead of all of
/// them. The mesh must outlive the index and not change.
class SliceIndex {
 public:
  explicit SliceIndex(const PolyMesh& mesh);
  /// Exactly slice_mesh(mesh, plane): the same polygons in the same order.
  MeshSlice slice(const SlicePlane& plane) const;
  /// Faces the last slice() examined (for benchmarks and tests). slice() is
  /// const and may run on several threads at once (the GUI slices on a worker).
  std::size_t last_candidates() const { return last_candidates_.load(std::memory_order_relaxed); }

 private:
  static constexpr std::uint32_t kNoChild = ~0u;
  struct Node {
    BoundingBox box;
    std::uint32_t begin = 0, end = 0;  // faces_[begin, end) below this node
    std::uint32_t left = kNoChild;     // children left, left + 1
    bool leaf() const { return left == kNoChild; }
  };
  const PolyMesh* mesh_;
  std::vector<Node> nodes_;  // leaves first, the root last
  std::uint32_t root_ = 0;
  std::vector<std::uint32_t> faces_;  // face ids, grouped by node
  mutable std::atomic<std::size_t> last_candidates_{0};
};

}  // namespace urbanvoro
