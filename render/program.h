#pragma once
// A linked GLSL program. Compiled once when the renderer is created; data
// changes never recompile it (issue 6).
#include <epoxy/gl.h>

#include <glm/glm.hpp>
#include <stdexcept>
#include <string>

namespace urbanvoro::render {

/// A GL problem the user cannot fix by editing input (no context, shader
/// compile failure on a broken driver): reported, then the program exits.
class GlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Program {
 public:
  Program() = default;
  /// Compiles and links the embedded shaders `vert_name` and `frag_name`.
  Program(const char* vert_name, const char* frag_name);
  ~Program();
  Program(const Program&) = delete;
  Program& operator=(const Program&) = delete;
  Program(Program&& o) noexcept : id_(o.id_) { o.id_ = 0; }
  Program& operator=(Program&& o) noexcept;

  void use() const { glUseProgram(id_); }
  GLint location(const char* name) const { return glGetUniformLocation(id_, name); }
  void set(const char* name, int v) const { glUniform1i(location(name), v); }
  void set(const char* name, float v) const { glUniform1f(location(name), v); }
  void set(const char* name, const glm::vec3& v) const {
    glUniform3f(location(name), v.x, v.y, v.z);
  }
  void set(const char* name, const glm::mat4& m) const {
    glUniformMatrix4fv(location(name), 1, GL_FALSE, &m[0][0]);
  }
  GLuint id() const { return id_; }

 private:
  GLuint id_ = 0;
};

}  // namespace urbanvoro::render
