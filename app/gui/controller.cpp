#include "app/gui/controller.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "core/config/case_file.h"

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

std::string PickInfo::describe() const {
  if (!hit) return "nothing under the cursor";
  char buf[256];
  if (cell >= 0) {
    std::snprintf(buf, sizeof buf,
                  "Voronoi cell %lld at (%.3f, %.3f, %.3f): volume %.4g, non-orthogonality max "
                  "%.1f deg, skewness max %.3g",
                  static_cast<long long>(cell), point.x, point.y, point.z, cell_volume,
                  cell_non_orthogonality_deg, cell_skewness);
    return buf;
  }
  std::snprintf(buf, sizeof buf, "%s %u on %s at (%.3f, %.3f, %.3f)",
                sphere ? "sphere of triangle" : "triangle", triangle, patch.c_str(), point.x,
                point.y, point.z);
  std::string s = buf;
  if (vertex >= 0) {
    std::snprintf(buf, sizeof buf, "; vertex %lld", static_cast<long long>(vertex));
    s += buf;
    if (!condition.empty()) {
      std::snprintf(buf, sizeof buf, ", radius %.4g limited by %s", radius, condition.c_str());
      s += buf;
    }
  }
  return s;
}

bool Controller::pick(float x, float y, int width, int height) {
  state_.pick = PickInfo{};
  if (!state_.scene || width <= 0 || height <= 0) return false;
  const OrbitCamera& cam = state_.camera;
  const glm::mat4 inv = glm::inverse(
      cam.projection(static_cast<float>(width) / static_cast<float>(height)) * cam.view());
  const float nx = 2.0f * x / static_cast<float>(width) - 1.0f;
  const float ny = 1.0f - 2.0f * y / static_cast<float>(height);
  glm::vec4 a = inv * glm::vec4(nx, ny, -1, 1), b = inv * glm::vec4(nx, ny, 1, 1);
  a /= a.w;
  b /= b.w;
  const Vec3 origin{a.x, a.y, a.z};
  const Vec3 dir = normalized(Vec3{b.x - a.x, b.y - a.y, b.z - a.z});
  const Vec3 shift = state_.scene->shift;

  const RefinementSnapshot* snap = state_.refinement.shown();
  const auto& pts = snap ? snap->surface.vertices : state_.scene->surface.points;
  const auto& tris = snap ? snap->surface.triangles : state_.scene->surface.triangles;
  const auto& patch = snap ? snap->surface.triangle_patch : state_.scene->surface.triangle_patch;
  const Layers& l = state_.layers;
  double best = INFINITY;
  std::int64_t best_tri = -1, best_sphere = -1;
  if (l.surface) {
    for (std::size_t t = 0; t < tris.size(); ++t) {
      if (patch[t] < state_.patch_visible.size() && !state_.patch_visible[patch[t]]) continue;
      // Möller–Trumbore, in the view's shifted coordinates.
      const Vec3 p0 = pts[tris[t][0]] - shift, e1 = pts[tris[t][1]] - pts[tris[t][0]],
                 e2 = pts[tris[t][2]] - pts[tris[t][0]];
      if (l.cut_away && dot(cross(e1, e2), dir) < 0) continue;  // faces the eye: cut away
      const Vec3 h = cross(dir, e2);
      const double det = dot(e1, h);
      if (std::abs(det) < 1e-300) continue;
      const Vec3 s0 = origin - p0;
      const double u = dot(s0, h) / det;
      if (u < 0 || u > 1) continue;
      const Vec3 q = cross(s0, e1);
      const double v = dot(dir, q) / det;
      if (v < 0 || u + v > 1) continue;
      const double d = dot(e2, q) / det;
      if (d > 0 && d < best) {
        best = d;
        best_tri = static_cast<std::int64_t>(t);
      }
    }
  }
  std::vector<Vec3> normals;
  if (snap && l.spheres) {
    normals.assign(pts.size(), Vec3{});
    for (const auto& t : tris) {
      const Vec3 n = cross(pts[t[1]] - pts[t[0]], pts[t[2]] - pts[t[0]]);
      for (auto v : t) normals[v] += n;
    }
    for (std::size_t v = 0; v < pts.size(); ++v) {
      const Vec3 c = pts[v] - shift;
      if (l.cut_away && dot(normals[v], origin - c) > 0) continue;  // hidden with its wall
      const double r = snap->surface.radius[v];
      const Vec3 oc = origin - c;
      const double bq = dot(oc, dir), cq = dot(oc, oc) - r * r, disc = bq * bq - cq;
      if (disc < 0) continue;
      const double d = -bq - std::sqrt(disc);
      if (d > 0 && d < best) {
        best = d;
        best_sphere = static_cast<std::int64_t>(v);
        best_tri = -1;
      }
    }
  }
  // The slice's cut polygons (they hide what lies behind them, as drawn).
  std::int64_t best_polygon = -1;
  const SliceView& sl = state_.slice;
  const BuiltMesh* built = state_.mesh.built.get();
  if (sl.enabled && built && sl.mode == SliceMode::polygons && sl.polygons.size() > 0) {
    const Vec3 n = sl.normal;
    const double off = sl.offset - dot(n, built->mesh.origin) - dot(n, shift);  // scene coords
    const double denom = dot(n, dir);
    const double d = std::abs(denom) > 1e-12 ? (off - dot(n, origin)) / denom : -1;
    if (d > 0 && d < best) {
      const Vec3 q = origin + dir * d + shift;  // local coordinates, like the polygons
      const MeshSlice& ms = sl.polygons;
      for (std::size_t i = 0; i < ms.size() && best_polygon < 0; ++i) {
        bool inside = true;  // convex, counter-clockwise about n
        for (std::uint32_t k = ms.offsets[i]; k < ms.offsets[i + 1] && inside; ++k) {
          const Vec3& a = ms.points[k];
          const Vec3& b = ms.points[k + 1 < ms.offsets[i + 1] ? k + 1 : ms.offsets[i]];
          inside = dot(cross(b - a, q - a), n) >= 0;
        }
        if (inside) best_polygon = static_cast<std::int64_t>(i);
      }
      if (best_polygon >= 0) best = d;
    }
  }
  if (best_polygon >= 0) {
    PickInfo& p = state_.pick;
    p.hit = true;
    const auto c = sl.polygons.cell[static_cast<std::size_t>(best_polygon)];
    p.cell = c;
    p.point = origin + dir * best + shift + built->mesh.origin;
    p.cell_volume = built->cell_volume[c];
    p.cell_non_orthogonality_deg = built->cell_non_orthogonality_deg[c];
    p.cell_skewness = built->cell_skewness[c];
    state_.status = "picked " + p.describe();
    return true;
  }
  if (best_tri < 0 && best_sphere < 0) return false;
  PickInfo& p = state_.pick;
  p.hit = true;
  const Vec3 hit_local = origin + dir * best + shift;
  const Vec3 user_origin = snap ? snap->surface.origin : state_.scene->surface.origin;
  p.point = hit_local + user_origin;
  const auto& names = state_.scene->surface.patch_names;
  if (best_sphere >= 0) {
    p.sphere = true;
    p.vertex = best_sphere;
    // The sphere's triangle: the first one using the vertex (for the patch name).
    for (std::size_t t = 0; t < tris.size(); ++t)
      if (tris[t][0] == best_sphere || tris[t][1] == best_sphere || tris[t][2] == best_sphere) {
        p.triangle = static_cast<std::uint32_t>(t);
        break;
      }
  } else {
    p.triangle = static_cast<std::uint32_t>(best_tri);
    if (snap) {
      double dmin = INFINITY;
      for (auto v : tris[p.triangle]) {
        const double d = squared_distance(pts[v], hit_local);
        if (d < dmin) dmin = d, p.vertex = v;
      }
    }
  }
  p.patch = patch[p.triangle] < names.size() ? names[patch[p.triangle]] : "?";
  if (snap && p.vertex >= 0) {
    p.radius = snap->surface.radius[static_cast<std::size_t>(p.vertex)];
    if (static_cast<std::size_t>(p.vertex) < snap->condition.size())
      p.condition = to_string(snap->condition[static_cast<std::size_t>(p.vertex)]);
  }
  state_.status = "picked " + p.describe();
  return true;
}

