# urbanvoro_render: OpenGL 3.3 core drawing of core data (DESIGN.md, layers).
# No ImGui here, no algorithms. The GLSL in shaders/ is embedded at build time
# (so the binary runs from anywhere); a data change re-uploads buffers and
# never recompiles a shader.
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)

file(GLOB URBANVORO_SHADER_FILES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/shaders/*.vert ${CMAKE_SOURCE_DIR}/shaders/*.frag)
set(URBANVORO_SHADER_CPP ${CMAKE_CURRENT_BINARY_DIR}/shader_sources.cpp)
add_custom_command(
  OUTPUT ${URBANVORO_SHADER_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${URBANVORO_SHADER_CPP} "-DSHADERS=${URBANVORO_SHADER_FILES}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  DEPENDS ${URBANVORO_SHADER_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  COMMENT "Embedding GLSL shaders"
  VERBATIM)

file(GLOB URBANVORO_RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(urbanvoro_render STATIC ${URBANVORO_RENDER_SOURCES} ${URBANVORO_SHADER_CPP})
target_include_directories(urbanvoro_render PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(urbanvoro_render PUBLIC urbanvoro_core PkgConfig::EPOXY PRIVATE stb)
