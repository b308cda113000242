#pragma once
// Distance from points (cell centroids) to the refined surface, for the
// "distance to the surface" cell array of mesh.vtu: grading away from the
// surface (thesis §4.3) is what a user checks with it.
#include <vector>

#include "core/seeds/sites.h"

namespace urbanvoro {

/// Euclidean distance from each point (local coordinates, like the
/// surface's vertices) to the nearest surface triangle (AABB tree).
std::vector<double> distance_to_surface(const RefinedSurface& surface,
                                        const std::vector<Vec3>& points);

}  // namespace urbanvoro
