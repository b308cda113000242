#include "render/program.h"

#include <vector>

#include "render/shader_sources.h"

namespace urbanvoro::render {
namespace {

GLuint compile(GLenum type, const char* name) {
  const char* src = shader_source(name);
  if (!src) throw GlError(std::string("shader ") + name + " is not embedded in this build");
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetShaderiv(s, GL_INFO_LOG_LENGTH, &len);
    std::vector<char> log(static_cast<std::size_t>(len) + 1, '\0');
    glGetShaderInfoLog(s, len, nullptr, log.data());
    glDeleteShader(s);
    throw GlError(std::string("compiling shader ") + name + ": " + log.data());
  }
  return s;
}

}  // namespace

Program::Program(const char* vert_name, const char* frag_name) {
  GLuint vs = compile(GL_VERTEX_SHADER, vert_name);
  GLuint fs = compile(GL_FRAGMENT_SHADER, frag_name);
  id_ = glCreateProgram();
  glAttachShader(id_, vs);
  glAttachShader(id_, fs);
  glLinkProgram(id_);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(id_, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint len = 0;
    glGetProgramiv(id_, GL_INFO_LOG_LENGTH, &len);
    std::vector<char> log(static_cast<std::size_t>(len) + 1, '\0');
    glGetProgramInfoLog(id_, len, nullptr, log.data());
    glDeleteProgram(id_);
    id_ = 0;
    throw GlError(std::string("linking ") + vert_name + " + " + frag_name + ": " + log.data());
  }
}

Program::~Program() {
  if (id_) glDeleteProgram(id_);
}

Program& Program::operator=(Program&& o) noexcept {
  if (this != &o) {
    if (id_) glDeleteProgram(id_);
    id_ = o.id_;
    o.id_ = 0;
  }
  return *this;
}

}  // namespace urbanvoro::render
