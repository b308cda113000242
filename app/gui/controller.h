#pragma once
// The only way the UI (ImGui panels, mouse, --script) changes AppState, so
// that every user action is testable without a window (DESIGN.md, testing tier 2).
#include <functional>
#include <future>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "app/gui/export_job.h"
#include "app/gui/refine_session.h"
#include "app/gui/slice_worker.h"
#include "app/gui/state.h"
#include "app/gui/step_worker.h"
#include "render/palette.h"

namespace urbanvoro::gui {

/// Result of reading and validating one input: a scene, or what is wrong.
struct LoadResult {
  std::shared_ptr<Scene> scene;     // null on failure
  std::string error;                // one line, when reading failed
  Diagnostics diagnostics;          // everything validation found
  std::shared_ptr<Scene> rejected;  // an invalid surface, with highlight_faces set
};

/// The pipeline's first two arrows (DESIGN.md data flow): read_surface, then
/// validate(). Never throws for a user mistake.
LoadResult load_scene(const std::string& path);

/// Makes a Scene from a soup as read (per-patch counts and areas, bounds).
std::shared_ptr<Scene> make_scene(std::string source, TriangleSoup surface, bool validated);

class Controller {
 public:
  using Loader = std::function<LoadResult(const std::string&)>;
  explicit Controller(AppState& state, Loader loader = load_scene);
  ~Controller();
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  /// Opens `path`. On failure the previous scene stays, the diagnostics panel
  /// opens and false is returned.
  bool open(const std::string& path);
  /// Opens `path` on its own thread (the window stays live while a large
  /// city is read, validated and assembled); poll() adopts the result as
  /// open() would. False, with the status saying why, while another open
  /// runs or when the path is empty.
  bool open_async(const std::string& path);
  bool opening() const { return state_.opening.running; }
  /// Opens the path typed in the path field (asynchronously).
  bool open_path_field() { return open_async(state_.path_field); }

  /// Makes the last rejected (invalid) input the scene, offending faces
  /// highlighted, so the user can look at what is wrong. False when there is none.
  bool show_rejected();
  /// Centres the view on a point in user coordinates (a diagnostic's location).
  void fly_to(const Vec3& user_point);

  // Refinement (thesis §4.2) on a worker thread (DESIGN.md threading model).
  // None of these wait for the engine; poll() collects what it published.
  /// Queues `n` iterations (starts the engine from the input when needed).
  bool refine_step(long n);
  /// Iterates until converged or stopped by a limit.
  bool refine_run();
  void refine_pause();
  /// Stops the engine; the iterations so far stay on the timeline.
  void refine_cancel();
  /// Stops the engine and forgets its iterations (back to the input surface).
  void refine_reset();
  /// Collects published iterations; call once per frame.
  void poll();
  /// True while the engine has iterations to run.
  bool refining() const;
  /// Shows iteration `index` of the timeline (-1: the input surface).
  void select_iteration(int index);

  // Parameters (issue 6, "Tune live"). Each edit is checked like a case file
  // value; a valid edit restarts refinement from the input when it had started.
  /// `key`: lipschitz, deep_coverage_alpha, max_iterations, or
  /// patch.NAME.max_triangle_area / patch.NAME.sharp_angle_deg (NAME "*" for the defaults).
  /// Returns an empty string, or what is wrong.
  std::string set_parameter(const std::string& key, double value);

  /// Meshes the case with the current parameters and writes it into `dir`
  /// (constant/polyMesh, system/, report.json; mesh.vtu with `vtk`) with the
  /// same pipeline as `urbanvoro mesh`, on its own thread.
  /// With `wind`, also the simpleFoam wind case of `urbanvoro mesh --wind-case`
  /// (0/, constant/, system/; issue 8).
  bool export_mesh(const std::string& dir, bool vtk, bool wind = false);
  void cancel_export();
  bool exporting() const { return state_.exporting.running; }

  // Voronoi mesh and cross-sections (issue 6, "Voronoi cross-sections").
  /// Builds the Voronoi mesh of the shown iteration (the last one when the
  /// input is shown) on its own thread: interior sites, Voronoi, quality.
  /// False (and the status says why) without an iteration.
  bool build_mesh();
  void cancel_mesh();
  bool building_mesh() const { return state_.mesh.running; }
  void set_slice_enabled(bool on);
  /// Normal along x (0), y (1) or z (2); the offset is kept.
  void set_slice_axis(int axis);
  /// A free normal (any length but not zero); false for a zero or non-finite one.
  bool set_slice_normal(const Vec3& normal);
  /// The plane dot(normal, x) = offset in user coordinates.
  void set_slice_offset(double offset);
  /// Moves the plane along its normal by a drag of (dx, dy) pixels in a view
  /// of width × height pixels: the plane follows the cursor's motion along the
  /// normal's direction on screen.
  void drag_slice(float dx_px, float dy_px, int width, int height);
  void set_slice_mode(SliceMode mode);
  /// A cut-polygon section of a large mesh is still being computed (the one
  /// drawn is for an earlier plane position); poll() adopts it when done.
  bool slicing() const { return slice_request_ != slice_shown_; }
  /// Blocks until the section for the current plane is drawn (scripts,
  /// screenshots and tests that must see exactly the current plane).
  void wait_for_slice();
  /// Meshes with at least `cells` cells are sliced off the UI thread (tests).
  void set_async_slice_cells(std::size_t cells) { async_slice_cells_ = cells; }
  void set_cell_measure(CellMeasure measure);
  /// Cells mode: only cells whose measure is >= `value` (0 or less: all).
  void set_cell_threshold(double value);
  /// The offsets at which the plane touches the scene's bounding box.
  void slice_range(double& lo, double& hi) const;
  /// Where the plane meets the scene's bounding box (a convex polygon, local
  /// coordinates; empty when it misses it), drawn so the plane is seen
  /// before a mesh exists and while it is dragged.
  std::vector<Vec3> slice_outline() const;
  /// The measure the slice colours cell `c` by (raw value: degrees, skewness, volume).
  double cell_measure(std::size_t c) const;

