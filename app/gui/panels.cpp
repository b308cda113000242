#include "app/gui/panels.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <cstdio>

namespace urbanvoro::gui {
namespace {

ImVec4 to_imgui(render::Rgba8 c) {
  return ImVec4(c[0] / 255.f, c[1] / 255.f, c[2] / 255.f, 1.f);
}

void open_panel(Controller& ctl, AppState& st) {
  ImGui::SetNextItemWidth(-70);
  const bool enter = ImGui::InputTextWithHint("##path", "path to .obj / .stl / .off",
                                              &st.path_field, ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::SameLine();
  if (ImGui::Button("Open") || enter) ctl.open_path_field();
  if (!st.recent_files.empty()) {
    ImGui::SetNextItemWidth(-70);
    if (ImGui::BeginCombo("Recent", st.recent_files.front().c_str())) {
      std::string chosen;
      for (const auto& r : st.recent_files)
        if (ImGui::Selectable(r.c_str())) chosen = r;
      ImGui::EndCombo();
      if (!chosen.empty()) {
        st.path_field = chosen;
        ctl.open(chosen);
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
  int colouring = st.colouring == SurfaceColouring::patch ? 0 : 1;
  ImGui::TextUnformatted("Colour by");
  ImGui::SameLine();
  if (ImGui::RadioButton("patch", &colouring, 0)) ctl.set_colouring(SurfaceColouring::patch);
  ImGui::SameLine();
  if (ImGui::RadioButton("triangle area", &colouring, 1))
    ctl.set_colouring(SurfaceColouring::triangle_area);
  if (ImGui::Button("Fit view (F)")) ctl.fit();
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
  if (st.colouring == SurfaceColouring::triangle_area) {
    ImGui::TextUnformatted("triangle area (log scale): small");
    for (int i = 0; i <= 8; ++i) {
      ImGui::SameLine(0, 0);
      ImGui::ColorButton("##ramp", to_imgui(render::sequential_colour(i / 8.0)),
                         ImGuiColorEditFlags_NoTooltip, ImVec2(12, 12));
    }
    ImGui::SameLine();
    ImGui::TextUnformatted("large");
  }
}

void diagnostics_window(AppState& st) {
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
  for (const auto& d : f.diagnostics.items) {
    const ImVec4 colour = d.severity == Severity::error     ? ImVec4(1, 0.4f, 0.4f, 1)
                          : d.severity == Severity::warning ? ImVec4(1, 0.8f, 0.3f, 1)
                                                            : ImVec4(0.7f, 0.8f, 1, 1);
    ImGui::TextColored(colour, "%s: %s (%zu)", to_string(d.severity), d.kind.c_str(), d.count);
    ImGui::TextWrapped("%s", d.message.c_str());
    for (const auto& w : d.where) {
      ImGui::BulletText("%s%s%s face %lld", w.source.c_str(), w.patch.empty() ? "" : " patch ",
                        w.patch.c_str(), static_cast<long long>(w.face));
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
  ImGui::SetNextWindowSize(ImVec2(kPanelWidth * ImGui::GetIO().FontGlobalScale, 0),
                           ImGuiCond_FirstUseEver);
  if (ImGui::Begin("UrbanVoro")) {
    if (ImGui::CollapsingHeader("Open", ImGuiTreeNodeFlags_DefaultOpen)) open_panel(ctl, st);
    if (ImGui::CollapsingHeader("Layers", ImGuiTreeNodeFlags_DefaultOpen)) layers_panel(ctl, st);
    if (ImGui::CollapsingHeader("Patches", ImGuiTreeNodeFlags_DefaultOpen)) legend_panel(ctl, st);
  }
  ImGui::End();
  diagnostics_window(st);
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