Controller::Controller(AppState& state, Loader loader)
    : state_(state), loader_(std::move(loader)) {}

Controller::~Controller() {
  if (export_) export_->cancel();
  if (mesh_job_) mesh_job_->cancel();
  for (auto& j : retiring_jobs_) j->cancel();
  if (worker_) worker_->request_stop();
  for (auto& w : retiring_) w->request_stop();
  // Destruction joins: at exit we wait for at most one iteration per worker.
}

void Controller::adopt_scene(std::shared_ptr<const Scene> scene) {
  refine_reset();
  state_.scene = std::move(scene);
  state_.config = state_.scene->config;
  ++state_.scene_version;
  ++state_.style_version;
  state_.patch_visible.assign(state_.scene->patches.size(), 1);
  retire_mesh_job();
  state_.mesh = MeshView{};
  ++state_.mesh.version;
  read_view_names();
  const bool slice_on = state_.slice.enabled;
  state_.slice = SliceView{};
  state_.slice.enabled = slice_on;
  // The plane starts horizontal through the middle of the domain.
  state_.slice.offset =
      state_.scene->surface.origin.z + 0.5 * (state_.scene->bbox.min.z + state_.scene->bbox.max.z);
  recompute_slice();
  fit();
}

bool Controller::show_rejected() {
  if (!state_.last_load.rejected) return false;
  adopt_scene(state_.last_load.rejected);
  state_.status = "showing the invalid surface " + state_.scene->source + " (" +
                  std::to_string(state_.scene->highlight_faces.size()) +
                  " offending faces highlighted); it cannot be refined";
  return true;
}

