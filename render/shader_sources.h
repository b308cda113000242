#pragma once
// GLSL sources of shaders/*, embedded at build time by embed_shaders.cmake.
namespace urbanvoro::render {

/// Source of shader file `name` (e.g. "surface.vert"), or nullptr if unknown.
const char* shader_source(const char* name);

}  // namespace urbanvoro::render
