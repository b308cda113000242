#pragma once
// The volume the e2e tests compare a mesh's cells with: what the refined
// surface that `mesh` wrote encloses.
#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "core/export/surface_writers.h"
#include "core/io/read.h"

namespace urbanvoro::e2e {

/// The volume that OUT/refined_surface.obj encloses, in the user's
/// coordinates (as the polyMesh points are).
inline double refined_surface_volume(const std::filesystem::path& out) {
  ReadOptions raw;
  raw.local_origin = false;
  const TriangleSoup refined = read_surface({out / "refined_surface.obj"}, raw);
  const std::vector<std::array<std::uint32_t, 3>> tris(refined.triangles.begin(),
                                                       refined.triangles.end());
  return enclosed_volume(refined.points, tris);
}

}  // namespace urbanvoro::e2e
