#pragma once
// The surface refinement engine (thesis §4.2, issue 3): refines the input
// triangulation and sizes a sphere on every vertex until every triangle's
// three spheres meet in two points (the seed pair) that no other sphere
// covers. Then every surface vertex is a Voronoi vertex and every triangle is
// the Voronoi face between its seed pair, so the Voronoi mesh's boundary is
// the refined surface (no clipping).
//
// One `step()` is one iteration: radii (C1–C4, §4.2.1) → power flips (the
// regular triangulation per smooth region) → seeds and the shrinking fixed
// point (§4.2.2) → evaluation → splitting (§4.2.3) of what still fails.
//
// Choices, by measurement (issue 3):
// - Splitting (§4.2.3) inserts a vertex at the power centre of each failing
//   triangle's weighted vertices (Delaunay refinement on the regular
//   triangulation, issue 3), with Ruppert's encroachment rule (a new vertex
//   inside a protected edge's diametral ball, or beyond a protected edge,
//   splits that edge instead), and power flips restore the regular
//   triangulation. Longest-edge bisection remains the fallback where the
//   insertion is not meaningful (degenerate triangle, a curved region that
//   is not flat at the triangle's scale). Without the encroachment rule the
//   box domain with a building cascaded at its vertical edges; with
//   bisection only, part.off kept needle fans around a vertex at every scale
//   and stalled at the radius floor, and joint, u, oblong did not converge
//   (details in refiner.cpp, split()).
// - Smoothing (§4.2.4, core/refine/smoothing.h) exists but is OFF by default
//   (RefineLimits::smoothing_iterations = 0). With N > 0, N Gauss–Seidel
//   passes run at the start of every iteration, before the radii: face
//   vertices move to their 1-ring's centroid (flat regions in the plane,
//   curved ones tangentially and projected back onto the input triangles of
//   their region), vertices on protected edges slide along their input edge,
//   input vertices never move; a move is kept only when finite, on the
//   surface, not flipping or lowering the ring's smallest angle, not
//   encroaching a protected edge, not closer to a non-co-smooth surface and
//   not α-deep in a neighbour's sphere (§6.1). A run with smoothing that stops
//   unconverged starts over from the input without it (retry_without_smoothing),
//   so a case that converges without smoothing converges with it, within
//   twice the iteration limit. Measured (2 passes against none, 13 cases:
//   plc/ but fandisk, city4cfd/, samples; refine_smoothing_test
//   DISABLED_Measure and `urbanvoro mesh` report.json): every case converges;
//   the mean smallest triangle angle rises on 11 (by up to 3.7°: joint 39.6 →
//   43.3°); surfaces get up to 21 % fewer triangles (oblong 12 198 → 9 652)
//   and meshes up to 27 % fewer cells (oblong 24 026 → 17 661); the max
//   non-orthogonality falls on 9 (box_building_water 62.3 → 47.2°) but rises
//   on 3 (sphere966 40.2 → 51.6°) — and the max skewness exceeds checkMesh's
//   limit of 4 on cube.off (4.01) and part.off (4.08), where no case does
//   without smoothing (≤ 3.99). Variants (no edge sliding; only vertices
//   away from features) moved the skewness failures to oblong, joint,
//   single_building instead of removing them, so the default stays off.
//   u.off: smoothing stalls (C2-limited spheres next to an input sliver by a
//   sharp edge), the restart converges as before (73 iterations, not 36).
//   fandisk.off was measured before its co-smoothness fix (below) and then
//   converged neither way; smoothing was not re-measured on it since.
// - Co-smoothness (§3.2.3 C1/C2) is "on a common smooth region", except in
//   regions that wrap around a crease fading out inside them (fandisk):
//   there it is local, what a walk from the vertex reaches inside its sphere
//   without crossing a protected edge (refiner.cpp, local_c1()). Without it
//   fandisk stalled next to input vertex 112 (two protected edges at 19°).
// - C3 is ranked at acute features (a dihedral or a corner angle below 55°):
//   there a protected sphere takes its lower-ranked neighbours' cones with
//   slope 0.9 instead of L, VoroCrust's corners → edges → facets order
//   (§3.2.3). With the symmetric envelope a 45° building edge stalled (C2
//   holds face spheres to y·sin(θ/2), and C3 held the edge spheres to what
//   those allow), and so did a 5° Water corner; fandisk's 19° corner
//   converged with radii down to 3.4e-6 of the diagonal (now 6.9e-4).
//   There, too, the bisection of an unprotected edge whose midpoint lies in
//   the (1 − α) core of an acute corner or edge sphere is deferred to a pass
//   with nothing else to split (C4 would halve that sphere; building_19deg
//   cascaded along its edge that way). Elsewhere nothing changes
//   (refiner.cpp, compute_radii and split).
// - Faithfulness to the input surface (§4.2.3): a flip keeps both new
//   triangles within the patch's sharp angle of the input triangles' normals
//   at every corner (or makes them more faithful than before), a split keeps
//   its new triangles within twice that and never folds one over; that check
//   replaces the flatness test of the power-centre insertion, which failed at
//   every scale across a crease inside a smooth region. Without them
//   refinement cascaded on Delft LoD1.2's stepped wall of 3 cm facets (the
//   splits folded the refined surface over itself; refine_curved_test,
//   figures in refiner.cpp, flip_keeps_surface). Elsewhere (iterations /
//   triangles at default sizing, one thread, before → after): unchanged on
//   cross, cube, cube-meshed and the three city4cfd/ domains; fandisk
//   20 / 13 558 → 13 / 13 502, joint 16 / 7 608 → 17 / 7 650, oblong
//   15 / 12 198 → 15 / 12 016, part 16 / 4 624 → 20 / 4 786, sphere966
//   9 / 3 802 → 9 / 3 754, u 36 / 5 234 → 58 / 5 354. Measured and not kept:
//   bisecting along Rivara's longest-edge propagation path (everywhere:
//   single_building's Voronoi mesh got a face of skewness 4.45, checkMesh's
//   limit is 4; on curved regions only: joint.off's got 4.09).
// - A bisection refused for faithfulness is retried across the strip of
//   needles it belongs to (the long edges of all its needles bisected in one
//   step, checked before anything changes): Delft LoD1.2's rounded step at
//   (49.72, −57.75, 4.84) stagnated on a fan of 0.4 m needles across it with
//   112 + 2 uncovered triangles, and the stepped-wall reproduction did with
//   tie-break seeds 3, 4, 6 (refiner.cpp, split; refine_curved_test). On
//   plc/, city4cfd/ and the samples it never fires (identical results).
// - Radii get a deterministic relative perturbation < 1e-4 so co-circular
//   grids do not produce seeds exactly on a fourth sphere (see compute_radii).
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/config/case_config.h"
#include "core/domain/domain.h"
#include "core/seeds/sites.h"

