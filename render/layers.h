#pragma once
// GPU buffers of the things the view shows. Each layer owns its buffers and
// re-uploads them when its data changes; drawing is done by Renderer with
// programs compiled once.
#include <epoxy/gl.h>

#include <array>
#include <cstdint>
#include <vector>

#include "core/geometry/vec3.h"
#include "render/palette.h"

namespace urbanvoro::render {

/// RAII vertex array + buffers.
class GlBuffers {
 public:
  explicit GlBuffers(int buffer_count);
  ~GlBuffers();
  GlBuffers(const GlBuffers&) = delete;
  GlBuffers& operator=(const GlBuffers&) = delete;
  GLuint vao() const { return vao_; }
  GLuint buffer(int i) const { return buffers_[static_cast<std::size_t>(i)]; }

 private:
  GLuint vao_ = 0;
  std::array<GLuint, 4> buffers_{};
  int count_ = 0;
};

/// Triangles drawn unindexed with one colour per triangle. Coordinates are
/// uploaded as floats relative to `shift` (the scene centre) so that large
/// local coordinates keep their precision on the GPU.
class SurfaceLayer {
 public:
  SurfaceLayer();
  /// Uploads the triangles `tris` of `points` whose `visible` entry is nonzero
  /// (all when `visible` is empty), coloured by `triangle_colour`.
  void upload(const std::vector<Vec3>& points,
              const std::vector<std::array<std::uint32_t, 3>>& tris,
              const std::vector<Rgba8>& triangle_colour, const Vec3& shift,
              const std::vector<std::uint8_t>& visible = {});
  void clear() { vertex_count_ = 0; }
  GLsizei vertex_count() const { return vertex_count_; }
  GLuint vao() const { return gl_.vao(); }

 private:
  GlBuffers gl_;
  GLsizei vertex_count_ = 0;
  std::vector<float> positions_;  // kept to avoid reallocating on every upload
  std::vector<Rgba8> colours_;
};

/// Spheres as instanced ray-cast impostors (centre, radius, colour each).
class SphereLayer {
 public:
  SphereLayer();
  /// `normals` (optional, one per sphere): the outward surface normal at the
  /// centre, so spheres on cut-away faces can be hidden with them.
  void upload(const std::vector<Vec3>& centres, const std::vector<double>& radii,
              const std::vector<Rgba8>& colours, const Vec3& shift,
              const std::vector<Vec3>& normals = {});
  void clear() { count_ = 0; }
  GLsizei count() const { return count_; }
  GLuint vao() const { return gl_.vao(); }

 private:
  GlBuffers gl_;
  GLsizei count_ = 0;
  std::vector<float> instances_;
  std::vector<float> normals_;
  std::vector<Rgba8> colours_;
};

/// Line segments (protected edges, slice polygons), one colour per segment.
class LineLayer {
 public:
  LineLayer();
  /// `endpoints` holds 2 points per segment.
  void upload(const std::vector<Vec3>& endpoints, const std::vector<Rgba8>& segment_colour,
              const Vec3& shift);
  void clear() { vertex_count_ = 0; }
  GLsizei vertex_count() const { return vertex_count_; }
  GLuint vao() const { return gl_.vao(); }

 private:
  GlBuffers gl_;
  GLsizei vertex_count_ = 0;
  std::vector<float> positions_;
  std::vector<Rgba8> colours_;
};

}  // namespace urbanvoro::render
