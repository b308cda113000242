#include "core/voronoi/interior_grading.h"

#include <algorithm>
#include <cmath>

namespace urbanvoro {

std::vector<double> matched_seed_spacing(const std::vector<double>& cell_volume,
                                         const std::vector<double>& spacing, double volume_per_h3,
                                         double min_fraction) {
  std::vector<double> h(spacing);
  if (!(volume_per_h3 > 0)) return h;
  for (std::size_t t = 0; t < h.size() && t < cell_volume.size(); ++t) {
    const double v = cell_volume[t];
    if (!(v > 0) || !(spacing[t] > 0)) continue;
    h[t] = std::clamp(std::cbrt(v / volume_per_h3), min_fraction * spacing[t], spacing[t]);
  }
  return h;
}

void grade_interior_sites(const RefinedSurface& surface, Sites& sites, const InteriorParams& params,
                          std::uint64_t random_seed, const VoronoiOptions& voronoi,
                          const InteriorGradingOptions& options, InteriorGradingStats* stats_out,
                          const ProgressCallback& progress) {
  InteriorGradingStats st;
  st.sites_before = st.sites_after = sites.interior.size();
  const int steps = (options.match_surface_cells ? 1 : 0) + std::max(0, options.lloyd_iterations);
  if (params.method == InteriorMethod::random || steps == 0 || sites.seed_pairs.empty()) {
    if (stats_out) *stats_out = st;
    return;
  }
  int step = 0;
  auto build = [&]() {
    const int at = step++;
    ++st.voronoi_builds;
    return build_voronoi(surface, sites, voronoi, nullptr, [&](double f) {
      if (progress) progress((at + f) / double(steps));
    });
  };
  const std::size_t ns = sites.seed_pairs.size();
  // Which interior sites Lloyd may move: the sampled transition sites only.
  std::size_t movable_begin = 0, movable_end = sites.interior.size();
  try {
    if (options.match_surface_cells) {
      const PolyMesh mesh = build();
      const std::vector<double> volume = compute_geometry(mesh).cell_volume;
      InteriorTuning tuning;
      tuning.sphere_margin = options.sphere_margin;
      tuning.seed_spacing =
          matched_seed_spacing(volume, seed_surface_spacing(surface, sites.seed_pairs),
                               options.interior_volume_per_h3, options.min_fraction);
      InteriorStats ist;
      sites.interior = sample_interior(surface, sites.seed_pairs, params, random_seed, tuning, &ist,
                                       {}, &sites.interior_vertex);
      movable_begin = ist.vertex_sites;
      movable_end = sites.interior.size() - ist.lattice_sites;
    } else if (params.method == InteriorMethod::lattice) {
      // Without the resampling the lattice sites cannot be told apart here.
      movable_end = movable_begin;
    }
    for (int it = 0; it < options.lloyd_iterations && movable_begin < movable_end; ++it) {
      const PolyMesh mesh = build();
      const MeshGeometry g = compute_geometry(mesh);
      std::vector<Vec3> centre(movable_end - movable_begin);
      for (std::size_t i = movable_begin; i < movable_end; ++i)
        centre[i - movable_begin] = g.cell_centre[ns + i];
      const std::vector<std::uint8_t> free =
          outside_spheres(surface, centre, options.sphere_margin);
      // Sites whose cells touch a surface cell stay: they close the surface
      // cells' deep ends, and moving them doubled the skewed faces the
      // skewness repair has to fix (plc/oblong: 93 → 196, one left at 4.6).
      std::vector<std::uint8_t> touches(mesh.cell_count, 0);
      for (std::size_t f = 0; f < mesh.internal_face_count(); ++f) {
        const auto a = static_cast<std::size_t>(mesh.owner[f]),
                   b = static_cast<std::size_t>(mesh.neighbour[f]);
        if (a < ns) touches[b] = 1;
        if (b < ns) touches[a] = 1;
      }
      for (std::size_t i = movable_begin; i < movable_end; ++i) {
        if (!sites.interior_vertex.empty() && sites.interior_vertex[i] >= 0) continue;
        if (touches[ns + i]) continue;
        if (!free[i - movable_begin]) {
          ++st.lloyd_blocked;
          continue;
        }
        sites.interior[i] = centre[i - movable_begin];
        ++st.lloyd_moves;
      }
    }
  } catch (const VoronoiError&) {
    st.skipped = true;
  }
  st.sites_after = sites.interior.size();
  if (progress) progress(1.0);
  if (stats_out) *stats_out = st;
}

}  // namespace urbanvoro