namespace urbanvoro {

/// Which condition set a sphere's radius (thesis §3.2.3, §4.2.1, §4.2.2).
enum class LimitingCondition : std::uint8_t {
  sizing,  // the patch's size parameter (from max_triangle_area)
  C1,      // must not cover a surface point that is not co-smooth
  C2,      // must not overlap a sphere that is not co-smooth
  C3,      // L-Lipschitz envelope of the neighbouring radii
  C4,      // must not deeply cover another vertex
  shrunk,  // reduced by the shrinking fixed point (a seed was covered)
  floor,   // would have to shrink below the radius floor: non-converging
};
const char* to_string(LimitingCondition c);

struct IterationReport {
  int iteration = 0;
  std::size_t vertices = 0;
  std::size_t triangles = 0;
  std::size_t uncovered_triangles = 0;   // triplet does not meet in two points (A)
  std::size_t covered_seeds = 0;         // seeds inside a fourth sphere after shrinking (B)
  std::size_t oversized_triangles = 0;   // area above the patch limit
  std::size_t open_protected_edges = 0;  // protected edges whose end spheres do not overlap
  std::size_t split_triangles = 0, split_edges = 0, flips = 0, shrunk_spheres = 0;
  int shrink_rounds = 0;
  std::size_t smoothed_vertices = 0;  // vertex moves of the smoothing passes (§4.2.4)
  // The run with smoothing stopped unconverged here; refinement starts over
  // from the input without smoothing (refiner.cpp, retry_without_smoothing).
  bool restarted_without_smoothing = false;
  double min_radius = 0, median_radius = 0;
  double seconds_smooth = 0;
  double seconds_radii = 0, seconds_flips = 0, seconds_shrink = 0, seconds_split = 0, seconds = 0;
  bool converged = false;
};

/// A connected set of triangles without a valid seed pair when refinement stops.
struct NonConvergingRegion {
  std::size_t triangles = 0;
  Vec3 center;              // area-weighted, local coordinates
  std::uint32_t patch = 0;  // patch of the first triangle (index into patch_names)
  LimitingCondition condition = LimitingCondition::sizing;  // most frequent at its vertices
};

/// Immutable, self-contained state of one iteration (what the GUI draws).
struct RefinementSnapshot {
  IterationReport report;
  RefinedSurface surface;                    // vertices, triangles, patches, radii
  std::vector<LimitingCondition> condition;  // per vertex
  std::vector<std::pair<std::uint32_t, std::uint32_t>> protected_edges;
  std::vector<std::uint32_t> protected_vertices;   // corners (§4.1.1)
  std::vector<SeedPair> seed_pairs;                // valid triangles only
  std::vector<std::uint32_t> uncovered_triangles;  // no valid seed pair (fails A or B)
  std::vector<NonConvergingRegion> non_converging;
  bool converged = false;
};

namespace refine {
class RefinerState;
}

class Refiner {
 public:
  /// The domain must be valid (closed, 2-manifold, outward normals).
  /// Throws CaseError for absurd parameters (L outside [0,1), α outside (0,1), negative areas).
  Refiner(const Domain& domain, const CaseConfig& config);
  ~Refiner();
  Refiner(const Refiner&) = delete;
  Refiner& operator=(const Refiner&) = delete;

