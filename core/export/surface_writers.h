#pragma once
// What refinement produced, for a user to inspect (issue 3, `--stop-after
// refine`; issue 4, "Export"): the refined surface as OBJ with one group per
// patch, and its spheres, seed pairs and all Voronoi sites as CSV. All in user
// coordinates (origin added back); numbers read back to the same doubles.
#include <filesystem>
#include <string>
#include <vector>

#include "core/seeds/sites.h"

namespace urbanvoro {

/// `v x y z` lines, then per patch `g NAME` and its triangles (`f a b c`,
/// 1-based, outward orientation kept).
void write_surface_obj(const RefinedSurface& surface, const std::filesystem::path& file);

/// `x,y,z,radius,limiting_condition` per surface vertex. `limiting_condition`
/// (which condition set each radius, e.g. "C1", "lipschitz") may be empty.
void write_spheres_csv(const RefinedSurface& surface,
                       const std::vector<std::string>& limiting_condition,
                       const std::filesystem::path& file);

/// `triangle,patch,inside_x,inside_y,inside_z,outside_x,outside_y,outside_z`.
void write_seed_pairs_csv(const RefinedSurface& surface, const std::vector<SeedPair>& seed_pairs,
                          const std::filesystem::path& file);

/// Every Voronoi site: `x,y,z,kind,triangle,patch` with kind inside/outside
/// (surface seeds, with their triangle and patch) or interior (triangle -1,
/// empty patch).
void write_sites_csv(const RefinedSurface& surface, const Sites& sites,
                     const std::filesystem::path& file);

/// Volume enclosed by a closed, outward-oriented triangulation (divergence
/// theorem, about its first vertex to avoid cancellation).
double enclosed_volume(const std::vector<Vec3>& vertices,
                       const std::vector<std::array<std::uint32_t, 3>>& triangles);

}  // namespace urbanvoro
