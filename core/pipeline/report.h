#pragma once
// OUTDIR/report.json (issue 4): what was read, how refinement went, what was
// built, how good it is, how long it took. The key names are fixed by the
// issue; keys are present even when a stage did not run (null then), so a
// script can tell "not run" from "zero".
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/config/case_config.h"
#include "core/domain/domain.h"
#include "core/geometry/vec3.h"
#include "core/quality/quality.h"
#include "core/voronoi/polymesh.h"

namespace urbanvoro {

struct ReportData {
  const CaseConfig* config = nullptr;
  std::string stopped_after;  // "mesh", "refine", "seeds"

  std::vector<std::string> input_files;
  std::size_t input_triangles = 0;
  std::map<std::string, std::size_t> input_patches;  // faces per patch, as read
  const Domain* domain = nullptr;                    // after validation

  struct Iteration {
    int iteration = 0;
    std::size_t triangles = 0, uncovered_triangles = 0, covered_seeds = 0;
    double seconds = 0;
  };
  struct Region {
    std::size_t triangles = 0;
    Vec3 center;  // user coordinates
    std::string patch, condition;
  };
  struct Refinement {
    bool ran = false;
    bool converged = false;
    std::string stop_reason;
    std::size_t surface_triangles = 0, uncovered_triangles = 0;
    double surface_volume = 0;  // enclosed by the refined surface
    std::vector<Iteration> history;
    std::vector<Region> non_converging;
  } refinement;

  std::optional<std::size_t> seeds_surface, seeds_interior;
  std::map<std::string, double> seeds_extra;  // interior sampling figures (InteriorStats)

  const PolyMesh* mesh = nullptr;
  /// Extra figures of the Voronoi stage (VoronoiStats), by name.
  std::map<std::string, double> voronoi_stats;
  /// The skewness repair per build (SkewnessRepairStats::history): internal
  /// faces above its target and the largest skewness.
  struct RepairRound {
    std::size_t faces_above_target = 0;
    double max_skewness = 0;
  };
  std::vector<RepairRound> skewness_repair_history;

  /// The quality and conformity figures (core/quality/quality.h) as
  /// measured; the report writes their scalars (not the per-face arrays).
  std::optional<QualityReport> quality;
  std::optional<ConformityReport> conformity;

  std::map<std::string, double> timings;  // seconds per stage and "total"
  double peak_memory_mb = 0;
};

/// The report as JSON, with exactly issue 4's keys (input, refinement,
/// seeds, mesh, quality, conformity, timings_s, peak_memory_mb) plus
/// "config" (the effective case configuration) and a few extras.
nlohmann::json make_report(const ReportData& data);

}  // namespace urbanvoro
