#pragma once
// The only way the UI (ImGui panels, mouse, --script) changes AppState, so
// that every user action is testable without a window (DESIGN.md, testing tier 2).
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "app/gui/state.h"
#include "render/palette.h"

namespace urbanvoro::gui {

/// Result of reading and validating one input: a scene, or what is wrong.
struct LoadResult {
  std::shared_ptr<Scene> scene;  // null on failure
  std::string error;             // one line, when reading failed
  Diagnostics diagnostics;       // everything validation found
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

  /// Opens `path`. On failure the previous scene stays, the diagnostics panel
  /// opens and false is returned.
  bool open(const std::string& path);
  /// Opens the path typed in the path field.
  bool open_path_field() { return open(state_.path_field); }

  /// Layer names: surface, wireframe, cut_away. False for an unknown name.
  bool set_layer(std::string_view name, bool on);
  static std::vector<std::string> layer_names();
  void set_surface_alpha(float alpha);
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

  /// Colour of every triangle of the scene for the current colouring mode.
  std::vector<render::Rgba8> triangle_colours() const;

  const AppState& state() const { return state_; }

 private:
  void remember_recent(const std::string& path);
  AppState& state_;
  Loader loader_;
};

}  // namespace urbanvoro::gui
