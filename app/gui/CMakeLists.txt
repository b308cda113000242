find_package(glfw3 3.3 REQUIRED)
include(${CMAKE_CURRENT_SOURCE_DIR}/state_library.cmake)

# urbanvoro_gui_view: the 3D view (state -> render layers); GL, no ImGui. Also
# used by the frame-time benchmark.
add_library(urbanvoro_gui_view STATIC scene_view.cpp)
target_link_libraries(urbanvoro_gui_view PUBLIC urbanvoro_gui_state urbanvoro_render)

# urbanvoro-gui: ImGui panels (they only call the controller) and the main loop.
add_executable(urbanvoro-gui main.cpp panels.cpp)
target_include_directories(urbanvoro-gui PRIVATE /usr/include/imgui /usr/include/imgui/backends)
target_link_libraries(urbanvoro-gui PRIVATE urbanvoro_gui_view imgui stb glfw ${CMAKE_DL_LIBS})
