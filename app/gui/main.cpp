// urbanvoro-gui — the interactive inspection GUI (issue 6). GLFW window,
// Dear ImGui panels over the Controller, urbanvoro_render for the 3D view.
//   urbanvoro-gui [INPUT] [--screenshot PNG --size WxH [--ui]] [--script FILE]
#include <epoxy/gl.h>
// GLFW after the loader, and without its own GL header.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>

#include "app/gui/controller.h"
#include "app/gui/panels.h"
#include "app/gui/scene_view.h"
#include "app/gui/script.h"
#include "render/renderer.h"

namespace {

using namespace urbanvoro;
using namespace urbanvoro::gui;

enum ExitCode : int {
  kExitOk = 0,
  kExitInternal = 1,
  kExitUsage = 2,         // bad arguments or script
  kExitInvalidInput = 3,  // the input could not be opened
  kExitNoDisplay = 4,     // no display / no usable OpenGL
};

std::string g_glfw_error;
void on_glfw_error(int code, const char* what) {
  g_glfw_error = std::string(what) + " (GLFW error " + std::to_string(code) + ")";
}

struct Mouse {
  bool dragging_orbit = false, dragging_pan = false, dragging_slice = false;
  double x = 0, y = 0;
  bool was_left = false, click_candidate = false;
  double press_x = 0, press_y = 0;
};

/// The window, its GL context and ImGui; torn down in reverse order.
class App : public ScriptHost {
 public:
  App(Controller& controller, bool visible, int width, int height) : controller_(controller) {
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
    glfwWindowHint(GLFW_SCALE_TO_MONITOR, GLFW_TRUE);  // HiDPI: window size in screen units
    window_ = glfwCreateWindow(width, height, "UrbanVoro", nullptr, nullptr);
    if (!window_) throw render::GlError("cannot create an OpenGL 3.3 core window: " + g_glfw_error);
    glfwMakeContextCurrent(window_);
    glfwSwapInterval(1);
    view_ = std::make_unique<SceneView>();
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // the layout is fixed; no imgui.ini litter
    ImGui::StyleColorsDark();
    float xscale = 1, yscale = 1;
    glfwGetWindowContentScale(window_, &xscale, &yscale);
    if (xscale > 1.01f) {
      ImGui::GetStyle().ScaleAllSizes(xscale);
      ImGui::GetIO().FontGlobalScale = xscale;
    }
    // Our callbacks first: ImGui's GLFW backend chains to callbacks installed before it.
    glfwSetWindowUserPointer(window_, this);
    glfwSetDropCallback(window_, [](GLFWwindow* w, int count, const char** paths) {
      auto* app = static_cast<App*>(glfwGetWindowUserPointer(w));
      if (count > 0) app->controller_.open_async(paths[0]);
    });
    glfwSetScrollCallback(window_, [](GLFWwindow* w, double dx, double dy) {
      (void)dx;
      auto* app = static_cast<App*>(glfwGetWindowUserPointer(w));
      if (!ImGui::GetIO().WantCaptureMouse)
        app->controller_.zoom(static_cast<float>(std::pow(0.85, dy)));
    });
    glfwSetKeyCallback(window_, [](GLFWwindow* w, int key, int, int action, int) {
      auto* app = static_cast<App*>(glfwGetWindowUserPointer(w));
      if (action != GLFW_PRESS || ImGui::GetIO().WantCaptureKeyboard) return;
      if (key == GLFW_KEY_F) app->controller_.fit();
      if (key == GLFW_KEY_S) app->controller_.frame_selection();
      if (key == GLFW_KEY_W)
        app->controller_.set_layer("wireframe", !app->controller_.state().layers.wireframe);
    });
    ImGui_ImplGlfw_InitForOpenGL(window_, true);
    ImGui_ImplOpenGL3_Init("#version 330 core");
  }
  ~App() override {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    view_.reset();
    glfwDestroyWindow(window_);
  }

  /// Renders one frame (scene + panels) into an offscreen target of exactly
  /// width × height pixels and writes it as PNG.
  void screenshot(const std::string& png, int width, int height, bool with_ui) override {
    if (with_ui) {
      // ImGui lays out against the window size, so the window takes the image size.
      glfwSetWindowSize(window_, width, height);
      glfwPollEvents();
    }
    render::OffscreenTarget target(width, height);
    view_->sync(controller_);
    // Auto-sized ImGui windows need a few frames to settle their layout.
    const int frames = with_ui ? 3 : 1;
    for (int i = 0; i < frames; ++i) {
      target.bind();
      view_->draw(controller_.state(), width, height, with_ui ? panel_margin() : 0);
      if (with_ui) render_ui(width, height);
    }
    const auto pixels = target.read_rgba();
    render::OffscreenTarget::unbind();
    render::write_png(png, width, height, pixels);
    std::cerr << "urbanvoro-gui: wrote " << png << " (" << width << "x" << height << ")\n";
  }

