#include "render/layers.h"

#include <cassert>

namespace urbanvoro::render {

GlBuffers::GlBuffers(int buffer_count) : count_(buffer_count) {
  assert(buffer_count > 0 && buffer_count <= 4);
  glGenVertexArrays(1, &vao_);
  glGenBuffers(count_, buffers_.data());
}

GlBuffers::~GlBuffers() {
  glDeleteBuffers(count_, buffers_.data());
  glDeleteVertexArrays(1, &vao_);
}

namespace {

void push(std::vector<float>& out, const Vec3& p, const Vec3& shift) {
  out.push_back(static_cast<float>(p.x - shift.x));
  out.push_back(static_cast<float>(p.y - shift.y));
  out.push_back(static_cast<float>(p.z - shift.z));
}

template <class T>
void upload_buffer(GLuint buffer, const std::vector<T>& data) {
  glBindBuffer(GL_ARRAY_BUFFER, buffer);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(T)), data.data(),
               GL_STATIC_DRAW);
}

// Attribute 0: vec3 positions from buffer 0; attribute 1: normalized RGBA8 from buffer 1.
void bind_position_colour(const GlBuffers& gl, GLuint divisor) {
  glBindVertexArray(gl.vao());
  glBindBuffer(GL_ARRAY_BUFFER, gl.buffer(0));
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glVertexAttribDivisor(0, divisor);
  glBindBuffer(GL_ARRAY_BUFFER, gl.buffer(1));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, 0, nullptr);
  glVertexAttribDivisor(1, divisor);
  glBindVertexArray(0);
}

}  // namespace

SurfaceLayer::SurfaceLayer() : gl_(2) {
  bind_position_colour(gl_, 0);
}

void SurfaceLayer::upload(const std::vector<Vec3>& points,
                          const std::vector<std::array<std::uint32_t, 3>>& tris,
                          const std::vector<Rgba8>& triangle_colour, const Vec3& shift,
                          const std::vector<std::uint8_t>& visible) {
  assert(triangle_colour.size() == tris.size());
  positions_.clear();
  colours_.clear();
  positions_.reserve(tris.size() * 9);
  colours_.reserve(tris.size() * 3);
  for (std::size_t t = 0; t < tris.size(); ++t) {
    if (!visible.empty() && !visible[t]) continue;
    for (int k = 0; k < 3; ++k) {
      push(positions_, points[tris[t][k]], shift);
      colours_.push_back(triangle_colour[t]);
    }
  }
  upload_buffer(gl_.buffer(0), positions_);
  upload_buffer(gl_.buffer(1), colours_);
  vertex_count_ = static_cast<GLsizei>(colours_.size());
}

SphereLayer::SphereLayer() : gl_(4) {
  static const float corners[] = {-1, -1, 1, -1, -1, 1, 1, 1};
  glBindVertexArray(gl_.vao());
  glBindBuffer(GL_ARRAY_BUFFER, gl_.buffer(2));
  glBufferData(GL_ARRAY_BUFFER, sizeof(corners), corners, GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
  glBindBuffer(GL_ARRAY_BUFFER, gl_.buffer(0));
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, 0, nullptr);
  glVertexAttribDivisor(1, 1);
  glBindBuffer(GL_ARRAY_BUFFER, gl_.buffer(1));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, 0, nullptr);
  glVertexAttribDivisor(2, 1);
  glBindBuffer(GL_ARRAY_BUFFER, gl_.buffer(3));
  glEnableVertexAttribArray(3);
  glVertexAttribPointer(3, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glVertexAttribDivisor(3, 1);
  glBindVertexArray(0);
}

void SphereLayer::upload(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                         const std::vector<Rgba8>& colours, const Vec3& shift,
                         const std::vector<Vec3>& normals) {
  assert(centres.size() == radii.size() && centres.size() == colours.size());
  assert(normals.empty() || normals.size() == centres.size());
  normals_.assign(centres.size() * 3, 0.0f);
  for (std::size_t i = 0; i < normals.size(); ++i)
    for (int k = 0; k < 3; ++k) normals_[3 * i + k] = static_cast<float>(normals[i][k]);
  upload_buffer(gl_.buffer(3), normals_);
  instances_.clear();
  instances_.reserve(centres.size() * 4);
  for (std::size_t i = 0; i < centres.size(); ++i) {
    push(instances_, centres[i], shift);
    instances_.push_back(static_cast<float>(radii[i]));
  }
  colours_ = colours;
  upload_buffer(gl_.buffer(0), instances_);
  upload_buffer(gl_.buffer(1), colours_);
  count_ = static_cast<GLsizei>(centres.size());
}

LineLayer::LineLayer() : gl_(2) {
  bind_position_colour(gl_, 0);
}

void LineLayer::upload(const std::vector<Vec3>& endpoints, const std::vector<Rgba8>& segment_colour,
                       const Vec3& shift) {
  assert(endpoints.size() == 2 * segment_colour.size());
  positions_.clear();
  colours_.clear();
  for (std::size_t i = 0; i < endpoints.size(); ++i) {
    push(positions_, endpoints[i], shift);
    colours_.push_back(segment_colour[i / 2]);
  }
  upload_buffer(gl_.buffer(0), positions_);
  upload_buffer(gl_.buffer(1), colours_);
  vertex_count_ = static_cast<GLsizei>(colours_.size());
}

}  // namespace urbanvoro::render
