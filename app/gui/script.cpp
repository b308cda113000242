#include "app/gui/script.h"

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace urbanvoro::gui {
namespace {

struct VerbSpec {
  std::size_t min_args, max_args;
  const char* usage;
};

const std::map<std::string, VerbSpec>& verbs() {
  static const std::map<std::string, VerbSpec> v = {
      {"open", {1, 1, "open PATH"}},
      {"layer", {2, 2, "layer NAME on|off"}},
      {"colour", {1, 1, "colour patch|area|radius|condition"}},
      {"patch", {2, 2, "patch NAME on|off"}},
      {"alpha", {1, 1, "alpha A"}},
      {"camera", {1, 3, "camera fit | camera orbit YAW PITCH | camera zoom FACTOR"}},
      {"size", {1, 1, "size WxH"}},
      {"screenshot", {1, 2, "screenshot PNG [ui]"}},
      {"quit", {0, 0, "quit"}},
      {"step", {0, 1, "step [N]"}},
      {"run", {0, 0, "run"}},
      {"reset", {0, 0, "reset"}},
      {"set", {2, 2, "set KEY VALUE"}},
      {"iteration", {1, 1, "iteration INDEX|last|input"}},
      {"sphere_alpha", {1, 1, "sphere_alpha A"}},
      {"show_invalid", {0, 0, "show_invalid"}},
      {"export", {1, 3, "export DIR [vtk] [wind]"}},
      {"pick", {2, 2, "pick X Y (pixels of a screenshot of the current size)"}},
      {"mesh", {0, 0, "mesh"}},
      {"slice", {1, 5, "slice on|off | slice x|y|z OFFSET | slice normal NX NY NZ OFFSET"}},
      {"slice_mode", {1, 1, "slice_mode polygons|cells"}},
      {"cell_colour", {1, 1, "cell_colour non_orthogonality|skewness|volume"}},
      {"cell_threshold", {1, 1, "cell_threshold VALUE (cells mode: only cells at or above it)"}},
      {"slice_drag", {2, 2, "slice_drag DX DY (pixels of a screenshot of the current size)"}},
      {"slice_dump", {1, 1, "slice_dump FILE.csv"}},
      {"view", {1, 2, "view save NAME | view restore NAME | view frame"}},
  };
  return v;
}

bool parse_on_off(const std::string& s, bool& on) {
  if (s == "on" || s == "true" || s == "1") return on = true, true;
  if (s == "off" || s == "false" || s == "0") return on = false, true;
  return false;
}

float parse_float(const std::string& s, bool& ok) {
  try {
    std::size_t used = 0;
    const float v = std::stof(s, &used);
    ok = used == s.size();
    return v;
  } catch (const std::exception&) {
    ok = false;
    return 0;
  }
}

}  // namespace

std::string write_slice_csv(const AppState& state, const std::string& path) {
  const MeshSlice& s = state.slice.polygons;
  if (!state.mesh.built) return "no Voronoi mesh: run `mesh` first";
  std::ofstream out(path);
  if (!out) return "cannot write " + path;
  // User coordinates, like every other file the program writes.
  const Vec3 o = state.mesh.built->mesh.origin;
  out.precision(17);
  out << "# polygon,cell,area,x,y,z (one row per polygon corner)\n";
  for (std::size_t i = 0; i < s.size(); ++i)
    for (std::uint32_t k = s.offsets[i]; k < s.offsets[i + 1]; ++k)
      out << i << "," << s.cell[i] << "," << s.area(i) << "," << s.points[k].x + o.x << ","
          << s.points[k].y + o.y << "," << s.points[k].z + o.z << "\n";
  out.flush();
  return out ? std::string() : "cannot write " + path;
}

void parse_size(const std::string& text, int& width, int& height) {
  const auto x = text.find('x');
  bool ok = x != std::string::npos && x > 0 && x + 1 < text.size();
  if (ok) {
    try {
      std::size_t uw = 0, uh = 0;
      width = std::stoi(text.substr(0, x), &uw);
      height = std::stoi(text.substr(x + 1), &uh);
      ok = uw == x && uh == text.size() - x - 1 && width > 0 && height > 0 && width <= 16384 &&
           height <= 16384;
    } catch (const std::exception&) {
      ok = false;
    }
  }
  if (!ok)
    throw std::invalid_argument("size '" + text +
                                "' is not WIDTHxHEIGHT in pixels (1..16384), e.g. 640x480");
}

std::vector<ScriptCommand> parse_script(const std::string& text, const std::string& filename) {
  std::vector<ScriptCommand> out;
  std::istringstream in(text);
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    ScriptCommand c;
    c.line = number;
    if (!(words >> c.verb)) continue;
    for (std::string w; words >> w;) c.args.push_back(w);
    const auto it = verbs().find(c.verb);
    const std::string where = filename + ":" + std::to_string(number) + ": ";
    if (it == verbs().end()) {
      std::string known;
      for (const auto& [name, spec] : verbs()) known += (known.empty() ? "" : ", ") + name;
      throw ScriptError(where + "unknown command '" + c.verb + "'; known commands: " + known);
    }
    if (c.args.size() < it->second.min_args || c.args.size() > it->second.max_args)
      throw ScriptError(where + "'" + c.verb + "' takes: " + it->second.usage);
    out.push_back(std::move(c));
  }
  return out;
}

