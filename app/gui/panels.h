#pragma once
// Thin ImGui panels: they read AppState and call the Controller, nothing else.
#include "app/gui/controller.h"

namespace urbanvoro::gui {

/// Width of the side panel at scale 1 (the 3D view takes the rest of the window).
inline constexpr float kPanelWidth = 360.0f;

/// Draws every panel for one frame (between ImGui::NewFrame and ImGui::Render).
void draw_panels(Controller& controller);

}  // namespace urbanvoro::gui
