#pragma once
// Everything the GUI shows, as plain data. The ImGui panels read it and call
// the Controller; the view syncs GPU buffers from it by version numbers. No GL.
#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "app/gui/camera.h"
#include "app/gui/mesh_job.h"
#include "core/config/case_config.h"
#include "core/domain/diagnostics.h"
#include "core/domain/domain.h"
#include "core/io/triangle_soup.h"
#include "core/refine/refiner.h"
#include "core/voronoi/slice.h"

namespace urbanvoro::gui {

/// A loaded input, immutable once made (shared with the render thread's
/// upload code and, later, with the refinement worker).
struct Scene {
  std::string source;  // what the user opened (a surface or a case file)
  /// The case: read from a case file, or the defaults with `source` as input.
  /// The refiner runs with it; the parameter panels edit a copy.
  CaseConfig config;
  bool from_case_file = false;
  TriangleSoup surface;               // the validated, outward-oriented surface when `validated`
  bool validated = false;             // validate() accepted it (normals point out of the fluid)
  std::vector<PatchSummary> patches;  // indexed like surface.patch_names
  BoundingBox bbox;                   // local coordinates
  Vec3 shift;               // subtracted before upload (scene centre), for float precision
  Diagnostics diagnostics;  // warnings and information of the load
  /// The validated domain the refiner starts from (null when not validated).
  std::shared_ptr<const Domain> domain;
  /// Faces that diagnostics point at (shown highlighted; for a rejected input).
  std::vector<std::uint32_t> highlight_faces;
};

/// `limiting_condition`: per triangle, the condition that limited the radius
/// of its smallest corner sphere (thesis §4.2.1), in the sphere legend's colours.
enum class SurfaceColouring { patch, triangle_area, sphere_radius, limiting_condition };

/// What a slice shows (issue 6, "Voronoi cross-sections").
enum class SliceMode {
  polygons,  // the cut polygon of every cell the plane crosses
  cells,     // whole cells behind the plane (on the side its normal points away from)
};
/// The per-cell quality measure slices are coloured by (core/quality, checkMesh's definitions).
enum class CellMeasure { non_orthogonality, skewness, volume };

/// Layer toggles of the 3D view (issue 6, "See").
struct Layers {
  bool surface = true;
  bool wireframe = true;
  /// Cut away faces whose outward normal faces the eye, to look into the domain.
  bool cut_away = true;
  float surface_alpha = 1.0f;
  // Layers of a refinement snapshot (thesis §4.2).
  bool spheres = true;          // ray-cast impostors, coloured by limiting condition
  float sphere_alpha = 0.35f;   // so the surface stays visible through them
  bool protected_edges = true;  // sharp edges and corners (§4.1.1)
  bool uncovered = true;        // triangles without a valid seed pair (§4.2.3)
  bool seeds = false;           // seed pairs: inside / outside points (§5.1.3)
};

/// The refinement as the UI sees it: the iterations published so far and
/// which one is shown (timeline).
struct RefinementView {
  std::vector<std::shared_ptr<const RefinementSnapshot>> history;
  int selected = -1;          // shown iteration (index into history); -1: the input surface
  bool follow_latest = true;  // show each new iteration as it arrives
  bool running = false;       // the worker has steps to do
  bool finished = false;      // converged or stopped by a limit
  std::string error;          // what stopped the engine, if anything
  std::uint64_t version = 0;  // bumped when the shown snapshot changes (re-upload)
  const RefinementSnapshot* shown() const {
    return selected >= 0 && selected < static_cast<int>(history.size()) ? history[selected].get()
                                                                        : nullptr;
  }
};

/// The Voronoi mesh of one iteration, built on demand for the slice layers.
struct MeshView {
  bool running = false;
  std::string stage;     // what the job is doing
  double fraction = -1;  // of the stage; -1 when unknown
  std::string error;     // why the last build failed
  std::shared_ptr<const BuiltMesh> built;
  std::uint64_t version = 0;  // bumped when `built` changes
};

/// The slice plane dot(normal, x) = offset (user coordinates) and its result.
struct SliceView {
  bool enabled = false;
  int axis = 2;          // 0, 1, 2: normal along x, y, z; 3: free normal
  Vec3 normal{0, 0, 1};  // unit
  double offset = 0;
  SliceMode mode = SliceMode::polygons;
  CellMeasure measure = CellMeasure::non_orthogonality;
  /// SliceMode::cells shows only cells whose measure is at least this (raw
  /// value: degrees, skewness, volume), to find the bad ones; 0: all.
  double threshold = 0;
  // Computed by the controller from the built mesh (local coordinates).
  MeshSlice polygons;
  std::vector<std::uint32_t> cells_behind;  // SliceMode::cells
  double measure_lo = 0, measure_hi = 1;    // colour scale of `measure` over the whole mesh
  bool measure_log = false;                 // volume: log scale
  std::uint64_t version = 0;                // bumped when anything drawn changes
};

/// What the last open attempt said, for the status line and diagnostics panel.
struct LoadFeedback {
  bool ok = true;
  std::string path;
  std::string error;        // one line; empty when ok
  Diagnostics diagnostics;  // validation findings (errors make ok false)
  /// The invalid surface as read, with the offending faces highlighted, for
  /// "Show the invalid surface" (the current scene stays until asked).
  std::shared_ptr<const Scene> rejected;
};

/// What a click hit (issue 6, "picking a triangle, vertex or sphere shows its
/// ids, patch, radius, the condition that limited the radius").
struct PickInfo {
  bool hit = false;
  bool sphere = false;         // a sphere was hit (else a triangle)
  std::uint32_t triangle = 0;  // of the shown surface (refined when an iteration is shown)
  std::string patch;
  Vec3 point;                // hit point, user coordinates
  std::int64_t vertex = -1;  // the sphere's vertex, or the triangle's nearest corner
  double radius = 0;         // that vertex's sphere radius (iterations only)
  std::string condition;     // what limited it (iterations only)
  /// A cut polygon of the slice was hit: its Voronoi cell and the cell's measures.
  std::int64_t cell = -1;
  double cell_volume = 0, cell_non_orthogonality_deg = 0, cell_skewness = 0;
  std::string describe() const;
};

struct AppState {
  std::shared_ptr<const Scene> scene;  // null until something loaded
  /// Bumped when `scene` changes: the view re-uploads geometry.
  std::uint64_t scene_version = 0;
  /// Bumped when colours or per-patch visibility change: the view re-uploads colours.
  std::uint64_t style_version = 0;

  Layers layers;
  SurfaceColouring colouring = SurfaceColouring::patch;
  std::vector<std::uint8_t> patch_visible;  // per patch of the scene
  OrbitCamera camera;

  std::string path_field;                // the "Open" text field
  std::deque<std::string> recent_files;  // most recent first
  static constexpr std::size_t kMaxRecent = 10;

  /// Parameters the next refinement runs with: the scene's case, as edited in the panels.
  CaseConfig config;
  RefinementView refinement;

  PickInfo pick;
  MeshView mesh;
  SliceView slice;

  /// The last export (polyMesh through the CLI's pipeline).
  struct ExportView {
    bool running = false, done = false, ok = false;
    bool wind = false;  // with the simpleFoam wind case (issue 8)
    std::string dir, stage, detail, error, summary;
  } exporting;

  /// A file being read, validated (and assembled, for raw City4CFD output) on
  /// its own thread, so the window stays live while a large city loads.
  struct OpeningView {
    bool running = false;
    std::string path;
  } opening;

  LoadFeedback last_load;
  bool show_diagnostics = false;
  std::string status;  // one line at the bottom of the window
  bool quit_requested = false;
};

}  // namespace urbanvoro::gui
