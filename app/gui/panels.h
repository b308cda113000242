#pragma once
// Thin ImGui panels: they read AppState and call the Controller, nothing else.
#include "app/gui/controller.h"

namespace urbanvoro::gui {

/// Draws every panel for one frame (between ImGui::NewFrame and ImGui::Render).
void draw_panels(Controller& controller);

}  // namespace urbanvoro::gui
