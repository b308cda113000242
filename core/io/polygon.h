#pragma once
// Internal to core/io: triangulation of the polygons that OBJ and OFF files
// may contain (issue 2: fan for convex planar polygons, anything else is an
// error, since a guessed triangulation of a non-convex face could change the
// surface the user meant).
#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry/vec3.h"
#include "core/io/triangle_soup.h"

namespace urbanvoro::io_detail {

/// Appends the n - 2 triangles of the convex planar polygon `idx[0..n)`
/// (indices into `points`, n >= 3) to `out`, keeping its orientation, in
/// O(n). Vertices on a straight stretch of the boundary are kept (they may be
/// shared with a neighbour) and never become corners of a zero-area triangle.
/// Returns an empty string on success, otherwise why the polygon was refused.
std::string triangulate_convex_polygon(const std::vector<Vec3>& points, const std::uint32_t* idx,
                                       std::size_t n, std::vector<Triangle>& out);

}  // namespace urbanvoro::io_detail
