#pragma once
// Draws layers with a fixed set of programs (compiled once, on creation).
#include <epoxy/gl.h>

#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "render/layers.h"
#include "render/program.h"

namespace urbanvoro::render {

struct View {
  glm::mat4 view{1.0f};
  glm::mat4 proj{1.0f};
  int x = 0, y = 0;           // viewport origin in the framebuffer (pixels)
  int width = 1, height = 1;  // viewport size (pixels)
};

struct SurfaceStyle {
  bool wireframe = false;
  bool cull_outward = false;  // cut away faces whose outward normal faces the eye
  float alpha = 1.0f;
  float wire_width = 1.0f;
  glm::vec3 wire_colour{0.05f, 0.05f, 0.05f};
  /// Draw in front of coplanar geometry (overlays such as uncovered triangles).
  bool overlay = false;
};

struct SphereStyle {
  float alpha = 1.0f;
  bool cull_outward = false;  // hide spheres whose normal faces the eye (see SurfaceStyle)
  float radius_scale = 1.0f;
};

class Renderer {
 public:
  /// Needs a current OpenGL >= 3.3 core context; throws GlError otherwise.
  Renderer();
  /// Clears the whole bound framebuffer to the background colour and sets the viewport.
  void begin_frame(const View& view, Rgba8 background = kBackground) const;
  void draw(const SurfaceLayer& layer, const View& view, const SurfaceStyle& style) const;
  void draw(const SphereLayer& layer, const View& view, const SphereStyle& style) const;
  void draw(const LineLayer& layer, const View& view, float width = 1.5f) const;
  /// "4.5 (Core Profile) Mesa 22.3.6" and the renderer name, for the log.
  static std::string describe_context();

 private:
  Program surface_, sphere_, lines_;
  float max_line_width_ = 1.0f;
};

/// An offscreen framebuffer of exactly width × height pixels (colour + depth).
class OffscreenTarget {
 public:
  OffscreenTarget(int width, int height);
  ~OffscreenTarget();
  OffscreenTarget(const OffscreenTarget&) = delete;
  OffscreenTarget& operator=(const OffscreenTarget&) = delete;
  void bind() const;
  static void unbind();
  /// RGBA8 pixels, top row first.
  std::vector<std::uint8_t> read_rgba() const;
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  int width_, height_;
  GLuint fbo_ = 0, colour_ = 0, depth_ = 0;
};

/// Reads the currently bound framebuffer's pixels (top row first).
std::vector<std::uint8_t> read_framebuffer_rgba(int width, int height);

/// Writes RGBA8 pixels (top row first) as PNG; throws std::runtime_error with
/// the path when the file cannot be written.
void write_png(const std::string& path, int width, int height,
               const std::vector<std::uint8_t>& rgba);

}  // namespace urbanvoro::render