void Controller::fly_to(const Vec3& user_point) {
  if (!state_.scene) return;
  const Vec3 p = user_point - state_.scene->surface.origin - state_.scene->shift;
  state_.camera.target =
      glm::vec3(static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z));
  state_.camera.distance = std::max(state_.camera.scene_radius * 0.15f, 1e-3f);
}

bool Controller::ensure_worker() {
  if (worker_) return true;
  if (!state_.scene || !state_.scene->domain) {
    state_.status = state_.scene ? "this surface is not a valid domain; it cannot be refined"
                                 : "open a surface or case file first";
    return false;
  }
  // The worker gets its own copies: the domain is immutable and shared, the
  // configuration is copied, so edits in the panels never race with it.
  auto domain = state_.scene->domain;
  CaseConfig config = state_.config;
  worker_ = std::make_unique<Worker>([domain, config](const std::atomic<bool>& cancel) {
    return std::make_unique<RefineSession>(domain, config, &cancel);
  });
  state_.refinement.error.clear();
  state_.refinement.finished = false;
  return true;
}

void Controller::retire_worker() {
  if (!worker_) return;
  poll();  // keep what it published already
  worker_->request_stop();
  retiring_.push_back(std::move(worker_));
  state_.refinement.running = false;
}

bool Controller::refine_step(long n) {
  if (!ensure_worker()) return false;
  last_was_run_ = false;
  worker_->step(n);
  state_.refinement.running = true;
  state_.refinement.follow_latest = true;
  return true;
}

bool Controller::refine_run() {
  if (!ensure_worker()) return false;
  last_was_run_ = true;
  worker_->run();
  state_.refinement.running = true;
  state_.refinement.follow_latest = true;
  return true;
}

void Controller::refine_pause() {
  if (worker_) worker_->pause();
}

void Controller::refine_cancel() {
  // Interrupts the iteration in progress; the engine stays at the last
  // completed one, so Step / Run go on from there (nothing is lost).
  if (worker_) worker_->interrupt();
  state_.refinement.running = false;
  state_.status = "refinement cancelled after " + std::to_string(state_.refinement.history.size()) +
                  " iteration(s); Step or Run continues from there";
}

void Controller::refine_reset() {
  retire_worker();
  // The mesh belongs to iterations that are gone (or to other parameters).
  retire_mesh_job();
  if (state_.mesh.built || state_.mesh.running) {
    state_.mesh = MeshView{};
    ++state_.mesh.version;
    recompute_slice();
  }
  auto& r = state_.refinement;
  const bool had = !r.history.empty();
  r = RefinementView{};
  if (had) {
    ++r.version;
    ++state_.style_version;
  }
}

bool Controller::export_mesh(const std::string& dir, bool vtk, bool wind) {
  if (exporting()) return false;
  if (!state_.scene || !state_.scene->domain) {
    state_.status = "open a valid surface or case file before exporting";
    return false;
  }
  if (dir.empty()) {
    state_.status = "export: choose an output folder";
    return false;
  }
  MeshJob job;
  job.config = state_.config;
  job.output_dir = dir;
  job.write_vtk = vtk;
  if (wind) job.config.wind.enabled = true;
  export_.reset();  // a finished job: its thread has ended
  export_ = std::make_unique<ExportJob>(std::move(job));
  state_.exporting = AppState::ExportView{};
  state_.exporting.running = true;
  state_.exporting.wind = job.config.wind.enabled;
  state_.exporting.dir = dir;
  state_.status = "exporting into " + dir + "...";
  return true;
}

void Controller::cancel_export() {
  if (export_) export_->cancel();
}

void Controller::poll() {
  if (open_future_.valid() &&
      open_future_.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
    LoadResult r;
    try {
      r = open_future_.get();
    } catch (const std::exception& e) {  // a loader that throws despite its contract
      r = {};
      r.error =
          std::string("internal error while opening ") + state_.opening.path + ": " + e.what();
    }
    finish_open(state_.opening.path, std::move(r));
  }
  if (export_ && state_.exporting.running) {
    const auto st = export_->status();
    auto& e = state_.exporting;
    e.stage = st.stage;
    e.detail = st.detail;
    if (st.done) {
      e.running = false;
      e.done = true;
      e.ok = st.ok;
      e.error = st.error;
      e.summary = st.summary;
      state_.status = st.ok ? "exported " + st.summary : "export failed: " + st.error;
    }
  }
  adopt_slice_results();
  if (mesh_job_ && state_.mesh.running) {
    const auto st = mesh_job_->status();
    auto& m = state_.mesh;
    m.stage = st.stage;
    m.fraction = st.fraction;
    if (st.done) {
      m.running = false;
      m.error = st.error;
      if (st.ok) {
        m.built = st.mesh;
        ++m.version;
        state_.slice.enabled = true;
        recompute_slice();
        state_.status = "Voronoi mesh: " + m.built->summary();
      } else {
        state_.status = "Voronoi mesh failed: " + st.error;
      }
    }
  }
  retiring_jobs_.erase(std::remove_if(retiring_jobs_.begin(), retiring_jobs_.end(),
                                      [](const auto& j) { return j->status().done; }),
                       retiring_jobs_.end());
  // Ended workers are destroyed here (their threads are done: no waiting).
  retiring_.erase(std::remove_if(retiring_.begin(), retiring_.end(),
                                 [](const auto& w) { return w->stopped(); }),
                  retiring_.end());
  if (!worker_) return;
  auto items = worker_->take_published();
  auto& r = state_.refinement;
  if (!items.empty()) {
    for (auto& i : items) r.history.push_back(std::move(i));
    if (r.follow_latest) select_iteration(static_cast<int>(r.history.size()) - 1);
  }
  const auto st = worker_->status();
  r.running = st.busy;
  r.finished = st.finished;
  if (!st.error.empty() && r.error != st.error) {
    r.error = st.error;
    state_.status = "refinement stopped: " + st.error;
  }
}

