#pragma once
// The Voronoi mesh of one refinement iteration, built for the GUI's slice
// layers on its own thread (DESIGN.md threading model): the pipeline's next
// stages after refinement, the same functions `urbanvoro mesh` calls —
// sample_interior (thesis §4.3), build_voronoi (§5.1.3), then the quality
// measures per cell.
#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/config/case_config.h"
#include "core/refine/refiner.h"
#include "core/voronoi/polymesh.h"
#include "core/voronoi/slice.h"

namespace urbanvoro::gui {

/// A mesh and its per-cell measures (what a slice colours cells by).
struct BuiltMesh {
  PolyMesh mesh;           // local coordinates, like the refined surface
  int iteration = 0;       // of the refinement snapshot it was built from
  bool converged = false;  // that snapshot had no uncovered triangle
  std::size_t interior_sites = 0;
  std::vector<Vec3> cell_centre;
  std::vector<double> cell_volume;
  /// Worst value over the cell's faces (internal faces for non-orthogonality),
  /// OpenFOAM's definitions (core/quality), so they match checkMesh.
  std::vector<double> cell_non_orthogonality_deg, cell_skewness;
  double max_non_orthogonality_deg = 0, max_skewness = 0;
  double min_cell_volume = 0, max_cell_volume = 0;
  /// Built with the mesh (off the UI thread), so dragging the slice plane
  /// visits only the faces near it (core/voronoi/slice.h).
  std::unique_ptr<SliceIndex> slice_index;
  std::string summary() const;
};

/// Builds the mesh of `snapshot` in the background.
class MeshBuildJob {
 public:
  struct Status {
    bool done = false, ok = false;
    std::string stage;     // "interior sites", "Voronoi", "quality"
    double fraction = -1;  // of the stage, -1 when unknown
    std::string error;     // why it failed (cancelled, non-conforming surface, ...)
    std::shared_ptr<const BuiltMesh> mesh;  // when ok
  };
  MeshBuildJob(std::shared_ptr<const RefinementSnapshot> snapshot, CaseConfig config);
  ~MeshBuildJob();  // cancels and waits for the stage in progress (a fraction of it)
  MeshBuildJob(const MeshBuildJob&) = delete;
  MeshBuildJob& operator=(const MeshBuildJob&) = delete;
  void cancel() { cancel_ = true; }
  Status status() const;

 private:
  void run(std::shared_ptr<const RefinementSnapshot> snapshot, CaseConfig config);
  void set_stage(const char* stage, double fraction);
  mutable std::mutex mutex_;
  Status status_;
  std::atomic<bool> cancel_{false};
  std::thread thread_;
};

}  // namespace urbanvoro::gui