  /// One iteration. After convergence (or termination) it only re-reports.
  /// `cancel` (may be null) is polled inside the iteration's long loops; when
  /// it turns true the step throws Cancelled and the refiner is back at the
  /// state of the previous completed iteration (surface, snapshot, history,
  /// counters), so a later step() redoes the cancelled one exactly.
  IterationReport step(const std::atomic<bool>* cancel = nullptr);
  /// Steps until converged, stopped (limits, stagnation) or cancelled (then throws Cancelled).
  /// A cancel interrupts the iteration in progress too; the refiner is then
  /// finished (stop_reason "cancelled"), its snapshot the last completed iteration.
  void run(int max_iterations = -1, const std::atomic<bool>* cancel = nullptr,
           const std::function<void(const IterationReport&)>& progress = {});

  /// Thread-safe: another thread (the GUI) may call snapshot(), converged(),
  /// refined_surface() and seed_pairs() while step() runs. The other
  /// accessors (history, finished, stop_reason) belong to the stepping thread.
  std::shared_ptr<const RefinementSnapshot> snapshot() const;
  bool converged() const;
  /// True when refinement stopped: converged, iteration limit or stagnation.
  bool finished() const;
  /// Why it stopped ("converged", "iteration limit", "stagnation", "" while running).
  std::string stop_reason() const;
  const std::vector<IterationReport>& history() const;

  /// The last evaluated surface (consistent with seed_pairs()).
  RefinedSurface refined_surface() const;
  std::vector<SeedPair> seed_pairs() const;

  /// Protected features of the INPUT surface (thesis §4.1.1), known from
  /// construction on: edges that are sharp for either patch's threshold or
  /// separate two patches, and protected vertices (corners).
  struct InputFeatures {
    std::size_t protected_edges = 0;
    std::size_t corners = 0;
    std::size_t smooth_regions = 0;
  };
  InputFeatures input_features() const;

  /// Automatic max_triangle_area (PatchParams::max_triangle_area == 0):
  /// the area of an equilateral triangle with edge bbox-diagonal / 25.
  static double automatic_max_triangle_area(const Domain& domain);

 private:
  std::unique_ptr<refine::RefinerState> state_;
};

}  // namespace urbanvoro