bool Controller::refining() const {
  return state_.refinement.running;
}

void Controller::select_iteration(int index) {
  auto& r = state_.refinement;
  const int last = static_cast<int>(r.history.size()) - 1;
  index = std::clamp(index, -1, last);
  r.follow_latest = index == last;
  if (index == r.selected) return;
  r.selected = index;
  ++r.version;
  ++state_.style_version;
  if (const RefinementSnapshot* snap = r.shown()) {
    const auto& rep = snap->report;
    state_.status = "iteration " + std::to_string(rep.iteration) + " of " +
                    std::to_string(r.history.size()) + ": " + std::to_string(rep.triangles) +
                    " triangles, " + std::to_string(rep.uncovered_triangles) + " uncovered" +
                    (snap->converged ? " (converged)" : "");
  }
}

std::string Controller::set_parameter(const std::string& key, double value) {
  if (!std::isfinite(value)) return key + ": expected a finite number";
  CaseConfig edited = state_.config;
  const std::string patch_prefix = "patch.";
  if (key == "lipschitz") {
    edited.lipschitz = value;
  } else if (key == "deep_coverage_alpha") {
    edited.deep_coverage_alpha = value;
  } else if (key == "max_iterations") {
    edited.limits.max_iterations = static_cast<int>(value);
  } else if (key.rfind(patch_prefix, 0) == 0 &&
             key.find('.', patch_prefix.size()) != std::string::npos) {
    const auto dot = key.rfind('.');
    const std::string name = key.substr(patch_prefix.size(), dot - patch_prefix.size());
    const std::string field = key.substr(dot + 1);
    if (name != "*" && state_.scene) {
      const auto& names = state_.scene->surface.patch_names;
      if (std::find(names.begin(), names.end(), name) == names.end())
        return key + ": no patch named '" + name + "' in this scene";
    }
    PatchParams& p = name == "*"
                         ? edited.patch_defaults
                         : edited.patches.emplace(name, edited.params_for(name)).first->second;
    if (field == "max_triangle_area")
      p.max_triangle_area = value;
    else if (field == "sharp_angle_deg")
      p.sharp_angle_deg = value;
    else
      return key + ": unknown patch parameter '" + field + "' (max_triangle_area, sharp_angle_deg)";
  } else {
    return "unknown parameter '" + key +
           "' (lipschitz, deep_coverage_alpha, max_iterations, patch.NAME.max_triangle_area, "
           "patch.NAME.sharp_angle_deg)";
  }
  try {
    validate(edited);  // the case file's ranges (core/config/case_file.h)
  } catch (const CaseError& e) {
    return e.what();
  }
  state_.config = std::move(edited);
  // Radii and splits depend on every parameter: re-run from the input.
  // Back to where the user was: to convergence after a run, else as many
  // iterations as had been stepped.
  const bool had_run = worker_ != nullptr || !state_.refinement.history.empty();
  const bool run_again = last_was_run_;
  const long steps = std::max<long>(1, static_cast<long>(state_.refinement.history.size()));
  refine_reset();
  if (had_run) {
    if (run_again)
      refine_run();
    else
      refine_step(steps);
  }
  state_.status = "set " + key + " = " + std::to_string(value) +
                  (had_run ? "; refinement restarted from the input" : "");
  return {};
}

bool Controller::open(const std::string& path) {
  if (path.empty()) return finish_open(path, {});
  return finish_open(path, loader_(path));
}

bool Controller::open_async(const std::string& path) {
  if (state_.opening.running) {
    state_.status = "still opening " + state_.opening.path + "; wait for it before opening " +
                    (path.empty() ? std::string("another file") : path);
    return false;
  }
  if (path.empty()) return finish_open(path, {});
  state_.opening.running = true;
  state_.opening.path = path;
  state_.status = "opening " + path + " (reading, validating; raw City4CFD output is assembled)";
  // The loader never throws for a user mistake (load_scene catches); a copy
  // of it runs, so the controller may be destroyed meanwhile (the future's
  // destructor then waits for the read to end).
  open_future_ = std::async(std::launch::async, [loader = loader_, path] { return loader(path); });
  return true;
}

