#include "render/renderer.h"

#include <stb/stb_image_write.h>

#include <cstring>
#include <stdexcept>

namespace urbanvoro::render {

Renderer::Renderer() {
  if (epoxy_gl_version() < 33)
    throw GlError("OpenGL 3.3 core is needed, this context offers " +
                  std::to_string(epoxy_gl_version() / 10) + "." +
                  std::to_string(epoxy_gl_version() % 10));
  surface_ = Program("surface.vert", "surface.frag");
  sphere_ = Program("sphere.vert", "sphere.frag");
  lines_ = Program("lines.vert", "lines.frag");
  GLfloat range[2] = {1, 1};
  glGetFloatv(GL_ALIASED_LINE_WIDTH_RANGE, range);
  max_line_width_ = range[1];
}

std::string Renderer::describe_context() {
  auto str = [](GLenum e) {
    const GLubyte* s = glGetString(e);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
  };
  return "OpenGL " + str(GL_VERSION) + " on " + str(GL_RENDERER);
}

void Renderer::begin_frame(const View& view, Rgba8 bg) const {
  glViewport(view.x, view.y, view.width, view.height);
  glClearColor(bg[0] / 255.0f, bg[1] / 255.0f, bg[2] / 255.0f, 1.0f);
  glClearDepth(1.0);
  glDepthMask(GL_TRUE);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDisable(GL_CULL_FACE);  // culling is per fragment (gl_FrontFacing) so it can be toggled
}

void Renderer::draw(const SurfaceLayer& layer, const View& view, const SurfaceStyle& s) const {
  if (layer.vertex_count() == 0) return;
  surface_.use();
  surface_.set("u_view", view.view);
  surface_.set("u_proj", view.proj);
  surface_.set("u_cull_outward", s.cull_outward ? 1 : 0);
  surface_.set("u_wireframe", s.wireframe ? 1 : 0);
  surface_.set("u_wire_colour", s.wire_colour);
  surface_.set("u_wire_width", s.wire_width);
  surface_.set("u_alpha", s.alpha);
  const bool blend = s.alpha < 1.0f;
  if (blend) {
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
  }
  if (s.overlay) {
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(-1.0f, -4.0f);
  }
  glBindVertexArray(layer.vao());
  glDrawArrays(GL_TRIANGLES, 0, layer.vertex_count());
  glBindVertexArray(0);
  glDisable(GL_POLYGON_OFFSET_FILL);
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
}

void Renderer::draw(const SphereLayer& layer, const View& view, const SphereStyle& s) const {
  if (layer.count() == 0) return;
  sphere_.use();
  sphere_.set("u_view", view.view);
  sphere_.set("u_proj", view.proj);
  sphere_.set("u_alpha", s.alpha);
  sphere_.set("u_radius_scale", s.radius_scale);
  sphere_.set("u_cull_outward", s.cull_outward ? 1 : 0);
  const bool blend = s.alpha < 1.0f;
  if (blend) {
    // Transparent spheres: blended without depth writes, so the surface and
    // the opaque layers drawn before stay visible through them.
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
  }
  glBindVertexArray(layer.vao());
  glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, layer.count());
  glBindVertexArray(0);
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
}

void Renderer::draw(const LineLayer& layer, const View& view, float width) const {
  if (layer.vertex_count() == 0) return;
  lines_.use();
  lines_.set("u_view", view.view);
  lines_.set("u_proj", view.proj);
  glLineWidth(width < max_line_width_ ? width : max_line_width_);
  glBindVertexArray(layer.vao());
  glDrawArrays(GL_LINES, 0, layer.vertex_count());
  glBindVertexArray(0);
  glLineWidth(1.0f);
}

OffscreenTarget::OffscreenTarget(int width, int height) : width_(width), height_(height) {
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
  if (width <= 0 || height <= 0 || width > max_size || height > max_size)
    throw GlError("screenshot size " + std::to_string(width) + "x" + std::to_string(height) +
                  " is outside 1.." + std::to_string(max_size) + " pixels");
  glGenFramebuffers(1, &fbo_);
  glGenRenderbuffers(1, &colour_);
  glGenRenderbuffers(1, &depth_);
  glBindRenderbuffer(GL_RENDERBUFFER, colour_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glBindRenderbuffer(GL_RENDERBUFFER, depth_);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, colour_);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    throw GlError("offscreen framebuffer incomplete (status " + std::to_string(status) + ")");
}

OffscreenTarget::~OffscreenTarget() {
  glDeleteFramebuffers(1, &fbo_);
  glDeleteRenderbuffers(1, &colour_);
  glDeleteRenderbuffers(1, &depth_);
}

void OffscreenTarget::bind() const {
  glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
}
void OffscreenTarget::unbind() {
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

std::vector<std::uint8_t> OffscreenTarget::read_rgba() const {
  bind();
  auto px = read_framebuffer_rgba(width_, height_);
  return px;
}

std::vector<std::uint8_t> read_framebuffer_rgba(int width, int height) {
  const std::size_t row = static_cast<std::size_t>(width) * 4;
  std::vector<std::uint8_t> px(row * static_cast<std::size_t>(height));
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
  // GL's origin is bottom-left; images are stored top row first.
  std::vector<std::uint8_t> tmp(row);
  for (int y = 0; y < height / 2; ++y) {
    std::uint8_t* a = px.data() + row * static_cast<std::size_t>(y);
    std::uint8_t* b = px.data() + row * static_cast<std::size_t>(height - 1 - y);
    std::memcpy(tmp.data(), a, row);
    std::memcpy(a, b, row);
    std::memcpy(b, tmp.data(), row);
  }
  for (std::size_t i = 3; i < px.size(); i += 4) px[i] = 255;  // an opaque image
  return px;
}

void write_png(const std::string& path, int width, int height,
               const std::vector<std::uint8_t>& rgba) {
  if (!stbi_write_png(path.c_str(), width, height, 4, rgba.data(), width * 4))
    throw std::runtime_error("cannot write PNG " + path +
                             " (does the folder exist and is it writable?)");
}

}  // namespace urbanvoro::render
