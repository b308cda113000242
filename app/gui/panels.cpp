#include "app/gui/panels.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace urbanvoro::gui {
namespace {

ImVec4 to_imgui(render::Rgba8 c) {
  return ImVec4(c[0] / 255.f, c[1] / 255.f, c[2] / 255.f, 1.f);
}
void condition_legend();
void ramp(const char* lo, const char* hi);

void open_panel(Controller& ctl, AppState& st) {
  ImGui::SetNextItemWidth(-70);
  const bool enter = ImGui::InputTextWithHint("##path", "path to .obj / .stl / .off",
                                              &st.path_field, ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::SameLine();
  if (st.opening.running) {
    // The window stays live while a large city is read and assembled.
    ImGui::TextDisabled("opening...");
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", st.opening.path.c_str());
  } else if (ImGui::Button("Open") || enter) {
    ctl.open_path_field();
  }
  if (!st.recent_files.empty()) {
    ImGui::SetNextItemWidth(-70);
    if (ImGui::BeginCombo("Recent", st.recent_files.front().c_str())) {
      std::string chosen;
      for (const auto& r : st.recent_files)
        if (ImGui::Selectable(r.c_str())) chosen = r;
      ImGui::EndCombo();
      if (!chosen.empty()) {
        st.path_field = chosen;
        ctl.open_async(chosen);
      }
    }
  }
}

void layers_panel(Controller& ctl, const AppState& st) {
  Layers l = st.layers;
  if (ImGui::Checkbox("Surface", &l.surface)) ctl.set_layer("surface", l.surface);
  ImGui::SameLine();
  if (ImGui::Checkbox("Wireframe", &l.wireframe)) ctl.set_layer("wireframe", l.wireframe);
  ImGui::SameLine();
  if (ImGui::Checkbox("Cut away", &l.cut_away)) ctl.set_layer("cut_away", l.cut_away);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("Hide faces whose outward normal faces you, to look into the domain");
  float alpha = l.surface_alpha;
  if (ImGui::SliderFloat("Opacity", &alpha, 0.05f, 1.0f)) ctl.set_surface_alpha(alpha);
  if (ImGui::Checkbox("Spheres", &l.spheres)) ctl.set_layer("spheres", l.spheres);
  ImGui::SameLine();
  if (ImGui::Checkbox("Protected", &l.protected_edges))
    ctl.set_layer("protected_edges", l.protected_edges);
  ImGui::SameLine();
  if (ImGui::Checkbox("Uncovered", &l.uncovered)) ctl.set_layer("uncovered", l.uncovered);
  ImGui::SameLine();
  if (ImGui::Checkbox("Seeds", &l.seeds)) ctl.set_layer("seeds", l.seeds);
  float salpha = l.sphere_alpha;
  if (ImGui::SliderFloat("Sphere opacity", &salpha, 0.02f, 1.0f)) ctl.set_sphere_alpha(salpha);
  int colouring = static_cast<int>(st.colouring);
  ImGui::TextUnformatted("Colour by");
  ImGui::SameLine();
  if (ImGui::RadioButton("patch", &colouring, 0)) ctl.set_colouring(SurfaceColouring::patch);
  ImGui::SameLine();
  if (ImGui::RadioButton("area", &colouring, 1)) ctl.set_colouring(SurfaceColouring::triangle_area);
  ImGui::SameLine();
  if (ImGui::RadioButton("radius", &colouring, 2))
    ctl.set_colouring(SurfaceColouring::sphere_radius);
  ImGui::SameLine();
  if (ImGui::RadioButton("limit", &colouring, 3))
    ctl.set_colouring(SurfaceColouring::limiting_condition);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("The condition that limited the smallest sphere of each triangle");
  if (st.refinement.shown()) {
    // Sphere legend: the condition that limited each radius (thesis §4.2.1).
    ImGui::TextUnformatted("Spheres by the condition that limited the radius:");
    condition_legend();
  }
  if (ImGui::Button("Fit view (F)")) ctl.fit();
  ImGui::SameLine();
  if (ImGui::Button("Frame selection (S)")) ctl.frame_selection();
}

void condition_legend() {
  static const char* names[] = {"sizing", "C1", "C2", "C3", "C4", "shrunk", "floor"};
  for (int i = 0; i < 7; ++i) {
    if (i > 0 && i != 4) ImGui::SameLine();  // two rows: the panel is narrow
    ImGui::ColorButton(names[i], to_imgui(render::kConditionPalette[i]), 0, ImVec2(10, 10));
    ImGui::SameLine(0, 2);
    ImGui::TextUnformatted(names[i]);
  }
}

void ramp(const char* lo, const char* hi) {
  ImGui::TextUnformatted(lo);
  for (int i = 0; i <= 8; ++i) {
    ImGui::SameLine(0, 0);
    ImGui::ColorButton("##ramp", to_imgui(render::sequential_colour(i / 8.0)),
                       ImGuiColorEditFlags_NoTooltip, ImVec2(12, 12));
  }
  ImGui::SameLine();
  ImGui::TextUnformatted(hi);
}

void slice_panel(Controller& ctl, const AppState& st) {
  if (!st.scene || !st.scene->domain) {
    ImGui::TextDisabled("Open a valid case to build and slice its Voronoi mesh.");
    return;
  }
  const MeshView& m = st.mesh;
  if (m.running) {
    ImGui::TextColored(ImVec4(0.6f, 0.9f, 1, 1), "building: %s", m.stage.c_str());
    if (m.fraction >= 0) {
      ImGui::SameLine();
      ImGui::ProgressBar(static_cast<float>(m.fraction), ImVec2(100, 0));
    }
    ImGui::SameLine();
    if (ImGui::Button("Cancel##mesh")) ctl.cancel_mesh();
  } else {
    if (ImGui::Button("Build Voronoi mesh")) ctl.build_mesh();
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("Interior sites, Voronoi cells and their quality for the shown iteration");
  }
  if (!m.error.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", m.error.c_str());
  if (!m.built) return;
  ImGui::TextWrapped("%s", m.built->summary().c_str());
  const SliceView& sl = st.slice;
  bool on = sl.enabled;
  if (ImGui::Checkbox("Slice", &on)) ctl.set_slice_enabled(on);
  ImGui::SameLine();
  int axis = sl.axis;
  for (int a = 0; a < 4; ++a) {
    ImGui::SameLine();
    if (ImGui::RadioButton(a == 0 ? "x" : a == 1 ? "y" : a == 2 ? "z" : "free", &axis, a) && a < 3)
      ctl.set_slice_axis(a);
  }
  if (axis == 3) {
    double n[3] = {sl.normal.x, sl.normal.y, sl.normal.z};
    ImGui::SetNextItemWidth(-80);
    if (ImGui::InputScalarN("normal", ImGuiDataType_Double, n, 3, nullptr, nullptr, "%.3f",
                            ImGuiInputTextFlags_EnterReturnsTrue))
      ctl.set_slice_normal({n[0], n[1], n[2]});
  }
  double lo = 0, hi = 1;
  ctl.slice_range(lo, hi);
  double offset = sl.offset;
  ImGui::SetNextItemWidth(-80);
  if (ImGui::SliderScalar("offset", ImGuiDataType_Double, &offset, &lo, &hi, "%.3f"))
    ctl.set_slice_offset(offset);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Or Ctrl + drag in the view");
  int mode = static_cast<int>(sl.mode);
  if (ImGui::RadioButton("cut polygons", &mode, 0)) ctl.set_slice_mode(SliceMode::polygons);
  ImGui::SameLine();
  if (ImGui::RadioButton("cells behind", &mode, 1)) ctl.set_slice_mode(SliceMode::cells);
  int measure = static_cast<int>(sl.measure);
  ImGui::TextUnformatted("Colour by");
  ImGui::SameLine();
  if (ImGui::RadioButton("non-orth.", &measure, 0))
    ctl.set_cell_measure(CellMeasure::non_orthogonality);
  ImGui::SameLine();
  if (ImGui::RadioButton("skewness", &measure, 1)) ctl.set_cell_measure(CellMeasure::skewness);
  ImGui::SameLine();
  if (ImGui::RadioButton("volume", &measure, 2)) ctl.set_cell_measure(CellMeasure::volume);
  char a[32], b[32];
  const double vlo = sl.measure_log ? std::pow(10.0, sl.measure_lo) : sl.measure_lo;
  const double vhi = sl.measure_log ? std::pow(10.0, sl.measure_hi) : sl.measure_hi;
  std::snprintf(a, sizeof a, "%.3g", vlo);
  std::snprintf(b, sizeof b, "%.3g%s", vhi,
                sl.measure == CellMeasure::non_orthogonality ? " deg"
                : sl.measure_log                             ? " (log)"
                                                             : "");
  ramp(a, b);
  if (sl.mode == SliceMode::cells) {
    double t = sl.threshold, zero = 0, top = vhi;
    ImGui::SetNextItemWidth(-80);
    if (ImGui::SliderScalar("at least", ImGuiDataType_Double, &t, &zero, &top, "%.3g"))
      ctl.set_cell_threshold(t);
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("Show only the cells this bad or worse");
  }
  if (sl.enabled) {
    if (sl.mode == SliceMode::polygons)
      ImGui::Text("%zu cut polygons%s", sl.polygons.size(),
                  ctl.slicing() ? " (cutting at the new offset...)" : "");
    else
      ImGui::Text("%zu cells behind the plane", sl.cells_behind.size());
  }
}

void views_panel(Controller& ctl, const AppState& st) {
  if (!st.scene) return;
  static std::string name = "view1", message;
  ImGui::SetNextItemWidth(140);
  ImGui::InputText("##viewname", &name);
  ImGui::SameLine();
  if (ImGui::Button("Save view")) {
    message = ctl.save_view(name);
  }
  for (const auto& v : ctl.view_names()) {
    if (ImGui::Button(("Restore " + v).c_str())) message = ctl.restore_view(v);
    ImGui::SameLine();
  }
  ImGui::NewLine();
  ImGui::TextDisabled("%s", ctl.views_file().c_str());
  if (!message.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", message.c_str());
}

void legend_panel(Controller& ctl, const AppState& st) {
  if (!st.scene) {
    ImGui::TextDisabled("Nothing loaded. Open a file above or drop one on the window.");
    return;
  }
  const Scene& s = *st.scene;
  ImGui::Text("%s", s.source.c_str());
  ImGui::Text("%zu points, %zu triangles%s", s.surface.points.size(), s.surface.triangles.size(),
              s.validated ? ", valid" : "");
  if (ImGui::BeginTable("patches", 4, ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg)) {
    ImGui::TableSetupColumn("show", ImGuiTableColumnFlags_WidthFixed);
    ImGui::TableSetupColumn("patch", ImGuiTableColumnFlags_WidthStretch);
    ImGui::TableSetupColumn("faces");
    ImGui::TableSetupColumn("area");
    ImGui::TableHeadersRow();
    for (std::size_t p = 0; p < s.patches.size(); ++p) {
      ImGui::PushID(static_cast<int>(p));
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      bool on = p < st.patch_visible.size() && st.patch_visible[p];
      if (ImGui::Checkbox("##vis", &on)) ctl.set_patch_visible(p, on);
      ImGui::TableNextColumn();
      if (st.colouring == SurfaceColouring::patch) {
        ImGui::ColorButton("##c", to_imgui(render::patch_colour(p)), ImGuiColorEditFlags_NoTooltip,
                           ImVec2(12, 12));
        ImGui::SameLine();
      }
      ImGui::TextUnformatted(s.patches[p].name.c_str());
      ImGui::TableNextColumn();
      ImGui::Text("%zu", s.patches[p].faces);
      ImGui::TableNextColumn();
      ImGui::Text("%.4g", s.patches[p].area);
      ImGui::PopID();
    }
    ImGui::EndTable();
  }
  if (st.colouring == SurfaceColouring::limiting_condition && st.refinement.shown()) {
    ImGui::TextUnformatted("Surface: condition of the smallest corner sphere");
    condition_legend();
  } else if (st.colouring == SurfaceColouring::triangle_area ||
             (st.colouring == SurfaceColouring::sphere_radius && st.refinement.shown())) {
    ramp(st.colouring == SurfaceColouring::triangle_area ? "triangle area (log scale): small"
                                                         : "sphere radius (log scale): small",
         "large");
  }
}

void refinement_panel(Controller& ctl, const AppState& st) {
  const RefinementView& r = st.refinement;
  if (!st.scene || !st.scene->domain) {
    ImGui::TextDisabled("Open a valid surface or case file to refine it.");
    return;
  }
  static int n_steps = 10;
  if (ImGui::Button("Step")) ctl.refine_step(1);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(70);
  ImGui::InputInt("##n", &n_steps, 0, 0);
  if (n_steps < 1) n_steps = 1;
  ImGui::SameLine();
  if (ImGui::Button("Step N")) ctl.refine_step(n_steps);
  ImGui::SameLine();
  if (ImGui::Button("Run")) ctl.refine_run();
  ImGui::SameLine();
  if (ImGui::Button("Pause")) ctl.refine_pause();
  ImGui::SameLine();
  if (ImGui::Button("Cancel")) ctl.refine_cancel();
  ImGui::SameLine();
  if (ImGui::Button("Reset")) ctl.refine_reset();
  if (r.running)
    ImGui::TextColored(ImVec4(0.6f, 0.9f, 1, 1), "refining... (%zu iterations)", r.history.size());
  else if (!r.history.empty())
    ImGui::Text("%zu iterations%s", r.history.size(),
                r.history.back()->converged ? ", converged" : (r.finished ? ", stopped" : ""));
  if (!r.error.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", r.error.c_str());
  if (r.history.empty()) return;
  // Timeline: 0 is the input surface, k the k-th stored iteration.
  int shown = r.selected + 1;
  if (ImGui::SliderInt("Iteration", &shown, 0, static_cast<int>(r.history.size()),
                       shown == 0 ? "input" : "%d"))
    ctl.select_iteration(shown - 1);
  std::vector<float> uncovered, triangles;
  for (const auto& h : r.history) {
    uncovered.push_back(static_cast<float>(h->report.uncovered_triangles));
    triangles.push_back(static_cast<float>(h->report.triangles));
  }
  ImGui::PlotLines("uncovered", uncovered.data(), static_cast<int>(uncovered.size()), 0, nullptr,
                   0.0f, FLT_MAX, ImVec2(0, 50));
  ImGui::PlotLines("triangles", triangles.data(), static_cast<int>(triangles.size()), 0, nullptr,
                   0.0f, FLT_MAX, ImVec2(0, 50));
  if (ImGui::TreeNode("Per-iteration report")) {
    if (ImGui::BeginTable("iters", 7,
                          ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg |
                              ImGuiTableFlags_ScrollY | ImGuiTableFlags_SizingFixedFit,
                          ImVec2(0, 150))) {
      for (const char* h : {"it", "triangles", "uncovered", "split", "shrunk", "min r", "s"})
        ImGui::TableSetupColumn(h);
      ImGui::TableSetupScrollFreeze(0, 1);
      ImGui::TableHeadersRow();
      for (std::size_t i = 0; i < r.history.size(); ++i) {
        const IterationReport& rep = r.history[i]->report;
        ImGui::TableNextRow();
        ImGui::TableNextColumn();
        if (ImGui::Selectable(std::to_string(rep.iteration).c_str(),
                              static_cast<int>(i) == r.selected,
                              ImGuiSelectableFlags_SpanAllColumns))
          ctl.select_iteration(static_cast<int>(i));
        ImGui::TableNextColumn();
        ImGui::Text("%zu", rep.triangles);
        ImGui::TableNextColumn();
        ImGui::Text("%zu", rep.uncovered_triangles);
        ImGui::TableNextColumn();
        ImGui::Text("%zu", rep.split_triangles + rep.split_edges);
        ImGui::TableNextColumn();
        ImGui::Text("%zu", rep.shrunk_spheres);
        ImGui::TableNextColumn();
        ImGui::Text("%.3g", rep.min_radius);
        ImGui::TableNextColumn();
        ImGui::Text("%.2f", rep.seconds);
      }
      ImGui::EndTable();
    }
    ImGui::TreePop();
  }
  if (const RefinementSnapshot* snap = r.shown(); snap && !snap->non_converging.empty()) {
    ImGui::Text("Non-converging regions: %zu", snap->non_converging.size());
    for (std::size_t i = 0; i < snap->non_converging.size(); ++i) {
      const auto& reg = snap->non_converging[i];
      const std::string label = std::to_string(reg.triangles) + " triangles, " +
                                st.scene->surface.patch_names[reg.patch] + ", " +
                                to_string(reg.condition) + "##" + std::to_string(i);
      if (ImGui::Selectable(label.c_str())) ctl.fly_to(reg.center + st.scene->surface.origin);
    }
  }
}

void parameters_panel(Controller& ctl, const AppState& st) {
  if (!st.scene) return;
  static std::string error;
  const CaseConfig& c = st.config;
  auto edit = [&](const char* label, const std::string& key, double value, const char* fmt) {
    double v = value;
    ImGui::SetNextItemWidth(110);
    if (ImGui::InputDouble(label, &v, 0, 0, fmt, ImGuiInputTextFlags_EnterReturnsTrue) &&
        v != value)
      error = ctl.set_parameter(key, v);
  };
  edit("Lipschitz L", "lipschitz", c.lipschitz, "%.3g");
  edit("deep coverage alpha", "deep_coverage_alpha", c.deep_coverage_alpha, "%.3g");
  edit("max iterations", "max_iterations", c.limits.max_iterations, "%.0f");
  if (ImGui::BeginTable("params", 3, ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg)) {
    ImGui::TableSetupColumn("patch");
    ImGui::TableSetupColumn("max area (0 auto)");
    ImGui::TableSetupColumn("sharp angle");
    ImGui::TableHeadersRow();
    for (const auto& name : st.scene->surface.patch_names) {
      const PatchParams& p = c.params_for(name);
      ImGui::PushID(name.c_str());
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(name.c_str());
      ImGui::TableNextColumn();
      edit("##area", "patch." + name + ".max_triangle_area", p.max_triangle_area, "%.4g");
      ImGui::TableNextColumn();
      edit("##angle", "patch." + name + ".sharp_angle_deg", p.sharp_angle_deg, "%.3g");
      ImGui::PopID();
    }
    ImGui::EndTable();
  }
  if (!error.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", error.c_str());
}

void export_panel(Controller& ctl, const AppState& st) {
  static std::string dir = "out/gui";
  static bool vtk = false, wind = false;
  if (!st.scene || !st.scene->domain) {
    ImGui::TextDisabled("Open a valid surface or case file to export a mesh.");
    return;
  }
  ImGui::SetNextItemWidth(-60);
  ImGui::InputText("folder", &dir);
  ImGui::Checkbox("also mesh.vtu", &vtk);
  ImGui::SameLine();
  ImGui::Checkbox("wind case", &wind);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("A simpleFoam case next to the mesh: 0/, constant/, system/ (--wind-case)");
  const auto& e = st.exporting;
  if (!e.running) {
    if (ImGui::Button("Export polyMesh")) ctl.export_mesh(dir, vtk, wind);
  } else {
    if (ImGui::Button("Cancel export")) ctl.cancel_export();
    ImGui::Text("%s %s", e.stage.c_str(), e.detail.c_str());
  }
  if (e.done) {
    if (e.ok)
      ImGui::TextWrapped("Exported %s", e.summary.c_str());
    else
      ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", e.error.c_str());
  }
}

void diagnostics_window(Controller& ctl, AppState& st) {
  if (!st.show_diagnostics) return;
  ImGui::SetNextWindowSize(ImVec2(520, 260), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowPos(ImVec2(380, 10), ImGuiCond_FirstUseEver);
  if (!ImGui::Begin("Diagnostics", &st.show_diagnostics)) {
    ImGui::End();
    return;
  }
  const LoadFeedback& f = st.last_load;
  if (!f.ok) {
    ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "Could not open %s", f.path.c_str());
    if (st.scene) ImGui::TextDisabled("The previous scene stays loaded.");
  }
  if (!f.error.empty()) ImGui::TextWrapped("%s", f.error.c_str());
  if (f.rejected && (!st.scene || st.scene != f.rejected)) {
    if (ImGui::Button("Show the invalid surface (offending faces highlighted)"))
      ctl.show_rejected();
  }
  for (const auto& d : f.diagnostics.items) {
    const ImVec4 colour = d.severity == Severity::error     ? ImVec4(1, 0.4f, 0.4f, 1)
                          : d.severity == Severity::warning ? ImVec4(1, 0.8f, 0.3f, 1)
                                                            : ImVec4(0.7f, 0.8f, 1, 1);
    ImGui::TextColored(colour, "%s: %s (%zu)", to_string(d.severity), d.kind.c_str(), d.count);
    ImGui::TextWrapped("%s", d.message.c_str());
    for (std::size_t i = 0; i < d.where.size(); ++i) {
      const auto& w = d.where[i];
      std::string label = w.source + (w.patch.empty() ? "" : " patch " + w.patch);
      if (w.face >= 0) label += " face " + std::to_string(w.face);
      if (w.other_face >= 0) label += " / " + std::to_string(w.other_face);
      label += "##" + d.kind + std::to_string(i);
      // Click to fly there (only once the offending surface is on screen).
      if (ImGui::Selectable(label.c_str()) && w.has_point && st.scene && st.scene->source == f.path)
        ctl.fly_to(w.point);
    }
  }
  ImGui::End();
}

}  // namespace

void draw_panels(Controller& ctl) {
  // The panels change state only through the controller; the path field and
  // the diagnostics window's open flag are plain UI fields of AppState.
  AppState& st = const_cast<AppState&>(ctl.state());
  ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_FirstUseEver);
  const ImGuiViewport* main_vp = ImGui::GetMainViewport();
  // The panel spans the window's height; when the window is resized it follows.
  static float last_height = -1;
  const bool resized = main_vp->Size.y != last_height;
  last_height = main_vp->Size.y;
  ImGui::SetNextWindowSize(ImVec2(kPanelWidth * ImGui::GetIO().FontGlobalScale,
                                  main_vp->Size.y - 50 * ImGui::GetIO().FontGlobalScale),
                           resized ? ImGuiCond_Always : ImGuiCond_FirstUseEver);
  if (ImGui::Begin("UrbanVoro")) {
    if (ImGui::CollapsingHeader("Open", ImGuiTreeNodeFlags_DefaultOpen)) open_panel(ctl, st);
    if (ImGui::CollapsingHeader("Layers", ImGuiTreeNodeFlags_DefaultOpen)) layers_panel(ctl, st);
    if (ImGui::CollapsingHeader("Patches", ImGuiTreeNodeFlags_DefaultOpen)) legend_panel(ctl, st);
    if (ImGui::CollapsingHeader("Refinement", ImGuiTreeNodeFlags_DefaultOpen))
      refinement_panel(ctl, st);
    if (ImGui::CollapsingHeader("Parameters")) parameters_panel(ctl, st);
    if (ImGui::CollapsingHeader("Voronoi slice", ImGuiTreeNodeFlags_DefaultOpen))
      slice_panel(ctl, st);
    if (ImGui::CollapsingHeader("Export")) export_panel(ctl, st);
    if (ImGui::CollapsingHeader("Views")) views_panel(ctl, st);
    if (ImGui::CollapsingHeader("Pick (click in the view)", ImGuiTreeNodeFlags_DefaultOpen))
      ImGui::TextWrapped("%s", st.pick.describe().c_str());
  }
  ImGui::End();
  diagnostics_window(ctl, st);
  // Status line along the bottom edge.
  const ImGuiViewport* vp = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(ImVec2(vp->Pos.x, vp->Pos.y + vp->Size.y), ImGuiCond_Always,
                          ImVec2(0, 1));
  ImGui::SetNextWindowSize(ImVec2(vp->Size.x, 0));
  ImGui::Begin("##status", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove |
                   ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing);
  ImGui::TextUnformatted(st.status.empty() ? "ready" : st.status.c_str());
  ImGui::End();
}

}  // namespace urbanvoro::gui