  // Camera views: saved by name in a JSON file next to the opened case
  // (views_file()), so a view survives the session.
  /// Returns an empty string, or what went wrong (with the file).
  std::string save_view(const std::string& name);
  std::string restore_view(const std::string& name);
  /// Names of the saved views of this case (empty when none or unreadable),
  /// as read when the case was opened or a view saved (the panel asks every frame).
  const std::vector<std::string>& view_names() const { return view_names_; }
  /// SCENE.views.json next to the opened file.
  std::string views_file() const;
  /// Frames what is selected: the picked triangle or sphere, else the slice
  /// polygons, else the whole scene.
  void frame_selection();

  /// Layer names: surface, wireframe, cut_away, spheres, protected_edges,
  /// uncovered, seeds, slice. False for an unknown name.
  bool set_layer(std::string_view name, bool on);
  static std::vector<std::string> layer_names();
  void set_surface_alpha(float alpha);
  void set_sphere_alpha(float alpha);
  void set_colouring(SurfaceColouring c);
  /// False when `name` is not a patch of the scene.
  bool set_patch_visible(std::string_view name, bool on);
  void set_patch_visible(std::size_t patch, bool on);

  void orbit(float dyaw_deg, float dpitch_deg) { state_.camera.orbit(dyaw_deg, dpitch_deg); }
  void pan(float dx_px, float dy_px, int viewport_height) {
    state_.camera.pan(dx_px, dy_px, viewport_height);
  }
  void zoom(float factor) { state_.camera.zoom(factor); }
  /// Frames the whole scene with the default view direction.
  void fit();
  void set_view_angles(float yaw_deg, float pitch_deg);
  void request_quit() { state_.quit_requested = true; }
  /// Casts the ray under pixel (x, y) of a view width × height pixels (origin
  /// top left) into what is drawn (cut-away faces, hidden patches and hidden
  /// spheres are skipped as the renderer skips them) and fills AppState::pick.
  /// Returns whether something was hit.
  bool pick(float x, float y, int width, int height);

  /// Colour of every triangle of the scene for the current colouring mode.
  std::vector<render::Rgba8> triangle_colours() const;

  const AppState& state() const { return state_; }

 private:
  using Worker = StepWorker<RefineSession>;
  void remember_recent(const std::string& path);
  bool finish_open(const std::string& path, LoadResult r);
  std::future<LoadResult> open_future_;
  bool ensure_worker();
  void retire_worker();
  void adopt_scene(std::shared_ptr<const Scene> scene);
  AppState& state_;
  Loader loader_;
  std::unique_ptr<Worker> worker_;
  std::unique_ptr<ExportJob> export_;
  std::unique_ptr<MeshBuildJob> mesh_job_;
  /// Cancelled mesh builds still finishing a stage: kept until done, so that
  /// a reset or a new build never waits for them.
  std::vector<std::unique_ptr<MeshBuildJob>> retiring_jobs_;
  void retire_mesh_job();
  std::vector<std::string> view_names_;
  void read_view_names();
  void recompute_slice();
  /// Meshes with at least this many cells are sliced on slice_worker_; smaller
  /// ones on the UI thread, where a section takes under a few milliseconds and
  /// is drawn in the same frame.
  std::size_t async_slice_cells_ = 100000;
  std::unique_ptr<SliceWorker> slice_worker_;
  std::uint64_t slice_request_ = 0;           // the last request posted; 0: none
  std::uint64_t slice_shown_ = 0;             // the request whose section is shown
  std::uint64_t polygons_mesh_version_ = 0;   // MeshView::version the drawn section is of
  std::uint64_t requested_mesh_version_ = 0;  // and the one slice_request_ is of
  void adopt_slice_results();
  // The slice colour scale was computed for this mesh and measure.
  bool scale_valid_ = false;
  std::uint64_t scale_mesh_version_ = 0;
  CellMeasure scale_measure_ = CellMeasure::non_orthogonality;
  void frame_box(const BoundingBox& scene_box);
  /// Workers told to stop whose thread may still be finishing a step; kept
  /// until they have ended so that cancelling never waits (DESIGN.md).
  std::vector<std::unique_ptr<Worker>> retiring_;
  bool last_was_run_ = false;  // how to re-run after a parameter edit
};

}  // namespace urbanvoro::gui
