# Benchmarks (Google Benchmark): every tests/bench/*_bench.cpp becomes its own
# executable in build/bench/ linked against urbanvoro_core. Timings live here,
# never in the unit tests. Built only with -DURBANVORO_BUILD_BENCH=ON.

# The snappyHexMesh comparison harness (compare/compare.py) is a benchmark,
# but its parsers, writers and one run on the smallest sample (~10 s) are
# tested in every build so that it cannot rot silently.
if(URBANVORO_BUILD_TESTS)
  # Debian's interpreter first: python3-matplotlib (the chart) lives there.
  if(EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND)
    add_test(NAME bench_compare_harness
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/compare/test_compare.py)
    set_tests_properties(bench_compare_harness PROPERTIES LABELS unit TIMEOUT 60)
    add_test(NAME bench_compare_e2e
             COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/compare/test_compare.py --e2e)
    set_tests_properties(bench_compare_e2e PROPERTIES LABELS e2e TIMEOUT 300
      ENVIRONMENT "URBANVORO_BUILD_DIR=${CMAKE_BINARY_DIR}")
  endif()
endif()

if(NOT URBANVORO_BUILD_BENCH)
  return()
endif()
find_package(benchmark REQUIRED)
if(NOT DEFINED URBANVORO_DATA_DIR)
  set(URBANVORO_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data")
endif()
file(GLOB URBANVORO_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
if(NOT TARGET urbanvoro_render)  # gui_*_bench need the GUI libraries
  list(FILTER URBANVORO_BENCHES EXCLUDE REGEX "/gui_[^/]*_bench\\.cpp$")
endif()
foreach(src ${URBANVORO_BENCHES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE urbanvoro_core benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE
    URBANVORO_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    URBANVORO_DATA_DIR="${URBANVORO_DATA_DIR}"
    URBANVORO_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endforeach()
if(TARGET gui_frame_bench)
  target_link_libraries(gui_frame_bench PRIVATE urbanvoro_gui_view glfw)
endif()
if(TARGET gui_slice_bench)
  target_link_libraries(gui_slice_bench PRIVATE urbanvoro_gui_state)
endif()
