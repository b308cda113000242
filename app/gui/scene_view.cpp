#include "app/gui/scene_view.h"

namespace urbanvoro::gui {

void SceneView::sync(const Controller& controller) {
  const AppState& s = controller.state();
  if (s.scene_version == scene_version_ && s.style_version == style_version_) return;
  scene_version_ = s.scene_version;
  style_version_ = s.style_version;
  if (!s.scene) {
    surface_.clear();
    return;
  }
  const TriangleSoup& soup = s.scene->surface;
  std::vector<std::uint8_t> visible(soup.triangles.size(), 1);
  for (std::size_t t = 0; t < soup.triangles.size(); ++t)
    visible[t] = s.patch_visible.empty() ? 1 : s.patch_visible[soup.triangle_patch[t]];
  surface_.upload(soup.points, soup.triangles, controller.triangle_colours(), s.scene->shift,
                  visible);
}

render::View SceneView::make_view(const AppState& state, int width, int height,
                                  int left_margin) const {
  render::View v;
  if (left_margin > 0 && left_margin < width / 2) {
    v.x = left_margin;
    width -= left_margin;
  }
  v.width = width;
  v.height = height;
  v.view = state.camera.view();
  v.proj = state.camera.projection(static_cast<float>(width) / static_cast<float>(height));
  return v;
}

void SceneView::draw(const AppState& state, int width, int height, int left_margin) const {
  const render::View v = make_view(state, width, height, left_margin);
  renderer_.begin_frame(v);
  if (state.layers.surface) {
    render::SurfaceStyle style;
    style.wireframe = state.layers.wireframe;
    style.cull_outward = state.layers.cut_away;
    style.alpha = state.layers.surface_alpha;
    renderer_.draw(surface_, v, style);
  }
}

}  // namespace urbanvoro::gui
