#pragma once
// The one walk from a case to a mesh (DESIGN.md, "Data flow"): load →
// [assemble, when the input is raw City4CFD output; issue 5] → validate →
// refine → interior seeds → Voronoi → quality → export. The CLI
// (`urbanvoro mesh`) runs it whole; the GUI calls the same stage functions in
// the same order from its worker thread, stepping refinement itself.
#include <atomic>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/config/case_config.h"
#include "core/domain/domain.h"
#include "core/export/polymesh_writer.h"
#include "core/seeds/interior.h"
#include "core/seeds/sites.h"
#include "core/util/progress.h"
#include "core/voronoi/build_voronoi.h"
#include "core/voronoi/interior_grading.h"
#include "core/voronoi/polymesh.h"
#include "core/voronoi/skewness_repair.h"

namespace urbanvoro {

enum class StopAfter {
  mesh,    // everything: polyMesh, system/, report (and mesh.vtu with write_vtk)
  refine,  // refined surface OBJ, spheres and seed pairs CSV, report
  seeds,   // as refine, plus all Voronoi sites CSV
};

struct MeshJob {
  CaseConfig config;
  std::filesystem::path output_dir;
  StopAfter stop_after = StopAfter::mesh;
  bool write_vtk = false;
  FoamFormat format = FoamFormat::ascii;
  /// Checked between stages and inside refinement and Voronoi; set it to stop
  /// with Cancelled (nothing is written then).
  const std::atomic<bool>* cancel = nullptr;
  ProgressSink* progress = nullptr;  // null: no progress
};

struct StageTimings {
  /// Seconds per stage, keyed "load", "assemble" (when it ran), "validate", "refine", "seeds",
  /// "voronoi", "quality", "export", "total".
  std::map<std::string, double> seconds;
};

struct MeshOutcome {
  bool input_valid = false;
  Diagnostics diagnostics;  // from validation (errors when !input_valid, else warnings)
  bool converged = false;   // refinement reached zero uncovered triangles
  /// The report as written to OUTDIR/report.json (empty when the input was
  /// invalid: then nothing is written).
  nlohmann::json report;
  std::vector<std::filesystem::path> files;  // written, relative to output_dir
};

/// Runs the whole job. An invalid input returns input_valid = false with the
/// diagnostics and writes nothing. Outputs go through a StagingDirectory, so
/// OUTDIR gets all files or none. Throws InputError (unreadable file),
/// CaseError (bad parameter), Cancelled, or std::runtime_error (I/O, bugs).
MeshOutcome run_mesh_job(const MeshJob& job);

// --- Stages (also what the GUI calls) --------------------------------------

/// Reads the case's inputs with the reader options it implies.
TriangleSoup load_stage(const CaseConfig& config);

/// The patch type and name each input patch gets in constant/polyMesh/boundary
/// (case file's boundary_type / boundary_name, else City4CFD defaults).
struct BoundaryNaming {
  std::string name;
  std::string type;
};
BoundaryNaming boundary_naming(const CaseConfig& config, const std::string& patch);

/// Build options for the Voronoi stage: the case's threads and each patch's
/// name and type as the export writes them.
VoronoiOptions voronoi_options(const CaseConfig& config,
                               const std::vector<std::string>& patch_names);

/// Interior sites (thesis §4.3) for the seed pairs in `sites`: fills
/// sites.interior and sites.interior_vertex as `mesh` does.
void interior_stage(const RefinedSurface& surface, Sites& sites, const CaseConfig& config,
                    InteriorStats* stats = nullptr, const ProgressCallback& progress = {});

struct VoronoiStageStats {
  VoronoiStats voronoi;  // of the last build
  SkewnessRepairStats repair;
  InteriorGradingStats grading;
};
/// The Voronoi stage as `mesh` runs it (thesis §5.1.3): the interior graded
/// against the surface cells when the case asks and refinement converged, then
/// the cells with the skewness repair. The GUI's mesh preview calls it too, so
/// that what a user inspects is the mesh that export writes. `progress` gets
/// the fraction and what is being done.
PolyMesh voronoi_stage(const RefinedSurface& surface, Sites& sites, const CaseConfig& config,
                       bool converged, VoronoiStageStats* stats = nullptr,
                       const std::function<void(double, const char*)>& progress = {});

/// Peak resident memory of this process so far, in MiB (getrusage ru_maxrss).
double peak_memory_mb();

}  // namespace urbanvoro
