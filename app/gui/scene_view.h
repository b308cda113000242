#pragma once
// The 3D view: keeps GPU layers in sync with AppState (by version numbers,
// so buffers are re-uploaded only when data changes) and draws them.
#include <string>

#include "app/gui/controller.h"
#include "render/renderer.h"

namespace urbanvoro::gui {

class SceneView {
 public:
  /// Needs a current GL context; throws render::GlError otherwise.
  SceneView() = default;
  /// Re-uploads what changed since the last call.
  void sync(const Controller& controller);
  /// Draws the scene into the bound framebuffer of width × height pixels; the
  /// 3D view takes the part right of `left_margin` (where the panels are not).
  void draw(const AppState& state, int width, int height, int left_margin = 0) const;
  render::View make_view(const AppState& state, int width, int height, int left_margin = 0) const;

 private:
  void upload_snapshot(const AppState& state, const RefinementSnapshot& snap);
  void upload_slice(const Controller& controller);
  render::Renderer renderer_;
  render::SurfaceLayer surface_;
  render::SurfaceLayer highlight_;  // uncovered triangles / faces named by diagnostics
  render::SphereLayer spheres_;
  render::SphereLayer corners_;
  render::SphereLayer seeds_;
  render::LineLayer edges_;
  // Voronoi cross-section: cut polygons or whole cells, and their outlines.
  render::SurfaceLayer slice_fill_;
  render::LineLayer slice_lines_;
  std::uint64_t scene_version_ = ~0ull, style_version_ = ~0ull, snapshot_version_ = ~0ull;
  std::uint64_t slice_version_ = ~0ull;
};

}  // namespace urbanvoro::gui