  /// The interactive loop; `script` (may be null) runs one command per frame.
  int run(ScriptRunner* script) {
    while (!glfwWindowShouldClose(window_) && !controller_.state().quit_requested) {
      if (script) {
        if (!script->step()) break;  // a script ends the session when it is done
        glfwPollEvents();
        if (controller_.refining()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
      } else {
        // Idle without spinning; wake often while the engine publishes
        // iterations or a cross-section is being cut.
        glfwWaitEventsTimeout(controller_.refining() || controller_.slicing() ? 0.02 : 0.1);
        controller_.poll();
      }
      handle_mouse_and_keys();
      int fw = 0, fh = 0;
      glfwGetFramebufferSize(window_, &fw, &fh);
      if (fw == 0 || fh == 0) continue;  // minimised
      view_->sync(controller_);
      render::OffscreenTarget::unbind();
      view_->draw(controller_.state(), fw, fh, panel_margin());
      render_ui(fw, fh);
      glfwSwapBuffers(window_);
    }
    return kExitOk;
  }

 private:
  /// Framebuffer pixels covered by the side panel (HiDPI-aware).
  int panel_margin() const {
    float xs = 1, ys = 1;
    glfwGetWindowContentScale(window_, &xs, &ys);
    int fw = 0, fh = 0, ww = 0, wh = 0;
    glfwGetFramebufferSize(window_, &fw, &fh);
    glfwGetWindowSize(window_, &ww, &wh);
    const float px_per_unit = ww > 0 ? static_cast<float>(fw) / static_cast<float>(ww) : 1.0f;
    return static_cast<int>((kPanelWidth * std::max(xs, 1.0f) + 20.0f) * px_per_unit);
  }

  void render_ui(int fw, int fh) {
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    draw_panels(controller_);
    ImGui::Render();
    glViewport(0, 0, fw, fh);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  }

  void handle_mouse_and_keys() {
    const ImGuiIO& io = ImGui::GetIO();
    double x = 0, y = 0;
    glfwGetCursorPos(window_, &x, &y);
    const double dx = x - mouse_.x, dy = y - mouse_.y;
    mouse_.x = x;
    mouse_.y = y;
    const bool left = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
    const bool right = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS ||
                       glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
    const bool shift = glfwGetKey(window_, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS;
    // Ctrl + left drag moves the slice plane along its normal.
    const bool ctrl = glfwGetKey(window_, GLFW_KEY_LEFT_CONTROL) == GLFW_PRESS ||
                      glfwGetKey(window_, GLFW_KEY_RIGHT_CONTROL) == GLFW_PRESS;
    // A click (press and release without moving) picks what is under the cursor.
    if (left && !mouse_.was_left && !io.WantCaptureMouse) {
      mouse_.press_x = x;
      mouse_.press_y = y;
      mouse_.click_candidate = true;
    }
    if (left && (std::abs(x - mouse_.press_x) > 3 || std::abs(y - mouse_.press_y) > 3))
      mouse_.click_candidate = false;
    if (!left && mouse_.was_left && mouse_.click_candidate) {
      mouse_.click_candidate = false;
      int fw = 0, fh = 0, ww = 0, wh = 0;
      glfwGetFramebufferSize(window_, &fw, &fh);
      glfwGetWindowSize(window_, &ww, &wh);
      const double sx = ww > 0 ? static_cast<double>(fw) / ww : 1.0;
      const double sy = wh > 0 ? static_cast<double>(fh) / wh : 1.0;
      const int margin = panel_margin();
      const render::View v = view_->make_view(controller_.state(), fw, fh, margin);
      controller_.pick(static_cast<float>(x * sx - v.x), static_cast<float>(y * sy), v.width,
                       v.height);
    }
    mouse_.was_left = left;
    if (!left) mouse_.dragging_orbit = mouse_.dragging_slice = false;
    if (left && ctrl && !io.WantCaptureMouse && controller_.state().slice.enabled)
      mouse_.dragging_slice = true;
    if (mouse_.dragging_slice) {
      int fw = 0, fh = 0, ww = 0, wh0 = 0;
      glfwGetFramebufferSize(window_, &fw, &fh);
      glfwGetWindowSize(window_, &ww, &wh0);
      const double sx = ww > 0 ? static_cast<double>(fw) / ww : 1.0;
      const render::View v = view_->make_view(controller_.state(), fw, fh, panel_margin());
      controller_.drag_slice(static_cast<float>(dx * sx), static_cast<float>(dy * sx), v.width,
                             v.height);
      mouse_.click_candidate = false;
      return;
    }
    if (!right && !(left && shift)) mouse_.dragging_pan = false;
    if (!io.WantCaptureMouse) {
      if (left && !shift) mouse_.dragging_orbit = true;
      if (right || (left && shift)) mouse_.dragging_pan = true;
    }
    int wh = 0, ww = 0;
    glfwGetWindowSize(window_, &ww, &wh);
    if (mouse_.dragging_pan)
      controller_.pan(static_cast<float>(dx), static_cast<float>(dy), wh);
    else if (mouse_.dragging_orbit)
      controller_.orbit(static_cast<float>(-dx * 0.4), static_cast<float>(dy * 0.4));
  }

  Controller& controller_;
  GLFWwindow* window_ = nullptr;
  std::unique_ptr<SceneView> view_;
  Mouse mouse_;
};

int run_gui(int argc, char** argv) {
  CLI::App cli{"urbanvoro-gui: inspect UrbanVoro inputs, refinement and meshes"};
  std::string input, screenshot, size = "1280x800", script_file;
  bool with_ui = false;
  cli.add_option("INPUT", input, "OBJ / STL / OFF surface to open");
  cli.add_option(
      "--screenshot", screenshot,
      "render one frame of INPUT with the default layers and camera into PNG, then exit");
  cli.add_option("--size", size, "screenshot size WxH in pixels (default 1280x800)");
  cli.add_flag("--ui", with_ui, "include the panels in --screenshot");
  cli.add_option("--script", script_file, "replay the commands in FILE (see app/gui/script.h)");
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return cli.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  int width = 0, height = 0;
  try {
    parse_size(size, width, height);
  } catch (const std::invalid_argument& e) {
    std::cerr << "urbanvoro-gui: --size: " << e.what() << "\n";
    return kExitUsage;
  }
  if (!screenshot.empty() && input.empty()) {
    std::cerr << "urbanvoro-gui: --screenshot needs an INPUT file to show\n";
    return kExitUsage;
  }
  std::vector<ScriptCommand> commands;
  if (!script_file.empty()) {
    std::ifstream in(script_file);
    if (!in) {
      std::cerr << "urbanvoro-gui: cannot read script " << script_file << "\n";
      return kExitUsage;
    }
    std::stringstream text;
    text << in.rdbuf();
    try {
      commands = parse_script(text.str(), script_file);
    } catch (const ScriptError& e) {
      std::cerr << "urbanvoro-gui: " << e.what() << "\n";
      return kExitUsage;
    }
  }

  AppState state;
  Controller controller(state);
  // Read the input before opening a window: a bad file is reported the same
  // way with or without a display.
  if (!input.empty() && !controller.open(input) && !screenshot.empty()) {
    std::cerr << "urbanvoro-gui: " << state.status << "\n";
    for (const auto& d : state.last_load.diagnostics.items)
      std::cerr << "  " << to_string(d.severity) << ": " << d.kind << ": " << d.message << "\n";
    return kExitInvalidInput;
  }

  glfwSetErrorCallback(on_glfw_error);
  if (!glfwInit()) {
    std::cerr << "urbanvoro-gui: cannot open a window: "
              << (g_glfw_error.empty() ? "GLFW failed to start" : g_glfw_error)
              << "\nIs there a display? Set DISPLAY, or run under `xvfb-run -a urbanvoro-gui ...`;"
                 " for headless work use the CLI (`urbanvoro check`, `urbanvoro mesh`).\n";
    return kExitNoDisplay;
  }
  int code = kExitOk;
  try {
    const bool headless = !screenshot.empty();
    App app(controller, !headless, headless ? width : 1280, headless ? height : 800);
    std::cerr << "urbanvoro-gui: " << render::Renderer::describe_context() << "\n";
    if (headless) {
      app.screenshot(screenshot, width, height, with_ui);
    } else if (!commands.empty()) {
      const auto base = std::filesystem::path(script_file).parent_path();
      ScriptRunner runner(std::move(commands), base, controller, app);
      try {
        code = app.run(&runner);
      } catch (const ScriptError& e) {
        std::cerr << "urbanvoro-gui: " << e.what() << "\n";
        code = kExitUsage;
      }
      for (const auto& p : runner.picks()) std::cout << "pick: " << p << "\n";
      if (code == kExitOk && runner.meshes() > 0 && !state.mesh.built) {
        std::cerr << "urbanvoro-gui: Voronoi mesh failed: " << state.mesh.error << "\n";
        code = kExitInternal;
      }
      if (code == kExitOk && runner.exports() > 0 && !state.exporting.ok) {
        std::cerr << "urbanvoro-gui: export failed: " << state.exporting.error << "\n";
        code = kExitInternal;
      }
      if (code == kExitOk && runner.refinement_failed()) {
        std::cerr << "urbanvoro-gui: refinement failed: " << state.refinement.error << "\n";
        code = kExitInternal;
      }
      if (code == kExitOk && runner.failed_opens() > 0) {
        std::cerr << "urbanvoro-gui: " << runner.failed_opens()
                  << " open command(s) failed: " << state.status << "\n";
        code = kExitInvalidInput;
      }
    } else {
      code = app.run(nullptr);
    }
  } catch (const render::GlError& e) {
    std::cerr << "urbanvoro-gui: OpenGL: " << e.what()
              << "\nThe GUI needs OpenGL 3.3 core (Mesa llvmpipe provides it under xvfb-run).\n";
    code = kExitNoDisplay;
  }
  glfwTerminate();
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run_gui(argc, argv);
  } catch (const std::bad_alloc&) {
    std::cerr << "urbanvoro-gui: out of memory\n";
    return kExitInternal;
  } catch (const std::exception& e) {
    std::cerr << "urbanvoro-gui: internal error: " << e.what()
              << "\nThis is a bug in UrbanVoro; please report it with the input.\n";
    return kExitInternal;
  }
}
