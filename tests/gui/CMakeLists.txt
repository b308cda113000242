# GUI tests. The unit tests (tests/unit/gui_*_test.cpp) are made by
# tests/CMakeLists.txt; they also need the GUI's GL-free state library.
file(GLOB URBANVORO_GUI_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/unit/gui_*_test.cpp)
if(NOT TARGET urbanvoro_gui_state)
  # GUI build switched off: the state library is plain C++, build it for the tests anyway.
  include(${CMAKE_SOURCE_DIR}/app/gui/state_library.cmake)
endif()
foreach(src ${URBANVORO_GUI_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  if(TARGET ${name})
    target_link_libraries(${name} PRIVATE urbanvoro_gui_state)
  endif()
endforeach()

# Render tests: the real program under Xvfb + Mesa llvmpipe (label gui).
if(NOT TARGET urbanvoro-gui OR NOT URBANVORO_BUILD_TESTS)
  return()
endif()
find_program(XVFB_RUN xvfb-run)
find_package(Python3 COMPONENTS Interpreter)
if(NOT XVFB_RUN OR NOT Python3_FOUND)
  message(WARNING "xvfb-run or python3 missing: GUI render tests are not registered "
                  "(scripts/install_deps.sh installs them)")
  return()
endif()

set(GUI_TEST_OUT ${CMAKE_CURRENT_BINARY_DIR}/out)
set(GUI_SAMPLE ${URBANVORO_DATA_DIR}/city4cfd/single_building.obj)
set(GUI_DRIVER ${CMAKE_CURRENT_SOURCE_DIR}/run_gui_test.sh)
set(GUI_CHECK ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_png.py
    --palette ${CMAKE_SOURCE_DIR}/render/palette.h)
set(GUI_ENV "GUI=$<TARGET_FILE:urbanvoro-gui>;XVFB_RUN=${XVFB_RUN};OUT=${GUI_TEST_OUT}")

# single_building.obj's patches in file order: 0 Terrain, 1 Buildings, 2 Top,
# 3 Side_1, 4 Back, 5 Side_2, 6 Front.
add_test(NAME gui_screenshot_single_building
  COMMAND ${GUI_DRIVER} expect 0 -- ${GUI_SAMPLE} --screenshot ${GUI_TEST_OUT}/single.png
          --size 640x480
          -- ${GUI_CHECK} ${GUI_TEST_OUT}/single.png --size 640x480
          --patch 0:5000 --patch 1:300 --no-patch 2 --no-patch 3 --background-fraction 0.3:0.9)

configure_file(${CMAKE_CURRENT_SOURCE_DIR}/session.uvs.in ${GUI_TEST_OUT}/session.uvs @ONLY)
add_test(NAME gui_script_session
  COMMAND ${GUI_DRIVER} expect 0 -- --script ${GUI_TEST_OUT}/session.uvs
          -- ${GUI_CHECK} ${GUI_TEST_OUT}/session_closed.png --size 480x360
          --patch 2:2000 --background-fraction 0.2:0.9
          -- ${GUI_CHECK} ${GUI_TEST_OUT}/session_ui.png --size 800x600
          --patch 0:3000 --background-fraction 0.05:0.9 --ui)

configure_file(${CMAKE_CURRENT_SOURCE_DIR}/refine_session.uvs.in ${GUI_TEST_OUT}/refine_session.uvs
  @ONLY)
# After one iteration most triangles are uncovered (magenta overlay); after the
# run the spheres (coloured by limiting condition) fill the view, the surface hidden.
add_test(NAME gui_script_refinement
  COMMAND ${GUI_DRIVER} expect 0 -- --script ${GUI_TEST_OUT}/refine_session.uvs
          -- ${GUI_CHECK} ${GUI_TEST_OUT}/refine_step1.png --size 480x360
          --colour kUncovered:5000 --background-fraction 0.2:0.9
          -- ${GUI_CHECK} ${GUI_TEST_OUT}/refine_spheres.png --size 480x360
          --colour condition2:500 --colour condition3:500 --no-patch 0
          --background-fraction 0.1:0.9
          -- ${GUI_CHECK} ${GUI_TEST_OUT}/refine_rerun.png --size 800x500 --ui
          --patch 0:2000 --patch 1:300
          -- test -s ${GUI_TEST_OUT}/refine_export/constant/polyMesh/owner
          -- grep -q "\"stop_reason\": \"converged\"" ${GUI_TEST_OUT}/refine_export/report.json
          -- ${GUI_CHECK} ${GUI_TEST_OUT}/refine_rerun_slice.png --size 800x500 --ramp 2000
          -- grep -q "\"stop_reason\": \"converged\"" ${GUI_TEST_OUT}/refine_rerun_export/report.json
          -- ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_export.py
             ${GUI_TEST_OUT}/refine_export ${GUI_TEST_OUT}/refine_rerun_export --finer Buildings)

configure_file(${CMAKE_CURRENT_SOURCE_DIR}/invalid_session.uvs.in ${GUI_TEST_OUT}/invalid_session.uvs
  @ONLY)
# A failed open exits 3 at the end of the script, but first: the previous scene
# (Terrain, Buildings) is still drawn, then the open cube with its hole's faces highlighted.
add_test(NAME gui_script_invalid_input
  COMMAND ${GUI_DRIVER} expect 3 -- --script ${GUI_TEST_OUT}/invalid_session.uvs
          -- ${GUI_CHECK} ${GUI_TEST_OUT}/invalid_kept.png --size 480x360 --patch 0:3000 --patch 1:200
          -- ${GUI_CHECK} ${GUI_TEST_OUT}/invalid_shown.png --size 480x360 --colour kUncovered:300
          --patch 0:1000 --background-fraction 0.2:0.95)

# Slices of the Voronoi mesh, views and the wind case export, on a copy of
# single_block (views are saved next to the case). The z = 6 m slice must be
# the domain's cross-section minus the building's footprint: 60 x 40 - 20 x 10.
configure_file(${CMAKE_SOURCE_DIR}/assets/samples/single_block/case.json
  ${GUI_TEST_OUT}/slice_case/case.json COPYONLY)
configure_file(${CMAKE_SOURCE_DIR}/assets/samples/single_block/single_block.obj
  ${GUI_TEST_OUT}/slice_case/single_block.obj COPYONLY)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/slice_session.uvs.in ${GUI_TEST_OUT}/slice_session.uvs
  @ONLY)
set(GUI_SLICE_CHECK ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_slice_csv.py)
add_test(NAME gui_script_slice
  COMMAND ${GUI_DRIVER} expect 0 -- --script ${GUI_TEST_OUT}/slice_session.uvs
          -- ${GUI_SLICE_CHECK} ${GUI_TEST_OUT}/slice_z6.csv --plane z=6 --area 2200
          --min-polygons 20
          -- ${GUI_SLICE_CHECK} ${GUI_TEST_OUT}/slice_dragged.csv --plane z --min-value 12.5 --area 2400
          -- ${GUI_CHECK} ${GUI_TEST_OUT}/slice_polygons.png --size 480x360 --ramp 3000
          --differs-from ${GUI_TEST_OUT}/slice_off.png:3000 --background-fraction 0.1:0.9
          -- ${GUI_CHECK} ${GUI_TEST_OUT}/slice_cells.png --size 480x360 --ramp 8000
          --background-fraction 0.1:0.9
          -- ${GUI_CHECK} ${GUI_TEST_OUT}/slice_condition.png --size 480x360 --colour condition1:300
          --colour condition2:5000 --colour condition4:3000
          --differs-from ${GUI_TEST_OUT}/slice_condition_view.png:20000
          -- cmp ${GUI_TEST_OUT}/slice_off.png ${GUI_TEST_OUT}/slice_condition_view.png
          -- test -s ${GUI_TEST_OUT}/slice_wind/0/U
          -- test -s ${GUI_TEST_OUT}/slice_wind/constant/polyMesh/owner
          -- grep -q simpleFoam ${GUI_TEST_OUT}/slice_wind/system/controlDict)

add_test(NAME gui_missing_input_exits_3
  COMMAND ${GUI_DRIVER} expect 3 -- /nonexistent/city.obj --screenshot ${GUI_TEST_OUT}/none.png
          --size 64x64 -- test ! -e ${GUI_TEST_OUT}/none.png)
add_test(NAME gui_bad_size_exits_2
  COMMAND ${GUI_DRIVER} expect 2 -- ${GUI_SAMPLE} --screenshot ${GUI_TEST_OUT}/x.png --size 0x480)
add_test(NAME gui_without_display_exits_4
  COMMAND ${GUI_DRIVER} nodisplay 4 -- ${GUI_SAMPLE} --screenshot ${GUI_TEST_OUT}/nd.png
          --size 64x64)
set_tests_properties(gui_screenshot_single_building gui_script_session gui_script_refinement
  gui_script_invalid_input gui_script_slice
  gui_missing_input_exits_3
  gui_bad_size_exits_2 gui_without_display_exits_4
  PROPERTIES LABELS gui ENVIRONMENT "${GUI_ENV}" TIMEOUT 120
  # `xvfb-run -a` picks a free display number racily: one Xvfb test at a time.
  RESOURCE_LOCK xvfb)
set_tests_properties(gui_without_display_exits_4 PROPERTIES
  PASS_REGULAR_EXPRESSION "xvfb-run")

# The render library itself in a hidden window (also under Xvfb).
find_package(GTest REQUIRED)
find_package(glfw3 3.3 REQUIRED)
add_executable(gui_render_test gui_render_test.cpp)
target_link_libraries(gui_render_test PRIVATE urbanvoro_render glfw GTest::gtest_main)
set_target_properties(gui_render_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
add_test(NAME gui_render_test
  COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x1024x24" $<TARGET_FILE:gui_render_test>)
set_tests_properties(gui_render_test PROPERTIES LABELS gui TIMEOUT 120 RESOURCE_LOCK xvfb)
