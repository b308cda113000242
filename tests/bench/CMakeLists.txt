# Benchmarks (Google Benchmark): one executable per *_bench.cpp, built with
# -DURBANVORO_BUILD_BENCH=ON. Timings live here, never in tests.
if(URBANVORO_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB URBANVORO_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
  foreach(src ${URBANVORO_BENCHES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE urbanvoro_core benchmark::benchmark)
    target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/unit)
    target_compile_definitions(${name} PRIVATE
      URBANVORO_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      URBANVORO_DATA_DIR="${URBANVORO_DATA_DIR}")
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  endforeach()
endif()
