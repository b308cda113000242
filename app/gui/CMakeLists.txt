# urbanvoro_gui_state: application state + controller + script runner. No GL,
# no ImGui, so tests/unit/gui_*_test.cpp run without a window.
find_package(glfw3 3.3 REQUIRED)
add_library(urbanvoro_gui_state STATIC
  camera.cpp controller.cpp export_job.cpp load.cpp mesh_job.cpp script.cpp)
target_include_directories(urbanvoro_gui_state PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(urbanvoro_gui_state PUBLIC urbanvoro_core)

# urbanvoro_gui_view: the 3D view (state -> render layers); GL, no ImGui. Also
# used by the frame-time benchmark.
add_library(urbanvoro_gui_view STATIC scene_view.cpp)
target_link_libraries(urbanvoro_gui_view PUBLIC urbanvoro_gui_state urbanvoro_render)

# urbanvoro-gui: ImGui panels (they only call the controller) and the main loop.
add_executable(urbanvoro-gui main.cpp panels.cpp)
target_include_directories(urbanvoro-gui PRIVATE /usr/include/imgui /usr/include/imgui/backends)
target_link_libraries(urbanvoro-gui PRIVATE urbanvoro_gui_view imgui stb glfw ${CMAKE_DL_LIBS})
