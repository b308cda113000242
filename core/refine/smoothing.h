#pragma once
// Surface smoothing (thesis §4.2.4, issue 3): moves the refined surface's
// vertices towards the weighted centroid of their 1-ring so the triangles get
// better shapes, without ever leaving the input surface.
//
// - Face vertices (inside a smooth region) move to the area-weighted centroid
//   of their 1-ring (Lloyd / centroidal smoothing, §2.6). On a flat region the
//   centroid of coplanar points is already in the plane (§4.2.4 "Flat
//   boundaries"); on a curved one only its tangential part is kept (the normal
//   part is the shrinkage §2.6 warns of) and the point is projected back onto
//   the input triangles of the same smooth region (closest point, AABB tree),
//   in place of §4.2.4's mean-curvature solve whose prototype returned
//   infinite coordinates (§5.2.1).
// - Vertices on a protected edge slide along their input edge only, to the
//   midpoint of their two neighbours on the edge chain (the 1-D centroid);
//   input vertices (corners among them) never move.
// - A move is kept only when it is finite, lands on the region (projection
//   distance small against the move), keeps every ring triangle's orientation
//   and does not lower the ring's smallest angle ("smart" Laplacian): the
//   surface's minimum angle can only grow under smoothing, so no triangle
//   degenerates or flips. Two more guards keep the refiner's invariants:
//   Ruppert's encroachment rule (no vertex newly inside a protected edge's
//   diametral ball, as for insertions, refiner.cpp split()) and C1 (a face
//   vertex within its sphere's reach of a surface that is not co-smooth may
//   not move closer to it, which would shrink its sphere).
// - Overlap-aware (§6.1): the thesis' failure was centroids drifting into
//   deeply covered regions, forcing spheres to shrink towards zero (§5.2.1).
//   A move that would bring the vertex α-deeply inside a neighbour's sphere
//   (|x − p_j| < (1 − α)·r_j with the radii of the previous iteration, the C4
//   definition used by the refiner) is rejected, so smoothing does not make
//   C4 cut a ring neighbour's radius. Everything else (radii, flips, seeds)
//   is recomputed by the refinement iteration that follows, which repairs
//   what a move costs; the iteration limit, the stagnation test and the
//   restart without smoothing (refiner.cpp, retry_without_smoothing) bound
//   the loop.
// - Gauss–Seidel by colour classes of a greedy vertex colouring: vertices of
//   one class are not adjacent, so they move in parallel and each move is
//   validated against fixed neighbours; the result does not depend on the
//   thread count.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/geometry/vec3.h"

namespace urbanvoro::refine {

class TriangleTree;

/// The input PLC as the smoothing needs it (the refiner's InputPLC).
struct SmoothingPLC {
  const std::vector<Vec3>* points = nullptr;
  const std::vector<std::array<std::uint32_t, 3>>* triangles = nullptr;
  const std::vector<std::uint32_t>* region = nullptr;                // per input triangle
  const std::vector<std::array<std::uint32_t, 2>>* edges = nullptr;  // endpoints, a < b
  const TriangleTree* tree = nullptr;                                // over points/triangles
  std::uint32_t region_count = 0;
  double diagonal = 1;  // of the domain's bounding box
};

/// Where a refined vertex lives (the values of the refiner's Mesh::Kind).
enum SmoothingVertexKind : std::uint8_t { kInputVertex = 0, kEdgeVertex = 1, kFaceVertex = 2 };

/// The refined surface (the refiner's Mesh): connectivity is read, only
/// positions and edge parameters are written.
struct SmoothingSurface {
  std::vector<Vec3>* pos = nullptr;
  std::vector<double>* param = nullptr;              // edge vertex: parameter along its input edge
  const std::uint8_t* kind = nullptr;                // SmoothingVertexKind per vertex
  const std::vector<std::uint32_t>* host = nullptr;  // input edge or smooth region
  const std::vector<std::array<std::uint32_t, 3>>* tris = nullptr;
  const std::vector<std::uint32_t>* adj = nullptr;   // per half-edge t*3+e: the opposite one
  const std::vector<std::uint8_t>* prot = nullptr;   // per half-edge: protected
  const std::vector<std::uint32_t>* vtri = nullptr;  // per vertex: one incident triangle
  /// Radii of the previous iteration (indexed by vertex; vertices beyond its
  /// size have none yet). May be empty: then no overlap test.
  const std::vector<double>* radius = nullptr;
};

struct SmoothingParams {
  int sweeps = 0;                    // Gauss–Seidel sweeps (RefineLimits::smoothing_iterations)
  double deep_coverage_alpha = 0.1;  // α of C4 (§3.2.3), for the overlap test
};

struct SmoothingReport {
  std::size_t moved = 0;                 // accepted moves, all sweeps
  std::size_t rejected_non_finite = 0;   // target or projection not finite
  std::size_t rejected_off_surface = 0;  // projection far from the target (left the region)
  std::size_t rejected_shape = 0;        // would flip a triangle or lower the ring's min angle
  std::size_t rejected_coverage = 0;     // would be α-deeply covered by a neighbour (§6.1)
  std::size_t rejected_encroaching = 0;  // would enter a protected edge's diametral ball
  double max_move = 0;                   // longest accepted move
};

/// Smallest corner angle (radians) of triangle (a, b, c); 0 for a degenerate
/// or non-finite one.
double min_triangle_angle(const Vec3& a, const Vec3& b, const Vec3& c);

/// Area-weighted centroid of the fan (p, ring[k], ring[k+1 mod n]) (the
/// centroid of the 1-ring polygon, Lloyd's update on a surface). Falls back
/// to the plain average of the ring when the fan has no area (collinear or
/// coincident neighbours). Returns false, leaving `out` unchanged, when
/// neither is finite (overflowing coordinates) or the ring is empty.
bool ring_centroid(const Vec3& p, const Vec3* ring, std::size_t n, Vec3& out);

/// Whether moving the centre of the fan (p, ring[k], ring[k+1]) from p to q
/// keeps it valid: q finite, every fan triangle keeps its orientation
/// (normal · old normal > 0, not degenerate) and the smallest angle of the
/// fan does not decrease.
bool fan_move_keeps_shape(const Vec3& p, const Vec3& q, const Vec3* ring, std::size_t n);

class SurfaceSmoother {
 public:
  explicit SurfaceSmoother(const SmoothingPLC& plc);
  /// Runs params.sweeps sweeps over the surface (parallel in the calling TBB
  /// arena; the result does not depend on the thread count).
  SmoothingReport smooth(SmoothingSurface& s, const SmoothingParams& params) const;
  /// Whether smooth region r is planar (all its input vertices within
  /// 1e-12 × diagonal of one plane).
  bool region_is_flat(std::uint32_t r) const { return r < flat_.size() && flat_[r]; }

 private:
  SmoothingPLC plc_;
  std::vector<std::uint8_t> flat_;   // per region
  std::vector<Vec3> region_normal_;  // per region (flat ones: the plane's normal)
  std::vector<Vec3> region_origin_;  // per region: a point of the plane
};

}  // namespace urbanvoro::refine
