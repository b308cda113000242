#pragma once
// The two geometric tests of validation that need exact predicates
// (issue 2, "Validating a PLC"): face-pair intersections and shell nesting.
// CGAL stays inside self_intersections.cpp and shell_nesting.cpp; this header
// is CGAL-free so validate.cpp compiles quickly.
#include <cstdint>
#include <utility>
#include <vector>

#include "core/geometry/vec3.h"
#include "core/io/triangle_soup.h"

namespace urbanvoro::detail {

struct IntersectingPair {
  std::uint32_t first = 0, second = 0;  // first < second
  bool coplanar_overlap = false;        // the two faces overlap in a common plane
};

/// Pairs of triangles that intersect in more than a shared vertex or a shared
/// edge (the definition of CGAL PMP's self_intersections), on an index soup
/// that may be non-manifold. Triangles with repeated indices or exactly
/// collinear corners are skipped (validation reports them separately); pairs
/// made of the same three vertices (coincident faces) are skipped as well.
/// Runs the box-intersection sweep in parallel with TBB when `parallel`.
/// `float_certificates` = false skips the float fast path and decides every
/// pair with exact predicates (the tests compare both).
std::vector<IntersectingPair> find_intersecting_pairs(const std::vector<Vec3>& points,
                                                      const std::vector<Triangle>& triangles,
                                                      bool parallel = true,
                                                      bool float_certificates = true);

/// For each shell (closed, 2-manifold, not intersecting any other shell), how
/// many other shells enclose it: 0 for the outer boundary of a fluid region,
/// 1 for a building floating inside it, and so on. `triangle_shell[t]` gives
/// the shell of triangle t.
std::vector<int> shell_nesting_depth(const std::vector<Vec3>& points,
                                     const std::vector<Triangle>& triangles,
                                     const std::vector<std::uint32_t>& triangle_shell,
                                     std::size_t shell_count);

/// Exact test: are the three points collinear (a zero-area triangle)?
bool exactly_collinear(const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace urbanvoro::detail
