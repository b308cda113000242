#pragma once
// Interior Voronoi sites (thesis §4.3): random scattering (§4.3.1), graded
// density falling off away from the surface (§4.3.2), and a structured
// lattice joined to the surface cells by a graded transition (§4.3.3, the
// default for urban cases).
#include <cstdint>
#include <functional>
#include <vector>

#include "core/config/case_config.h"
#include "core/seeds/sites.h"

namespace urbanvoro {

struct InteriorStats {
  std::size_t candidates = 0;
  std::size_t rejected_outside_domain = 0;
  std::size_t rejected_in_sphere = 0;  // inside a surface sphere (would break conformity)
  std::size_t rejected_too_close = 0;  // closer than a fraction of the local spacing to a site
  std::size_t transition_sites = 0;    // graded sites (all of them for random/graded)
  std::size_t lattice_sites = 0;
  double surface_spacing_min = 0;  // smallest h_v (mean incident edge length)
  double far_spacing = 0;          // lattice spacing / largest cell size used
  double gradient = 0;             // Lipschitz slope of the sizing field
};

/// Tunables beyond the case file, with the values the tests and the CLI use.
struct InteriorTuning {
  /// An interior site must lie this far outside every sphere, relative to
  /// its radius: |x − p_v| ≥ (1 + margin)·r_v.
  double sphere_margin = 0.05;
  /// Sites keep at least this fraction of the local spacing apart.
  double min_spacing_fraction = 0.7;
  /// Refuse to make more sites than this (absurd parameters).
  std::size_t max_sites = 20'000'000;
};

/// Interior sites for `surface` (closed, outward normals; `radius` per
/// vertex) that lie strictly inside the domain, strictly outside every
/// sphere, and not closer than a fraction of the local spacing to each other
/// or to the seeds. Sizes grow from the surface spacing h_v with slope
/// (growth − 1) up to the far-field spacing (`params.spacing`, 0 = automatic),
/// so neighbouring cell volumes change gradually. Deterministic for a given
/// `random_seed` (one std::mt19937_64, single-threaded).
/// Throws CaseError for absurd parameters, InputError-free otherwise.
std::vector<Vec3> sample_interior(const RefinedSurface& surface, const std::vector<SeedPair>& seeds,
                                  const InteriorParams& params, std::uint64_t random_seed,
                                  const InteriorTuning& tuning = {}, InteriorStats* stats = nullptr,
                                  const std::function<void(double)>& progress = {});

}  // namespace urbanvoro