bool Controller::finish_open(const std::string& path, LoadResult r) {
  state_.opening.running = false;
  LoadFeedback feedback;
  feedback.path = path;
  if (path.empty()) {
    feedback.ok = false;
    feedback.error =
        "no file given: type a path to an OBJ, STL or OFF surface or a case file (.json)";
  } else {
    feedback.diagnostics = std::move(r.diagnostics);
    feedback.error = std::move(r.error);
    feedback.ok = r.scene != nullptr;
    feedback.rejected = std::move(r.rejected);
    if (r.scene) {
      adopt_scene(std::move(r.scene));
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
  return {"surface",         "wireframe", "cut_away", "spheres",
          "protected_edges", "uncovered", "seeds",    "slice"};
}

bool Controller::set_layer(std::string_view name, bool on) {
  auto& l = state_.layers;
  if (name == "surface")
    l.surface = on;
  else if (name == "wireframe")
    l.wireframe = on;
  else if (name == "cut_away")
    l.cut_away = on;
  else if (name == "spheres")
    l.spheres = on;
  else if (name == "protected_edges")
    l.protected_edges = on;
  else if (name == "uncovered")
    l.uncovered = on;
  else if (name == "seeds")
    l.seeds = on;
  else if (name == "slice")
    set_slice_enabled(on);
  else
    return false;
  return true;
}

void Controller::set_surface_alpha(float alpha) {
  state_.layers.surface_alpha = std::clamp(std::isfinite(alpha) ? alpha : 1.0f, 0.05f, 1.0f);
}

void Controller::set_sphere_alpha(float alpha) {
  state_.layers.sphere_alpha = std::clamp(std::isfinite(alpha) ? alpha : 1.0f, 0.02f, 1.0f);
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
  // The shown surface: the selected iteration's refined triangulation, else the input.
  const RefinementSnapshot* snap = state_.refinement.shown();
  const std::vector<Vec3>& points = snap ? snap->surface.vertices : state_.scene->surface.points;
  const std::vector<Triangle>& tris =
      snap ? snap->surface.triangles : state_.scene->surface.triangles;
  const std::vector<std::uint32_t>& patch =
      snap ? snap->surface.triangle_patch : state_.scene->surface.triangle_patch;
  colours.resize(tris.size());
  if (state_.colouring == SurfaceColouring::limiting_condition && snap) {
    // The condition of the triangle's smallest sphere: the one that decides
    // whether its three spheres meet (thesis §4.2.1).
    const auto& r = snap->surface.radius;
    for (std::size_t t = 0; t < tris.size(); ++t) {
      std::uint32_t v = tris[t][0];
      for (auto w : tris[t])
        if (r[w] < r[v]) v = w;
      const auto c = v < snap->condition.size() ? static_cast<std::size_t>(snap->condition[v]) : 0;
      colours[t] = render::kConditionPalette[c % render::kConditionPalette.size()];
    }
    return colours;
  }
  if (state_.colouring == SurfaceColouring::patch ||
      (state_.colouring != SurfaceColouring::triangle_area && !snap)) {
    for (std::size_t t = 0; t < tris.size(); ++t) colours[t] = render::patch_colour(patch[t]);
    return colours;
  }
  // Triangle area, or the mean sphere radius of its corners, on a log scale:
  // sizing spans orders of magnitude (thesis §4.1.2).
  std::vector<double> value(tris.size());
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t t = 0; t < tris.size(); ++t) {
    const auto& tri = tris[t];
    double v;
    if (state_.colouring == SurfaceColouring::triangle_area) {
      v = 0.5 * length(cross(points[tri[1]] - points[tri[0]], points[tri[2]] - points[tri[0]]));
    } else {
      const auto& r = snap->surface.radius;
      v = (r[tri[0]] + r[tri[1]] + r[tri[2]]) / 3.0;
    }
    value[t] = std::log10(std::max(v, 1e-300));
    lo = std::min(lo, value[t]);
    hi = std::max(hi, value[t]);
  }
  const double span = hi > lo ? hi - lo : 1.0;
  for (std::size_t t = 0; t < tris.size(); ++t)
    colours[t] = render::sequential_colour((value[t] - lo) / span);
  return colours;
}

// --- Voronoi mesh and slices ----------------------------------------------

bool Controller::build_mesh() {
  if (building_mesh()) return false;
  const auto& r = state_.refinement;
  std::shared_ptr<const RefinementSnapshot> snap;
  if (r.selected >= 0 && r.selected < static_cast<int>(r.history.size()))
    snap = r.history[static_cast<std::size_t>(r.selected)];
  else if (!r.history.empty())
    snap = r.history.back();
  if (!snap) {
    state_.status = "refine first: the Voronoi mesh is built from a refinement iteration";
    return false;
  }
  retire_mesh_job();  // a finished job (its thread has ended): destroyed in poll()
  mesh_job_ = std::make_unique<MeshBuildJob>(snap, state_.config);
  state_.mesh.running = true;
  state_.mesh.error.clear();
  state_.mesh.stage = "starting";
  state_.status =
      "building the Voronoi mesh of iteration " + std::to_string(snap->report.iteration) + "...";
  return true;
}

void Controller::cancel_mesh() {
  if (mesh_job_) mesh_job_->cancel();
}

void Controller::set_slice_enabled(bool on) {
  if (state_.slice.enabled == on) return;
  state_.slice.enabled = on;
  recompute_slice();
}

void Controller::set_slice_axis(int axis) {
  axis = std::clamp(axis, 0, 2);
  Vec3 n{0, 0, 0};
  n[axis] = 1;
  state_.slice.axis = axis;
  state_.slice.normal = n;
  recompute_slice();
}

bool Controller::set_slice_normal(const Vec3& normal) {
  if (!is_finite(normal) || !(length(normal) > 0)) return false;
  const Vec3 n = normalized(normal);
  state_.slice.normal = n;
  state_.slice.axis = 3;
  for (int a = 0; a < 3; ++a)
    if (std::abs(n[a]) == 1.0) state_.slice.axis = a;
  recompute_slice();
  return true;
}

void Controller::set_slice_offset(double offset) {
  if (!std::isfinite(offset)) return;
  state_.slice.offset = offset;
  recompute_slice();
}

void Controller::slice_range(double& lo, double& hi) const {
  lo = 0;
  hi = 1;
  if (!state_.scene) return;
  const BoundingBox& b = state_.scene->bbox;
  const Vec3 o = state_.scene->surface.origin;
  const Vec3 n = state_.slice.normal;
  lo = INFINITY;
  hi = -INFINITY;
  for (int i = 0; i < 8; ++i) {
    const Vec3 p{i & 1 ? b.max.x : b.min.x, i & 2 ? b.max.y : b.min.y, i & 4 ? b.max.z : b.min.z};
    const double d = dot(n, p + o);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
}

std::vector<Vec3> Controller::slice_outline() const {
  std::vector<Vec3> out;
  if (!state_.scene) return out;
  // The box as a one-cell mesh: its section is the outline (core/voronoi/slice.h).
  const BoundingBox& b = state_.scene->bbox;
  PolyMesh box;
  for (int i = 0; i < 8; ++i)
    box.points.push_back(
        {i & 1 ? b.max.x : b.min.x, i & 2 ? b.max.y : b.min.y, i & 4 ? b.max.z : b.min.z});
  box.face_points = {0, 2, 3, 1, 4, 5, 7, 6, 0, 1, 5, 4, 2, 6, 7, 3, 0, 4, 6, 2, 1, 3, 7, 5};
  box.face_offsets = {0, 4, 8, 12, 16, 20, 24};
  box.owner.assign(6, 0);
  box.patches.push_back({"box", "patch", 0, 6});
  box.cell_count = 1;
  const Vec3 n = state_.slice.normal;
  const MeshSlice s =
      slice_mesh(box, {n, state_.slice.offset - dot(n, state_.scene->surface.origin)});
  if (s.size() == 1) out = s.points;
  return out;
}

void Controller::drag_slice(float dx_px, float dy_px, int width, int height) {
  if (!state_.scene || width <= 0 || height <= 0) return;
  const OrbitCamera& cam = state_.camera;
  const glm::mat4 vp =
      cam.projection(static_cast<float>(width) / static_cast<float>(height)) * cam.view();
  // The plane's point nearest the view target, and one step along the normal, on screen.
  const Vec3 n = state_.slice.normal;
  const Vec3 shift = state_.scene->shift + state_.scene->surface.origin;
  const Vec3 target{cam.target.x, cam.target.y, cam.target.z};
  const double off_scene = state_.slice.offset - dot(n, shift);
  const Vec3 p0 = target - n * (dot(n, target) - off_scene);
  const double step = std::max(0.1 * static_cast<double>(cam.scene_radius), 1e-9);
  auto screen = [&](const Vec3& p) {
    glm::vec4 c = vp * glm::vec4(static_cast<float>(p.x), static_cast<float>(p.y),
                                 static_cast<float>(p.z), 1.0f);
    return glm::vec2(c.x / c.w * 0.5f * static_cast<float>(width),
                     -c.y / c.w * 0.5f * static_cast<float>(height));
  };
  const glm::vec2 along = screen(p0 + n * step) - screen(p0);
  const float len2 = glm::dot(along, along);
  if (!(len2 > 4.0f)) return;  // the normal points at the eye: no direction on screen
  const double moved = static_cast<double>(glm::dot(glm::vec2(dx_px, dy_px), along) / len2) * step;
  set_slice_offset(state_.slice.offset + moved);
}

void Controller::set_slice_mode(SliceMode mode) {
  if (state_.slice.mode == mode) return;
  state_.slice.mode = mode;
  recompute_slice();
}

void Controller::set_cell_measure(CellMeasure measure) {
  if (state_.slice.measure == measure) return;
  state_.slice.measure = measure;
  recompute_slice();
}

void Controller::set_cell_threshold(double value) {
  if (!std::isfinite(value)) return;
  state_.slice.threshold = std::max(value, 0.0);
  recompute_slice();
}

double Controller::cell_measure(std::size_t c) const {
  const BuiltMesh* m = state_.mesh.built.get();
  if (!m || c >= m->mesh.cell_count) return 0;
  switch (state_.slice.measure) {
    case CellMeasure::non_orthogonality:
      return m->cell_non_orthogonality_deg[c];
    case CellMeasure::skewness:
      return m->cell_skewness[c];
    case CellMeasure::volume:
      return m->cell_volume[c];
  }
  return 0;
}

void Controller::recompute_slice() {
  SliceView& sl = state_.slice;
  ++sl.version;
  MeshSlice previous = std::move(sl.polygons);
  sl.polygons = MeshSlice{};
  sl.cells_behind.clear();
  const BuiltMesh* m = state_.mesh.built.get();
  const bool async =
      sl.enabled && m && sl.mode == SliceMode::polygons && m->mesh.cell_count >= async_slice_cells_;
  if (!async) {
    if (slice_worker_) slice_worker_->drop_pending();
    slice_request_ = slice_shown_ = 0;
  }
  if (!sl.enabled || !m) return;
  const SlicePlane plane{sl.normal, sl.offset - dot(sl.normal, m->mesh.origin)};
  if (async) {
    // Off the UI thread; the section drawn stays until this one is done,
    // unless it was cut from another mesh.
    if (!slice_worker_) slice_worker_ = std::make_unique<SliceWorker>();
    if (requested_mesh_version_ != state_.mesh.version) {
      slice_worker_->drop_pending();  // a section in progress is of the old mesh
      slice_shown_ = slice_request_;
      requested_mesh_version_ = state_.mesh.version;
    }
    if (polygons_mesh_version_ == state_.mesh.version) sl.polygons = std::move(previous);
    slice_request_ = slice_worker_->request(state_.mesh.built, plane);
  } else if (sl.mode == SliceMode::polygons) {
    sl.polygons = m->slice_index ? m->slice_index->slice(plane) : slice_mesh(m->mesh, plane);
    polygons_mesh_version_ = state_.mesh.version;
  } else {
    // A cell is behind when its centroid is (what one sees looking along the normal).
    for (std::size_t c = 0; c < m->mesh.cell_count; ++c)
      if (plane.signed_distance(m->cell_centre[c]) < 0 &&
          (sl.threshold <= 0 || cell_measure(c) >= sl.threshold))
        sl.cells_behind.push_back(static_cast<std::uint32_t>(c));
  }
  // One colour scale for the whole mesh, so moving the plane keeps colours
  // comparable; it depends only on the mesh and the measure, not the plane.
  if (scale_valid_ && scale_mesh_version_ == state_.mesh.version && scale_measure_ == sl.measure)
    return;
  scale_valid_ = true;
  scale_mesh_version_ = state_.mesh.version;
  scale_measure_ = sl.measure;
  double lo = INFINITY, hi = -INFINITY;
  sl.measure_log = sl.measure == CellMeasure::volume;
  for (std::size_t c = 0; c < m->mesh.cell_count; ++c) {
    double v = cell_measure(c);
    if (sl.measure_log) v = std::log10(std::max(v, 1e-300));
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (sl.measure != CellMeasure::volume) lo = 0;  // angles and skewness: 0 is perfect
  sl.measure_lo = std::isfinite(lo) ? lo : 0;
  sl.measure_hi = std::isfinite(hi) && hi > sl.measure_lo ? hi : sl.measure_lo + 1;
}

void Controller::adopt_slice_results() {
  if (!slice_worker_ || slice_request_ == slice_shown_) return;
  std::optional<SliceWorker::Result> r = slice_worker_->take();
  // Requests are numbered in order and dropped when the mesh or the mode
  // changes (recompute_slice), so any section still arriving is of the shown
  // mesh and newer than the one drawn.
  if (!r || r->request <= slice_shown_) return;
  state_.slice.polygons = std::move(r->polygons);
  polygons_mesh_version_ = state_.mesh.version;
  slice_shown_ = r->request;
  ++state_.slice.version;
}

void Controller::wait_for_slice() {
  if (!slice_worker_) return;
  while (slicing()) {
    slice_worker_->wait_idle();
    const std::uint64_t before = slice_shown_;
    adopt_slice_results();
    if (slice_shown_ == before && !slice_worker_->busy()) break;  // dropped meanwhile
  }
}

// --- Camera views ------------------------------------------------------------

std::string Controller::views_file() const {
  return state_.scene ? state_.scene->source + ".views.json" : std::string();
}

namespace {
nlohmann::json read_views(const std::string& path, std::string& error) {
  std::ifstream in(path);
  if (!in) return nlohmann::json::object();
  try {
    nlohmann::json j = nlohmann::json::parse(in);
    if (!j.is_object()) throw std::runtime_error("not a JSON object");
    return j;
  } catch (const std::exception& e) {
    error = path + ": not a views file (" + e.what() + "); delete it or fix it";
    return nlohmann::json::object();
  }
}
}  // namespace

void Controller::read_view_names() {
  view_names_.clear();
  std::string error;
  const nlohmann::json j = read_views(views_file(), error);
  if (j.contains("views") && j["views"].is_object())
    for (const auto& [name, v] : j["views"].items()) view_names_.push_back(name);
}

void Controller::retire_mesh_job() {
  if (!mesh_job_) return;
  mesh_job_->cancel();
  retiring_jobs_.push_back(std::move(mesh_job_));
}

std::string Controller::save_view(const std::string& name) {
  if (!state_.scene) return "open a case first";
  if (name.empty()) return "a view needs a name";
  std::string error;
  const std::string path = views_file();
  nlohmann::json j = read_views(path, error);
  if (!error.empty()) return error;
  // User coordinates, so the view fits the case whatever the scene shift.
  const Vec3 shift = state_.scene->shift + state_.scene->surface.origin;
  const OrbitCamera& c = state_.camera;
  j["views"][name] = {
      {"target", {c.target.x + shift.x, c.target.y + shift.y, c.target.z + shift.z}},
      {"distance", c.distance},
      {"yaw_deg", c.yaw_deg},
      {"pitch_deg", c.pitch_deg},
      {"fov_deg", c.fov_deg}};
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    out << j.dump(2) << "\n";
    if (!out) return "cannot write " + tmp + " (is the case folder writable?)";
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) return "cannot write " + path;
  read_view_names();
  state_.status = "saved view '" + name + "' in " + path;
  return {};
}

std::string Controller::restore_view(const std::string& name) {
  if (!state_.scene) return "open a case first";
  std::string error;
  const std::string path = views_file();
  const nlohmann::json j = read_views(path, error);
  if (!error.empty()) return error;
  if (!j.contains("views") || !j["views"].contains(name))
    return "no view named '" + name + "' in " + path;
  try {
    const auto& v = j["views"][name];
    const Vec3 shift = state_.scene->shift + state_.scene->surface.origin;
    OrbitCamera c = state_.camera;
    const auto& t = v.at("target");
    c.target = glm::vec3(static_cast<float>(t.at(0).get<double>() - shift.x),
                         static_cast<float>(t.at(1).get<double>() - shift.y),
                         static_cast<float>(t.at(2).get<double>() - shift.z));
    c.distance = v.at("distance").get<float>();
    c.yaw_deg = v.at("yaw_deg").get<float>();
    c.pitch_deg = v.at("pitch_deg").get<float>();
    c.fov_deg = v.value("fov_deg", c.fov_deg);
    if (!(c.distance > 0) || !std::isfinite(c.distance) || !(c.fov_deg > 1 && c.fov_deg < 170))
      return path + ": view '" + name + "' has an invalid distance or field of view";
    c.orbit(0, 0);  // clamps the pitch
    state_.camera = c;
  } catch (const std::exception& e) {
    return path + ": view '" + name + "' is incomplete (" + e.what() + ")";
  }
  state_.status = "restored view '" + name + "'";
  return {};
}

void Controller::frame_box(const BoundingBox& box) {
  const OrbitCamera keep = state_.camera;
  state_.camera.fit(box);
  // Keep the viewing direction and the depth range of the whole scene.
  state_.camera.yaw_deg = keep.yaw_deg;
  state_.camera.pitch_deg = keep.pitch_deg;
  state_.camera.fov_deg = keep.fov_deg;
  state_.camera.scene_radius = keep.scene_radius;
}

void Controller::frame_selection() {
  if (!state_.scene) return;
  const Vec3 shift = state_.scene->shift;
  BoundingBox box;
  const PickInfo& p = state_.pick;
  const RefinementSnapshot* snap = state_.refinement.shown();
  if (p.hit) {
    const Vec3 origin = snap ? snap->surface.origin : state_.scene->surface.origin;
    const Vec3 at = p.point - origin - shift;
    double r = 0;
    if (p.sphere && snap) {
      r = p.radius;
    } else {
      const auto& pts = snap ? snap->surface.vertices : state_.scene->surface.points;
      const auto& tris = snap ? snap->surface.triangles : state_.scene->surface.triangles;
      if (p.triangle < tris.size())
        for (auto v : tris[p.triangle]) box.add(pts[v] - shift);
    }
    box.add(at - Vec3{r, r, r});
    box.add(at + Vec3{r, r, r});
  } else if (!state_.slice.polygons.points.empty()) {
    for (const Vec3& q : state_.slice.polygons.points) box.add(q - shift);
  } else {
    fit();
    return;
  }
  // Never closer than a small part of the scene (a single point has no size).
  const double min_half = 0.02 * state_.scene->bbox.diagonal();
  const Vec3 c = box.center();
  box.add(c - Vec3{min_half, min_half, min_half});
  box.add(c + Vec3{min_half, min_half, min_half});
  frame_box(box);
  state_.status = p.hit ? "framed the picked " + std::string(p.sphere ? "sphere" : "triangle")
                        : "framed the slice";
}

}  // namespace urbanvoro::gui
