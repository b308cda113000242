# urbanvoro_gui_state: application state + controller + script runner. No GL,
# no ImGui, so tests/unit/gui_*_test.cpp run without a window. Included by
# app/gui/CMakeLists.txt, and by tests/gui/CMakeLists.txt when the GUI build is
# switched off (the tests still need it), so the source list is written once.
add_library(urbanvoro_gui_state STATIC
  ${CMAKE_SOURCE_DIR}/app/gui/camera.cpp ${CMAKE_SOURCE_DIR}/app/gui/controller.cpp
  ${CMAKE_SOURCE_DIR}/app/gui/export_job.cpp ${CMAKE_SOURCE_DIR}/app/gui/load.cpp
  ${CMAKE_SOURCE_DIR}/app/gui/mesh_job.cpp ${CMAKE_SOURCE_DIR}/app/gui/script.cpp
  ${CMAKE_SOURCE_DIR}/app/gui/slice_worker.cpp)
target_include_directories(urbanvoro_gui_state PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(urbanvoro_gui_state PUBLIC urbanvoro_core)
