#include "app/gui/controller.h"

#include <algorithm>
#include <cmath>

namespace urbanvoro::gui {

std::shared_ptr<Scene> make_scene(std::string source, TriangleSoup surface, bool validated) {
  auto scene = std::make_shared<Scene>();
  scene->source = std::move(source);
  scene->validated = validated;
  scene->patches.resize(surface.patch_names.size());
  for (std::size_t p = 0; p < surface.patch_names.size(); ++p)
    scene->patches[p].name = surface.patch_names[p];
  for (std::size_t t = 0; t < surface.triangles.size(); ++t) {
    const auto& tri = surface.triangles[t];
    const Vec3 &a = surface.points[tri[0]], &b = surface.points[tri[1]],
               &c = surface.points[tri[2]];
    auto& patch = scene->patches[surface.triangle_patch[t]];
    patch.faces += 1;
    patch.area += 0.5 * length(cross(b - a, c - a));
    scene->bbox.add(a);
    scene->bbox.add(b);
    scene->bbox.add(c);
  }
  scene->shift = scene->bbox.center();
  scene->surface = std::move(surface);
  return scene;
}

Controller::Controller(AppState& state, Loader loader)
    : state_(state), loader_(std::move(loader)) {}

bool Controller::open(const std::string& path) {
  LoadFeedback feedback;
  feedback.path = path;
  if (path.empty()) {
    feedback.ok = false;
    feedback.error =
        "no file given: type a path to an OBJ, STL or OFF surface or a case file (.json)";
  } else {
    LoadResult r = loader_(path);
    feedback.diagnostics = std::move(r.diagnostics);
    feedback.error = std::move(r.error);
    feedback.ok = r.scene != nullptr;
    if (r.scene) {
      state_.scene = std::move(r.scene);
      ++state_.scene_version;
      ++state_.style_version;
      state_.patch_visible.assign(state_.scene->patches.size(), 1);
      fit();
      remember_recent(path);
    }
  }
  if (feedback.ok) {
    const auto& s = *state_.scene;
    state_.status = "opened " + path + ": " + std::to_string(s.surface.triangles.size()) +
                    " triangles, " + std::to_string(s.patches.size()) + " patches" +
                    (s.validated ? "" : " (not validated)");
  } else {
    state_.status =
        "could not open " + path + ": " +
        (feedback.error.empty() ? "the surface is invalid (see Diagnostics)" : feedback.error) +
        (state_.scene ? "; the previous scene stays loaded" : "");
  }
  // Warnings of a successful load are worth a look too; errors always are.
  state_.show_diagnostics = !feedback.ok || !feedback.diagnostics.items.empty();
  state_.last_load = std::move(feedback);
  return state_.last_load.ok;
}

void Controller::remember_recent(const std::string& path) {
  auto& r = state_.recent_files;
  r.erase(std::remove(r.begin(), r.end(), path), r.end());
  r.push_front(path);
  while (r.size() > AppState::kMaxRecent) r.pop_back();
}

std::vector<std::string> Controller::layer_names() {
  return {"surface", "wireframe", "cut_away"};
}

bool Controller::set_layer(std::string_view name, bool on) {
  auto& l = state_.layers;
  if (name == "surface")
    l.surface = on;
  else if (name == "wireframe")
    l.wireframe = on;
  else if (name == "cut_away")
    l.cut_away = on;
  else
    return false;
  return true;
}

void Controller::set_surface_alpha(float alpha) {
  state_.layers.surface_alpha = std::clamp(std::isfinite(alpha) ? alpha : 1.0f, 0.05f, 1.0f);
}

void Controller::set_colouring(SurfaceColouring c) {
  if (state_.colouring == c) return;
  state_.colouring = c;
  ++state_.style_version;
}

bool Controller::set_patch_visible(std::string_view name, bool on) {
  if (!state_.scene) return false;
  const auto& names = state_.scene->surface.patch_names;
  auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) return false;
  set_patch_visible(static_cast<std::size_t>(it - names.begin()), on);
  return true;
}

void Controller::set_patch_visible(std::size_t patch, bool on) {
  if (patch >= state_.patch_visible.size() || (state_.patch_visible[patch] != 0) == on) return;
  state_.patch_visible[patch] = on ? 1 : 0;
  ++state_.style_version;
}

void Controller::fit() {
  if (!state_.scene) return;
  BoundingBox box;
  box.add(state_.scene->bbox.min - state_.scene->shift);
  box.add(state_.scene->bbox.max - state_.scene->shift);
  state_.camera = OrbitCamera{};
  state_.camera.fit(box);
}

void Controller::set_view_angles(float yaw_deg, float pitch_deg) {
  state_.camera.yaw_deg = 0;
  state_.camera.pitch_deg = 0;
  state_.camera.orbit(yaw_deg, pitch_deg);
}

std::vector<render::Rgba8> Controller::triangle_colours() const {
  std::vector<render::Rgba8> colours;
  if (!state_.scene) return colours;
  const TriangleSoup& s = state_.scene->surface;
  colours.resize(s.triangles.size());
  if (state_.colouring == SurfaceColouring::patch) {
    for (std::size_t t = 0; t < s.triangles.size(); ++t)
      colours[t] = render::patch_colour(s.triangle_patch[t]);
    return colours;
  }
  // Triangle area on a log scale: sizing spans orders of magnitude (thesis §4.1.2).
  std::vector<double> log_area(s.triangles.size());
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const auto& tri = s.triangles[t];
    const double a = 0.5 * length(cross(s.points[tri[1]] - s.points[tri[0]],
                                        s.points[tri[2]] - s.points[tri[0]]));
    log_area[t] = std::log10(std::max(a, 1e-300));
    lo = std::min(lo, log_area[t]);
    hi = std::max(hi, log_area[t]);
  }
  const double span = hi > lo ? hi - lo : 1.0;
  for (std::size_t t = 0; t < s.triangles.size(); ++t)
    colours[t] = render::sequential_colour((log_area[t] - lo) / span);
  return colours;
}

}  // namespace urbanvoro::gui
