#pragma once
// Surface seeds: the two intersection points of a triangle's sphere triplet
// (thesis §3.2.3 "Surface seeds", appendix A). The refinement (core/refine)
// makes every triangle's triplet meet in two points that no fourth sphere
// covers; these functions compute those points for it and for the Voronoi stage.
#include <cstdint>
#include <vector>

#include "core/geometry/vec3.h"
#include "core/seeds/sites.h"

namespace urbanvoro {

/// Power centre of three weighted points (p_k, r_k²) in their plane and its
/// power π = |c − p_k|² − r_k² (equal for k = 0, 1, 2). The three spheres meet
/// in two points exactly when π < 0; they are c ± √(−π)·n.
struct TripletIntersection {
  bool valid = false;  // false: (near-)collinear centres or non-finite input
  Vec3 center;         // power centre
  double power = 0;    // π
  Vec3 normal;         // unit normal of (p0, p1, p2) by the right-hand rule
  /// √(−π) when π < 0, else 0: half the distance between the two points.
  double half_gap() const { return power < 0 ? std::sqrt(-power) : 0.0; }
  /// The two points exist (π < 0).
  bool meets() const { return valid && power < 0; }
};

/// Conditioned computation: everything relative to p0, the 2×2 system in the
/// plane solved in closed form with the cross product (c' = (A·(b×n) +
/// B·(n×a)) / 2|n|², a = p1 − p0, b = p2 − p0, n = a×b); the power is
/// averaged over the three vertices to reduce cancellation.
TripletIntersection intersect_triplet(const Vec3& p0, double r0, const Vec3& p1, double r1,
                                      const Vec3& p2, double r2);

/// Seed pair of an oriented triangle whose normal points out of the fluid:
/// `inside` = c − √(−π)·n (fluid side), `outside` = c + √(−π)·n. Returns false
/// (and leaves `seeds` untouched) when the triplet does not meet with
/// √(−π) ≥ `min_half_gap_relative` · min(r0, r1, r2).
bool triangle_seed_pair(const Vec3& p0, double r0, const Vec3& p1, double r1, const Vec3& p2,
                        double r2, SeedPair& seeds, double min_half_gap_relative = 1e-3);

/// Seed pairs of every triangle of `surface` whose triplet meets (in triangle
/// order; `SeedPair::triangle` names the triangle).
std::vector<SeedPair> compute_seed_pairs(const RefinedSurface& surface,
                                         double min_half_gap_relative = 1e-3);

}  // namespace urbanvoro