ScriptRunner::ScriptRunner(std::vector<ScriptCommand> commands, std::filesystem::path base_dir,
                           Controller& controller, ScriptHost& host)
    : commands_(std::move(commands)),
      base_dir_(std::move(base_dir)),
      controller_(controller),
      host_(host) {}

std::string ScriptRunner::resolve(const std::string& path) const {
  const std::filesystem::path p(path);
  return p.is_absolute() || base_dir_.empty() ? path : (base_dir_ / p).string();
}

void ScriptRunner::fail(const ScriptCommand& c, const std::string& what) const {
  throw ScriptError("script line " + std::to_string(c.line) + ": " + c.verb + ": " + what);
}

bool ScriptRunner::step() {
  controller_.poll();
  // step / run / set wait for the engine before the next command runs, so
  // that a screenshot shows the iterations asked for.
  if (waiting_ &&
      (controller_.refining() || controller_.exporting() || controller_.building_mesh()))
    return true;
  waiting_ = false;
  if (!controller_.state().refinement.error.empty()) refinement_failed_ = true;
  if (done()) return false;
  const ScriptCommand& c = commands_[next_++];
  const auto& a = c.args;
  bool on = false, ok = true;
  if (c.verb == "open") {
    if (!controller_.open(resolve(a[0]))) ++failed_opens_;
  } else if (c.verb == "layer") {
    if (!parse_on_off(a[1], on)) fail(c, "expected on or off, got '" + a[1] + "'");
    if (!controller_.set_layer(a[0], on)) {
      std::string known;
      for (const auto& n : Controller::layer_names()) known += " " + n;
      fail(c, "unknown layer '" + a[0] + "'; layers:" + known);
    }
  } else if (c.verb == "colour") {
    if (a[0] == "patch")
      controller_.set_colouring(SurfaceColouring::patch);
    else if (a[0] == "area")
      controller_.set_colouring(SurfaceColouring::triangle_area);
    else if (a[0] == "radius")
      controller_.set_colouring(SurfaceColouring::sphere_radius);
    else if (a[0] == "condition")
      controller_.set_colouring(SurfaceColouring::limiting_condition);
    else
      fail(c, "expected patch, area, radius or condition, got '" + a[0] + "'");
  } else if (c.verb == "patch") {
    if (!parse_on_off(a[1], on)) fail(c, "expected on or off, got '" + a[1] + "'");
    if (!controller_.set_patch_visible(a[0], on)) fail(c, "no patch named '" + a[0] + "'");
  } else if (c.verb == "alpha") {
    const float v = parse_float(a[0], ok);
    if (!ok || !(v > 0 && v <= 1)) fail(c, "expected an opacity in (0, 1], got '" + a[0] + "'");
    controller_.set_surface_alpha(v);
  } else if (c.verb == "camera") {
    if (a[0] == "fit" && a.size() == 1) {
      controller_.fit();
    } else if (a[0] == "orbit" && a.size() == 3) {
      bool ok2 = true;
      const float yaw = parse_float(a[1], ok), pitch = parse_float(a[2], ok2);
      if (!ok || !ok2) fail(c, "expected camera orbit YAW PITCH in degrees");
      controller_.set_view_angles(yaw, pitch);
    } else if (a[0] == "zoom" && a.size() == 2) {
      const float f = parse_float(a[1], ok);
      if (!ok || !(f > 0)) fail(c, "expected camera zoom FACTOR > 0 (< 1 moves closer)");
      controller_.zoom(f);
    } else {
      fail(c, "expected camera fit | camera orbit YAW PITCH | camera zoom FACTOR");
    }
  } else if (c.verb == "size") {
    try {
      parse_size(a[0], width_, height_);
    } catch (const std::invalid_argument& e) {
      fail(c, e.what());
    }
  } else if (c.verb == "screenshot") {
    if (a.size() == 2 && a[1] != "ui") fail(c, "expected screenshot PNG [ui]");
    controller_.wait_for_slice();  // a script sees the section of the plane it set
    host_.screenshot(resolve(a[0]), width_, height_, a.size() == 2);
  } else if (c.verb == "step") {
    long n = 1;
    if (!a.empty()) {
      const float f = parse_float(a[0], ok);
      if (!ok || f < 1 || f != static_cast<float>(static_cast<long>(f)))
        fail(c, "expected a whole number of iterations >= 1, got '" + a[0] + "'");
      n = static_cast<long>(f);
    }
    if (!controller_.refine_step(n)) fail(c, controller_.state().status);
    waiting_ = true;
  } else if (c.verb == "run") {
    if (!controller_.refine_run()) fail(c, controller_.state().status);
    waiting_ = true;
  } else if (c.verb == "reset") {
    controller_.refine_reset();
  } else if (c.verb == "set") {
    double v = 0;
    try {
      std::size_t used = 0;
      v = std::stod(a[1], &used);
      ok = used == a[1].size();
    } catch (const std::exception&) {
      ok = false;
    }
    if (!ok) fail(c, "expected a number, got '" + a[1] + "'");
    const std::string err = controller_.set_parameter(a[0], v);
    if (!err.empty()) fail(c, err);
    waiting_ = true;
  } else if (c.verb == "iteration") {
    const int last = static_cast<int>(controller_.state().refinement.history.size()) - 1;
    if (a[0] == "last") {
      controller_.select_iteration(last);
    } else if (a[0] == "input") {
      controller_.select_iteration(-1);
    } else {
      const float f = parse_float(a[0], ok);
      if (!ok || f < 0 || f > static_cast<float>(last))
        fail(c, "expected an index 0.." + std::to_string(last) + ", last or input");
      controller_.select_iteration(static_cast<int>(f));
    }
  } else if (c.verb == "sphere_alpha") {
    const float v = parse_float(a[0], ok);
    if (!ok || !(v > 0 && v <= 1)) fail(c, "expected an opacity in (0, 1], got '" + a[0] + "'");
    controller_.set_sphere_alpha(v);
  } else if (c.verb == "export") {
    bool vtk = false, wind = false;
    for (std::size_t i = 1; i < a.size(); ++i) {
      if (a[i] == "vtk")
        vtk = true;
      else if (a[i] == "wind")
        wind = true;
      else
        fail(c, "expected export DIR [vtk] [wind], got '" + a[i] + "'");
    }
    if (!controller_.export_mesh(resolve(a[0]), vtk, wind)) fail(c, controller_.state().status);
    waiting_ = true;
    exports_ += 1;
  } else if (c.verb == "mesh") {
    if (!controller_.build_mesh()) fail(c, controller_.state().status);
    waiting_ = true;
    meshes_ += 1;
  } else if (c.verb == "slice") {
    auto number = [&](const std::string& s) {
      try {
        std::size_t used = 0;
        const double v = std::stod(s, &used);
        if (used == s.size() && std::isfinite(v)) return v;
      } catch (const std::exception&) {
      }
      fail(c, "expected a number, got '" + s + "'");
    };
    if (a.size() == 1 && parse_on_off(a[0], on)) {
      controller_.set_slice_enabled(on);
    } else if (a.size() == 2 && (a[0] == "x" || a[0] == "y" || a[0] == "z")) {
      controller_.set_slice_axis(a[0][0] - 'x');
      controller_.set_slice_offset(number(a[1]));
      controller_.set_slice_enabled(true);
    } else if (a.size() == 5 && a[0] == "normal") {
      if (!controller_.set_slice_normal({number(a[1]), number(a[2]), number(a[3])}))
        fail(c, "the normal must not be zero");
      controller_.set_slice_offset(number(a[4]));
      controller_.set_slice_enabled(true);
    } else {
      fail(c, "expected slice on|off | slice x|y|z OFFSET | slice normal NX NY NZ OFFSET");
    }
  } else if (c.verb == "slice_mode") {
    if (a[0] == "polygons")
      controller_.set_slice_mode(SliceMode::polygons);
    else if (a[0] == "cells")
      controller_.set_slice_mode(SliceMode::cells);
    else
      fail(c, "expected polygons or cells, got '" + a[0] + "'");
  } else if (c.verb == "cell_colour") {
    if (a[0] == "non_orthogonality")
      controller_.set_cell_measure(CellMeasure::non_orthogonality);
    else if (a[0] == "skewness")
      controller_.set_cell_measure(CellMeasure::skewness);
    else if (a[0] == "volume")
      controller_.set_cell_measure(CellMeasure::volume);
    else
      fail(c, "expected non_orthogonality, skewness or volume, got '" + a[0] + "'");
  } else if (c.verb == "cell_threshold") {
    const float v = parse_float(a[0], ok);
    if (!ok || !(v >= 0)) fail(c, "expected a value >= 0, got '" + a[0] + "'");
    controller_.set_cell_threshold(v);
  } else if (c.verb == "slice_drag") {
    bool ok2 = true;
    const float dx = parse_float(a[0], ok), dy = parse_float(a[1], ok2);
    if (!ok || !ok2) fail(c, "expected slice_drag DX DY in pixels");
    controller_.drag_slice(dx, dy, width_, height_);
  } else if (c.verb == "slice_dump") {
    controller_.wait_for_slice();
    const std::string err = write_slice_csv(controller_.state(), resolve(a[0]));
    if (!err.empty()) fail(c, err);
  } else if (c.verb == "view") {
    if (a[0] == "frame" && a.size() == 1) {
      controller_.frame_selection();
    } else if ((a[0] == "save" || a[0] == "restore") && a.size() == 2) {
      const std::string err =
          a[0] == "save" ? controller_.save_view(a[1]) : controller_.restore_view(a[1]);
      if (!err.empty()) fail(c, err);
    } else {
      fail(c, "expected view save NAME | view restore NAME | view frame");
    }
  } else if (c.verb == "pick") {
    bool ok2 = true;
    const float x = parse_float(a[0], ok), y = parse_float(a[1], ok2);
    if (!ok || !ok2) fail(c, "expected pick X Y in pixels");
    controller_.wait_for_slice();
    controller_.pick(x, y, width_, height_);
    picks_.push_back(controller_.state().pick.describe());
  } else if (c.verb == "show_invalid") {
    if (!controller_.show_rejected()) fail(c, "the last open did not reject an invalid surface");
  } else if (c.verb == "quit") {
    next_ = commands_.size();
    controller_.request_quit();
    return false;
  }
  return !done() || waiting_;  // a last step / run / export still finishes
}

}  // namespace urbanvoro::gui
